"""Learning curves of several runs, grouped by experiment: the ablation plot and table.

    python -m synloco.eval.ablation RUN_DIR [RUN_DIR ...] [--out outputs/ablation] [--budget FRAMES]

Each ``RUN_DIR`` is a training run (its ``config.yaml`` names the experiment,
its ``metrics.jsonl`` holds one row per iteration). Runs of one experiment are
seeds: curves show their mean and spread against environment steps, cut at a
common budget (the smallest run's, or ``--budget``), so experiments compare at
an equal number of environment steps (SYNLOCO's claim: the CPG prior and
behaviour cloning make learning faster).
"""

from __future__ import annotations

import argparse
import json
import warnings
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np
import yaml

from synloco.eval.plots import plot_learning_panels

CURVES = {  # metric key -> y label
    "reward/tracking_lin_vel": "tracking_lin_vel term (per step)",
    "train/episode_length": "episode length (steps)",
    "train/lin_vel_error": "|v*_xy - v_xy| (m/s)",
    "train/vx_command_slope": "command response: slope of v_x on v*_x",
}


def read_run(run_dir: Path) -> tuple[str, dict[str, np.ndarray]]:
    """(experiment name, {metric: values per iteration, 'train/frames': frames})."""
    cfg = yaml.safe_load((run_dir / "config.yaml").read_text())
    rows = [json.loads(line) for line in (run_dir / "metrics.jsonl").read_text().splitlines() if line]
    if not rows:
        raise ValueError(f"{run_dir}/metrics.jsonl has no rows")
    rows = last_row_per_iteration(rows, run_dir)
    keys = {"train/frames", *CURVES}
    series = {k: np.array([np.nan if r.get(k) is None else r[k] for r in rows], float) for k in keys}
    return cfg["name"], series


def last_row_per_iteration(rows: list[dict], run_dir: Path) -> list[dict]:
    """Rows in iteration order, one per iteration: the last logged, with a warning when any repeat.

    A run resumed from an earlier checkpoint into the same folder by a version that appended
    logs the iterations it redid twice; the later rows are the ones the run's networks went on from.
    """
    by_iteration = {r["train/iteration"]: r for r in rows}
    repeated = sorted(k for k, n in Counter(r["train/iteration"] for r in rows).items() if n > 1)
    if repeated:
        warnings.warn(f"{run_dir}/metrics.jsonl logs iterations {repeated[:5]}{' ...' if len(repeated) > 5 else ''} "
                      "more than once (a resume into the same folder); using the last row of each", stacklevel=2)
    return [by_iteration[k] for k in sorted(by_iteration)]


def _fill(v: np.ndarray) -> np.ndarray:
    """Carry the last finite value forward (episode stats are missing until an episode ends)."""
    out = v.copy()
    for i in range(1, len(out)):
        if not np.isfinite(out[i]):
            out[i] = out[i - 1]
    return out


def ablation(run_dirs: list[Path], out: Path, budget: float | None = None, window: int = 10) -> dict:
    """Plot each metric against env steps per experiment; return final values (mean, std over seeds)."""
    runs = defaultdict(list)
    for d in run_dirs:
        name, series = read_run(Path(d))
        runs[name].append(series)
    budget = budget or min(s["train/frames"][-1] for group in runs.values() for s in group)
    grid = np.linspace(0, budget, 200)
    summary, panels = {"budget_frames": float(budget), "experiments": {}}, {}
    for key, label in CURVES.items():
        curves = {}
        for name, group in runs.items():
            ys = []
            for s in group:
                y = _fill(s[key])
                kernel = np.ones(window) / window
                y = np.convolve(np.pad(y, (window - 1, 0), mode="edge"), kernel, mode="valid")
                ys.append(np.interp(grid, s["train/frames"], y))
            curves[name] = (grid, np.array(ys))
            final = np.array([y[-1] for y in ys])
            summary["experiments"].setdefault(name, {"seeds": len(group)})[key] = {
                "mean": float(final.mean()), "std": float(final.std())}
        panels[label] = curves
    path = plot_learning_panels(panels, out / "learning_curves.png",
                                title=f"Learning curves at an equal budget of {budget / 1e6:.1f} M env steps")
    summary["plot"] = str(path)
    out.mkdir(parents=True, exist_ok=True)
    (out / "ablation.json").write_text(json.dumps(summary, indent=2))
    return summary


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("runs", nargs="+", type=Path)
    p.add_argument("--out", type=Path, default=Path("outputs/ablation"), help="folder (default ignored by git)")
    p.add_argument("--budget", type=float, default=None, help="env steps to compare at")
    args = p.parse_args()
    summary = ablation(args.runs, args.out, args.budget)
    print(json.dumps(summary, indent=2))


if __name__ == "__main__":
    main()
