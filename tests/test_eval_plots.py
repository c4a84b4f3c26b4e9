"""Evaluation figures and reports write real files (SYNLOCO Sec. V)."""

import csv
import re
import subprocess
import sys

import numpy as np
import pytest

from synloco.eval import metrics, plots, report

DT = 0.02  # [s]
T = 150


@pytest.fixture(scope="module")
def rollout():
    """A 3 s synthetic trot: contacts (T, 4), body-frame feet and planner feet (T, 4, 3) [m]."""
    phase = (np.arange(T)[:, None] * DT * 1.5 + [0.0, 0.5, 0.5, 0.0]) % 1.0
    contacts = phase < 0.6
    swing = np.clip((phase - 0.6) / 0.4, 0.0, 1.0)
    desired = np.zeros((T, 4, 3))
    desired[..., 0] = np.where(contacts, 0.1 - phase / 0.6 * 0.2, -0.1 + 0.2 * swing)
    desired[..., 2] = -0.27 + 0.07 * np.sin(np.pi * swing)
    actual = desired + np.random.default_rng(0).normal(0.0, 0.003, desired.shape)
    return contacts, actual, desired


def assert_png(path):
    assert path.is_file() and path.stat().st_size > 1000
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_import_leaves_pyplot_alone():
    code = "import sys, synloco.eval; sys.exit('matplotlib.pyplot' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0


def test_every_plot_writes_a_png(rollout, tmp_path):
    contacts, actual, desired = rollout
    t = np.arange(100) * DT
    command = metrics.ramp_command(t, ramp_s=1.0, hold_s=1.0)
    velocities = command + np.random.default_rng(1).normal(0.0, 0.05, (5, t.size))
    steps = np.arange(10) * 1e5
    curves = {"synloco": (steps, np.random.rand(3, 10)), "scratch": (steps, np.random.rand(2, 10))}
    speeds = np.array([0.25, 0.5, 0.75, 1.0])
    paths = [
        plots.plot_contact_pattern(contacts, DT, tmp_path / "gait.png"),
        plots.plot_velocity_tracking(t, command, velocities, tmp_path / "tracking.png"),
        plots.plot_foot_trajectories_xz(actual, tmp_path / "xz.png", foot_pos_des_b=desired, contacts=contacts),
        plots.plot_foot_trajectories_xz(actual, tmp_path / "xz_plain.png"),
        plots.plot_foot_trajectories_xz(actual, tmp_path / "xz_floor.png", foot_pos_des_b=desired, floor_z=-0.247),
        plots.plot_foot_path_3d(actual[:, 3], tmp_path / "sub" / "rl_3d.png", foot_pos_des=desired[:, 3]),
        plots.plot_learning_curves(curves, tmp_path / "curves.png", ylabel="mean tracking reward"),
        plots.plot_learning_panels({"tracking": curves, "episode length": curves, "slope": curves},
                                   tmp_path / "panels.png"),
        plots.plot_speed_panels({"duty factor": {("synloco", "fast"): (speeds, np.random.rand(3, 4)),
                                                 ("scratch", "menagerie"): (speeds, np.full((1, 4), np.nan))}},
                                tmp_path / "speeds.png"),
    ]
    for path in paths:
        assert_png(path)


def test_plots_reject_bad_shapes(tmp_path):
    with pytest.raises(ValueError, match="floor_z needs foot_pos_des_b.*got 0.247"):
        plots.plot_foot_trajectories_xz(np.zeros((10, 4, 3)), tmp_path / "x.png", foot_pos_des_b=np.zeros((10, 4, 3)),
                                        floor_z=0.247)
    with pytest.raises(ValueError, match="floor_z needs foot_pos_des_b"):
        plots.plot_foot_trajectories_xz(np.zeros((10, 4, 3)), tmp_path / "x.png", floor_z=-0.247)
    with pytest.raises(ValueError, match="contacts"):
        plots.plot_contact_pattern(np.ones((10, 3), bool), DT, tmp_path / "x.png")
    with pytest.raises(ValueError, match="velocities"):
        plots.plot_velocity_tracking(np.arange(5), np.zeros(5), np.zeros((2, 4)), tmp_path / "x.png")
    with pytest.raises(ValueError, match="empty"):
        plots.plot_learning_curves({}, tmp_path / "x.png", ylabel="y")
    with pytest.raises(ValueError, match="empty panel"):
        plots.plot_learning_panels({"tracking": {}}, tmp_path / "x.png")
    with pytest.raises(ValueError, match="empty panel"):
        plots.plot_speed_panels({"duty factor": {}}, tmp_path / "x.png")
    with pytest.raises(ValueError, match="values of 'synloco' must have shape"):
        plots.plot_speed_panels({"duty factor": {("synloco", "fast"): ([0.5, 1.0], np.zeros((2, 3)))}}, tmp_path / "x.png")


def test_trunk_table_files_show_ours_beside_paper(tmp_path):
    stats = {
        c: metrics.trunk_state_stats(np.full(4, 0.9 * c), np.full(4, 0.27), np.zeros(4), np.zeros(4))
        for c in (0.25, 0.5, 0.75, 1.0)
    }
    stats["varying"] = metrics.trunk_state_stats(None, np.full(4, 0.27), np.zeros(4), np.zeros(4))
    md_path, csv_path = report.write_trunk_table(stats, tmp_path)
    md = md_path.read_text()
    assert "| varying | 0.25 m/s | 0.5 m/s | 0.75 m/s | 1 m/s |" in md
    assert "0.900 (0.874)" in md  # velocity mean at 1 m/s: ours (paper)
    assert "/ (/)" in md  # velocity under a varying command: reported by neither
    with csv_path.open() as f:
        rows = list(csv.DictReader(f))
    assert [r["trunk_state"] for r in rows] == list(metrics.TRUNK_TABLE_ROWS)
    assert float(rows[0]["1_paper"]) == 0.874 and float(rows[0]["1_ours"]) == pytest.approx(0.9)
    assert rows[0]["varying_ours"] == "" and float(rows[2]["varying_paper"]) == 0.317


def test_report_links_existing_images(rollout, tmp_path):
    contacts = rollout[0]
    image = plots.plot_contact_pattern(contacts, DT, tmp_path / "figures" / "gait.png")
    rel = metrics.phase_relations(contacts, DT)
    table = report.markdown_table(["metric", "value"], [["frequency (Hz)", rel.frequency_hz], ["gait", "trot"]])
    out = tmp_path / "report"
    path = report.write_report(out, [report.Section("Gait", text="A trot.", tables=[table], images=[image])])
    text = path.read_text()
    assert text.startswith("# SYNLOCO evaluation")
    assert "## Gait" in text and "| frequency (Hz) | 1.500 |" in text
    links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text)
    assert links == ["../figures/gait.png"]
    assert all((out / link).is_file() for link in links)
    with pytest.raises(FileNotFoundError):
        report.write_report(out, [report.Section("Missing", images=[tmp_path / "none.png"])])
