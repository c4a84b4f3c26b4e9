"""Learning curves and evaluations of several runs, grouped by experiment: the ablation plot and tables.

    python -m synloco.eval.ablation RUN_DIR [RUN_DIR ...] [--out outputs/ablation] [--budget FRAMES]
        [--criterion 0.25] [--evals eval_fast eval_menagerie]

Each ``RUN_DIR`` is a training run (its ``config.yaml`` names the experiment,
its ``metrics.jsonl`` or ``metrics.jsonl.gz`` holds one row per iteration). Runs of one experiment are
seeds: curves show their mean and spread against environment steps, cut at a
common budget (the smallest run's, or ``--budget``), so experiments compare at
an equal number of environment steps (SYNLOCO's claim: the CPG prior and
behaviour cloning make learning faster).

``<out>/gait.png``: the ``GAIT`` rows of the evaluations against the commanded speed, an arm per
colour and a contact preset per line style.

The tables (``<out>/table_<eval>.md``, one per evaluation folder in ``--evals``): per experiment the
env steps each seed needed to bring the training commands' linear-velocity error under ``--criterion``
(a 10-iteration moving average), and every row of ``synloco.eval.compare`` over the seeds'
``RUN_DIR/<eval>/metrics.json`` (``python -m synloco.evaluate ... out_dir=RUN_DIR/<eval>``), as the
mean and the standard deviation over seeds. A run without that folder is left out of that table.

``<out>/table_summary.md`` condenses them, an arm per column (``synloco`` first): training (steps to
the criterion, the last 10 iterations' tracking errors, the share of the last 30 iterations' finished
episodes that ended in a fall, the iterations the recipe's phases began at, the summed iteration time)
and, per contact preset, the rows of ``SUMMARY`` with the speeds of a row joined by " / " (the mean over
seeds, then the largest std of the row where there are several seeds).
"""

from __future__ import annotations

import argparse
import json
import warnings
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np
import yaml

from synloco.eval import compare
from synloco.eval.curves import load_metrics, steps_to_reach
from synloco.eval.plots import plot_learning_panels, plot_speed_panels

EVALS = ("eval_fast", "eval_menagerie")  # one evaluation folder per contact preset

CURVES = {  # metric key -> y label
    "reward/tracking_lin_vel": "tracking_lin_vel term (per step)",
    "train/episode_length": "episode length (steps)",
    "train/lin_vel_error": "|v*_xy - v_xy| (m/s)",
    "train/vx_command_slope": "command response: slope of v_x on v*_x",
}


SUMMARY = (  # (title, compare.rows labels or per-speed label stems, transform, format)
    ("v_x (m/s)", ("v_x (m/s)",), None, ".3f"),
    ("duty factor (mean of 4 feet)", ("duty factor (mean of 4)",), None, ".2f"),
    ("diagonal correlation", ("diagonal correlation",), None, ".2f"),
    ("gait frequency (Hz)", ("gait frequency (Hz)",), None, ".2f"),
    ("foot clearance, front (cm)", ("foot clearance, front (m)",), lambda v: 100 * v, ".1f"),
    ("foot clearance, rear (cm)", ("foot clearance, rear (m)",), lambda v: 100 * v, ".1f"),
    ("roll std (deg)", ("roll std (deg)",), None, ".2f"),
    ("pitch std (deg)", ("pitch std (deg)",), None, ".2f"),
    ("cost of transport", ("cost of transport",), None, ".2f"),
    ("joystick v_x / v_y / w_z error (m/s, m/s, rad/s)",
     ("joystick vx MAE (m/s)", "joystick vy MAE (m/s)", "joystick wz MAE (rad/s)"), None, ".3f"),
    ("falls with the training pushes (%, 20 s)", ("training_pushes: survival",), lambda v: 100 * (1 - v), ".1f"),
    ("10° up / down slope: speed / the 0.5 m/s command (%)",
     ("slope_up_10deg: speed ratio", "slope_down_10deg: speed ratio"), lambda v: 100 * v, ".0f"),
    ("10° up / down slope: heading change in 10 s (deg)",
     ("slope_up_10deg: heading change (deg)", "slope_down_10deg: heading change (deg)"), None, ".0f"),
)


GAIT = (  # (panel label, per-speed label stem of compare.rows, scale; None: divide by the commanded speed)
    ("v_x / commanded v_x", "v_x (m/s)", None),
    ("duty factor (mean of 4 feet)", "duty factor (mean of 4)", 1.0),
    ("gait frequency (Hz)", "gait frequency (Hz)", 1.0),
    ("diagonal correlation (trot > 0.5)", "diagonal correlation", 1.0),
    ("foot clearance, front (cm)", "foot clearance, front (m)", 100.0),
    ("cost of transport", "cost of transport", 1.0),
)


def _matching(every: list, stems: tuple[str, ...]) -> list:
    """The (label, getter) of ``compare.rows`` whose label is one of ``stems`` or a stem at a speed."""
    return [(label, get) for label, get, _ in every if label in stems or any(label.startswith(f"{s} @ ") for s in stems)]


def gait_panels(evaluated: dict[str, dict[str, list[dict]]], names: list[str]) -> dict:
    """``plot_speed_panels``'s input: per ``GAIT`` panel, each experiment and evaluation folder's
    values (seeds, speeds), NaN where a seed has none."""
    panels = {}
    for title, stem, scale in GAIT:
        curves = {}
        for folder, by_name in evaluated.items():
            every = compare.rows([m for ms in by_name.values() for m in ms])
            got = [(label, get) for label, get in _matching(every, (stem,)) if " @ " in label]
            if not got:
                continue
            speeds = np.array([float(label.split(" @ ")[1]) for label, _ in got])
            for n in (n for n in names if n in by_name):
                v = np.array([[np.nan if (x := get(m)) is None else x for _, get in got] for m in by_name[n]], float)
                curves[(n, folder.removeprefix("eval_"))] = (speeds, v / speeds if scale is None else v * scale)
        if curves:
            panels[title] = curves
    return panels


def read_run(run_dir: Path) -> tuple[str, list[dict]]:
    """(experiment name, the run's metrics rows, one per iteration)."""
    if not (run_dir / "config.yaml").is_file():
        raise FileNotFoundError(f"{run_dir} is not a training run's folder: it has no config.yaml")
    cfg = yaml.safe_load((run_dir / "config.yaml").read_text())
    logs = [p for p in (run_dir / "metrics.jsonl", run_dir / "metrics.jsonl.gz") if p.is_file()]
    if not logs:
        raise FileNotFoundError(f"{run_dir} has no metrics.jsonl or metrics.jsonl.gz")
    rows = load_metrics(logs[0])
    if not rows:
        raise ValueError(f"{logs[0]} has no rows")
    return cfg["name"], last_row_per_iteration(rows, run_dir)


def curve_series(rows: list[dict]) -> dict[str, np.ndarray]:
    """{metric: values per iteration (NaN where missing)} for the plotted metrics and 'train/frames'."""
    return {k: np.array([np.nan if r.get(k) is None else r[k] for r in rows], float)
            for k in ("train/frames", *CURVES)}


def _cell(values: list[float], fmt: str) -> str:
    if not values:
        return "-"
    mean = format(float(np.mean(values)), fmt)
    return mean if len(values) == 1 else f"{mean} ± {format(float(np.std(values)), fmt)}"


def _joined(items: list[list[float]], fmt: str) -> str:
    """'a / b / c', each the mean over seeds ('-' where none has it), then the largest std over seeds."""
    if not any(items):
        return "-"
    text = " / ".join("-" if not vs else format(float(np.mean(vs)), fmt) for vs in items)
    spreads = [float(np.std(vs)) for vs in items if len(vs) > 1]
    if spreads:
        text += f" ± {format(max(spreads), fmt)}" if len(items) == 1 else f" (std ≤ {format(max(spreads), fmt)})"
    return text


def _steps_cell(steps: list[float | None]) -> str:
    got = [s / 1e6 for s in steps if s is not None]
    missed = len(steps) - len(got)
    cell = _cell(got, ".1f") if got else "not reached"
    return cell + (f" ({missed} of {len(steps)} not reached)" if got and missed else "")


def training_facts(history: list[dict]) -> dict:
    """One run's end of training: the last 10 iterations' mean lin-vel and yaw-rate errors, the share of
    the last 30 iterations' finished episodes that ended in a fall, the first iteration of each recipe
    phase after the first, and the summed iteration time in hours."""
    last10, last30 = history[-10:], [r for r in history[-30:] if r.get("train/fall_fraction") is not None]
    episodes = sum(r.get("train/episodes_done", 0) for r in last30)
    phases = [b["train/iteration"] for a, b in zip(history, history[1:]) if a.get("train/phase") != b.get("train/phase")]
    yaw = [r["train/ang_vel_error"] for r in last10 if r.get("train/ang_vel_error") is not None]
    return {"lin_vel_error": float(np.mean([r["train/lin_vel_error"] for r in last10])),
            "ang_vel_error": float(np.mean(yaw)) if yaw else None,
            "fall_fraction": (sum(r["train/fall_fraction"] * r.get("train/episodes_done", 0) for r in last30)
                              / episodes if episodes else None),
            "phase_starts": phases,
            "hours": sum(r.get("time/iteration_s", 0.0) for r in history) / 3600}


def summary_table(names: list[str], facts: dict[str, list[dict]], steps: dict[str, list[float | None]],
                  reports: dict[str, dict[str, list[dict]]], criterion: float) -> str:
    """Markdown: a training table, then one table of ``SUMMARY`` rows per evaluation folder in ``reports``."""
    head = ["| | " + " | ".join(f"`{n}` ({len(facts[n])} seed{'s' * (len(facts[n]) > 1)})" for n in names) + " |",
            "|---|" + "---|" * len(names)]

    def phases(runs: list[dict]) -> str:
        starts = [r["phase_starts"] for r in runs]
        if not all(len(s) == len(starts[0]) for s in starts) or not starts[0]:
            return "; ".join(" / ".join(map(str, s)) or "-" for s in starts)
        per_phase = list(zip(*starts))  # each phase's start over the seeds
        return " / ".join(str(min(s)) if min(s) == max(s) else f"{min(s)}-{max(s)}" for s in per_phase)

    lines = ["**Training**", "", *head,
             f"| env steps (M) to lin-vel error < {criterion:g} m/s | "
             + " | ".join(_steps_cell(steps[n]) for n in names) + " |",
             "| lin-vel / yaw-rate error, last 10 iterations (m/s, rad/s) | " + " | ".join(
                 _joined([[r[k] for r in facts[n] if r[k] is not None] for k in ("lin_vel_error", "ang_vel_error")], ".3f")
                 for n in names) + " |",
             "| falls, of the episodes finished in the last 30 iterations (%) | " + " | ".join(
                 _joined([[100 * r["fall_fraction"] for r in facts[n] if r["fall_fraction"] is not None]], ".1f")
                 for n in names) + " |",
             "| iterations the recipe's phases after the first began at | "
             + " | ".join(phases(facts[n]) for n in names) + " |",
             "| iteration time, summed (h) | " + " | ".join(_joined([[r["hours"] for r in facts[n]]], ".2f")
                                                          for n in names) + " |"]
    for folder, by_name in reports.items():
        every = compare.rows([m for ms in by_name.values() for m in ms])
        lines += ["", f"**Evaluation: each job's `{folder}/`**", "", *head]
        for title, stems, transform, fmt in SUMMARY:
            got = _matching(every, stems)
            if not got:
                continue
            at = [label.split(" @ ")[1] for label, _ in got if " @ " in label]
            cells = []
            for n in names:
                items = [[(transform or float)(v) for m in by_name.get(n, []) if (v := get(m)) is not None]
                         for _, get in got]
                cells.append(_joined(items, fmt) if n in by_name else "not evaluated")
            lines.append(f"| {title}{', ' + ' / '.join(at) + ' m/s' if at else ''} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def evaluation_table(reports: dict[str, list[dict]], steps: dict[str, list[float | None]], criterion: float) -> str:
    """Markdown, one column per experiment: the steps to ``criterion`` and every compare row, mean ± std."""
    names = list(reports)
    lines = ["| metric | " + " | ".join(f"{n} ({len(reports[n])} seeds)" for n in names) + " |",
             "|---|" + "---|" * len(names)]
    cells = [_steps_cell(steps.get(n, [])) for n in names]
    lines.append(f"| env steps (M) to lin-vel error < {criterion:g} m/s | " + " | ".join(cells) + " |")
    for label, get, fmt in compare.rows([m for ms in reports.values() for m in ms]):
        row = [_cell([v for m in reports[n] if (v := get(m)) is not None], fmt) for n in names]
        lines.append(f"| {label} | " + " | ".join(row) + " |")
    return "\n".join(lines)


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


def ablation(run_dirs: list[Path], out: Path, budget: float | None = None, window: int = 10,
             criterion: float = 0.25, evals: tuple[str, ...] = EVALS) -> dict:
    """Plot each metric against env steps per experiment and write the evaluation tables; return
    final values (mean, std over seeds) and each run's env steps to ``criterion`` within the budget."""
    run_dirs = [Path(d) for d in run_dirs]
    rows = {d: read_run(d) for d in run_dirs}
    runs = defaultdict(list)
    for name, history in rows.values():
        runs[name].append(curve_series(history))
    budget = budget or min(s["train/frames"][-1] for group in runs.values() for s in group)
    steps, facts = defaultdict(list), defaultdict(list)
    for name, history in rows.values():
        within = [r for r in history if r["train/frames"] <= budget]
        steps[name].append(steps_to_reach(within, criterion, window))
        facts[name].append(training_facts(within))
    grid = np.linspace(0, budget, 200)
    summary, panels = {"budget_frames": float(budget), "criterion": criterion, "experiments": {}, "tables": {}}, {}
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
            summary["experiments"].setdefault(name, {"seeds": len(group), "steps_to_criterion": steps[name]})[key] = {
                "mean": float(final.mean()), "std": float(final.std())}
        panels[label] = curves
    path = plot_learning_panels(panels, out / "learning_curves.png",
                                title=f"Learning curves at an equal budget of {budget / 1e6:.1f} M env steps")
    summary["plot"] = str(path)
    evaluated = {}
    for folder in evals:
        reports = defaultdict(list)
        for d in run_dirs:
            if (d / folder / "metrics.json").is_file():
                reports[rows[d][0]].append(compare.load(d / folder))
        if reports:
            table = out / f"table_{folder}.md"
            table.write_text(evaluation_table(dict(reports), steps, criterion) + "\n")
            summary["tables"][folder] = str(table)
            evaluated[folder] = dict(reports)
    names = sorted(runs, key=lambda n: (n != "synloco", n))
    if panels := gait_panels(evaluated, names):
        summary["gait_plot"] = str(plot_speed_panels(panels, out / "gait.png", title="The gaits against the "
                                                     "commanded speed (mean and std over seeds)"))
    table = out / "table_summary.md"
    table.write_text(summary_table(names, facts, steps, evaluated, criterion) + "\n")
    summary["tables"]["summary"] = str(table)
    (out / "ablation.json").write_text(json.dumps(summary, indent=2))
    return summary


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("runs", nargs="+", type=Path)
    p.add_argument("--out", type=Path, default=Path("outputs/ablation"), help="folder (default ignored by git)")
    p.add_argument("--budget", type=float, default=None, help="env steps to compare at")
    p.add_argument("--criterion", type=float, default=0.25, help="lin-vel error [m/s] for the steps-to row")
    p.add_argument("--evals", nargs="*", default=list(EVALS), help="evaluation folders in each run directory")
    args = p.parse_args()
    summary = ablation(args.runs, args.out, args.budget, criterion=args.criterion, evals=tuple(args.evals))
    print(json.dumps(summary, indent=2))


if __name__ == "__main__":
    main()
