"""synloco.eval.compare: evaluation reports side by side."""

import json
from pathlib import Path

import pytest

from synloco.eval.compare import load, main, table

REPORT = Path(__file__).resolve().parents[1] / "results" / "recipe" / "eval_fast" / "metrics.json"


def _report(vx: float, duty: list[float], wz_mae: float) -> dict:
    return {
        "fixed": {"0.5": {"trunk": {"velocity_mean": vx, "roll_std": 2.0}, "yaw_drift": 0.1,
                          "gait": {"duty_factor": duty}}},
        "joystick": {"wz": {"mae": wz_mae}},
        "robustness": {"pushes": {"survival_rate": 0.75}},
    }


def test_table_holds_each_reports_values_and_dashes_what_one_lacks():
    a = _report(0.4712, [0.5, 0.6, 0.7, 0.8], 0.3456)
    b = _report(0.5, [0.6, 0.6, 0.6, 0.6], 0.1)
    del b["robustness"]
    lines = table([a, b], ["A", "B"]).splitlines()
    assert lines[0] == "| metric | A | B |"
    rows = {line.split(" | ")[0][2:]: line.split(" | ")[1:] for line in lines[2:]}
    assert rows["v_x (m/s) @ 0.5"] == ["0.471", "0.500 |"]
    assert rows["duty factor (mean of 4) @ 0.5"] == ["0.65", "0.60 |"]  # (0.5 + 0.6 + 0.7 + 0.8) / 4
    assert rows["joystick wz MAE (rad/s)"] == ["0.346", "0.100 |"]
    assert rows["pushes: survival"] == ["0.750", "- |"]
    # rows no report can fill are left out
    assert "joystick vx MAE (m/s)" not in rows and "pushes: speed ratio" not in rows


def test_a_real_report_fills_every_protocol(capsys):
    main([str(REPORT), str(REPORT.parent), "--labels", "file", "folder"])
    out = capsys.readouterr().out
    m = json.loads(REPORT.read_text())
    vx = format(m["fixed"]["0.25"]["trunk"]["velocity_mean"], ".3f")
    assert f"| v_x (m/s) @ 0.25 | {vx} | {vx} |" in out
    assert "| joystick wz MAE (rad/s) |" in out and "| slope_up_10deg: heading change (deg) |" in out


def test_a_missing_report_names_its_path(tmp_path):
    with pytest.raises(FileNotFoundError, match=str(tmp_path / "metrics.json")):
        load(tmp_path)
    with pytest.raises(ValueError, match="1 labels for 2 reports"):
        table([{}, {}], ["only"])
