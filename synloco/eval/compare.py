"""Evaluation reports side by side: one markdown table of the numbers a locomotion study compares.

    python -m synloco.eval.compare A/metrics.json B/metrics.json [...] [--labels A B ...]

Each argument is a ``metrics.json`` written by ``python -m synloco.evaluate`` (or its folder).
Rows are the fixed-speed protocol (trunk velocity, roll, pitch, yaw drift, trot score, gait
frequency, duty factor, stance slip, front and rear foot clearance, the share of the planned swing
the front and rear feet spend on the ground, cost of transport) at each
commanded speed, the joystick protocol's mean absolute errors and its yaw split over one gait
cycle, and the robustness protocol's survival, speed ratio and heading change per condition. A value a report does not hold is shown as ``-``.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable, Sequence
from pathlib import Path

ROBUSTNESS = ("training_pushes", "pushes", "slope_up_10deg", "slope_down_10deg", "payload_11kg",
              "friction_0.3", "soft_ground")

Getter = Callable[[dict], float | None]


def _lookup(m, keys: Sequence[str]):
    """The value at ``keys`` in the nested report, or None where a level is missing."""
    for k in keys:
        if not isinstance(m, dict) or k not in m:
            return None
        m = m[k]
    return m


def _path(*keys: str) -> Getter:
    def get(m: dict) -> float | None:
        v = _lookup(m, keys)
        return v if isinstance(v, (int, float)) else None
    return get


def _mean_duty(speed: str) -> Getter:
    def get(m: dict) -> float | None:
        duty = _lookup(m, ("fixed", speed, "gait", "duty_factor"))
        return sum(duty) / len(duty) if duty else None
    return get


def rows(reports: Sequence[dict]) -> list[tuple[str, Getter, str]]:
    """(label, getter, format) for every row any of the reports can fill."""
    speeds = sorted({s for m in reports for s in m.get("fixed", {})}, key=float)
    out: list[tuple[str, Getter, str]] = []
    per_speed = [
        ("v_x (m/s)", ("trunk", "velocity_mean"), ".3f"),
        ("roll std (deg)", ("trunk", "roll_std"), ".2f"),
        ("pitch std (deg)", ("trunk", "pitch_std"), ".2f"),
        ("yaw drift (rad/s)", ("yaw_drift",), ".3f"),
        ("diagonal correlation", ("gait", "diagonal_correlation"), ".2f"),
        ("gait frequency (Hz)", ("gait", "frequency_hz"), ".2f"),
        ("stance slip (m)", ("gait", "stance_slip_mean_m"), ".3f"),
        ("foot clearance, front (m)", ("gait", "clearance_front_m"), ".3f"),
        ("foot clearance, rear (m)", ("gait", "clearance_rear_m"), ".3f"),
        ("on the ground in planned swing, front", ("gait", "planned_swing_contact_front"), ".2f"),
        ("on the ground in planned swing, rear", ("gait", "planned_swing_contact_rear"), ".2f"),
        ("cost of transport", ("cost_of_transport",), ".2f"),
    ]
    for label, keys, fmt in per_speed:
        for s in speeds:
            out.append((f"{label} @ {s}", _path("fixed", s, *keys), fmt))
    for s in speeds:
        out.append((f"duty factor (mean of 4) @ {s}", _mean_duty(s), ".2f"))
    for ch, unit in (("vx", "m/s"), ("vy", "m/s"), ("wz", "rad/s")):
        out.append((f"joystick {ch} MAE ({unit})", _path("joystick", ch, "mae"), ".3f"))
    for label, key, fmt in (("gain, one gait cycle averaged", "gain", ".2f"),
                            ("MAE, one gait cycle averaged (rad/s)", "cycle_mae", ".3f"),
                            ("wobble std (rad/s)", "wobble_std", ".3f")):
        out.append((f"joystick w_z {label}", _path("joystick", "wz", "cycle", key), fmt))
    for k in ROBUSTNESS:
        out.append((f"{k}: survival", _path("robustness", k, "survival_rate"), ".3f"))
        out.append((f"{k}: speed ratio", _path("robustness", k, "speed_ratio"), ".2f"))
        out.append((f"{k}: heading change (deg)", _path("robustness", k, "heading_change_deg"), ".0f"))
    return [r for r in out if any(r[1](m) is not None for m in reports)]


def table(reports: Sequence[dict], labels: Sequence[str]) -> str:
    """The markdown table, one column per report."""
    if len(labels) != len(reports):
        raise ValueError(f"{len(labels)} labels for {len(reports)} reports")
    lines = ["| metric | " + " | ".join(labels) + " |", "|---|" + "---|" * len(labels)]
    for label, get, fmt in rows(reports):
        cells = [("-" if (v := get(m)) is None else format(v, fmt)) for m in reports]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def load(path: str | Path) -> dict:
    p = Path(path)
    if p.is_dir():
        p = p / "metrics.json"
    if not p.is_file():
        raise FileNotFoundError(f"no evaluation report at {p} (expected a metrics.json from synloco.evaluate)")
    return json.loads(p.read_text())


def main(argv: Sequence[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("reports", nargs="+", help="metrics.json files or the folders holding them")
    ap.add_argument("--labels", nargs="+", help="column names (default: the report folders' names)")
    args = ap.parse_args(argv)
    reports = [load(p) for p in args.reports]
    labels = args.labels or [Path(p).parent.name if Path(p).suffix == ".json" else Path(p).name
                             for p in args.reports]
    if len(labels) != len(reports):
        ap.error(f"--labels names {len(labels)} columns for {len(reports)} reports")
    print(table(reports, labels))


if __name__ == "__main__":
    main()
