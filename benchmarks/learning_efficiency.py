"""Learning efficiency: synloco's PPO loop against rsl_rl's on the same Go1 env, seeds and frames.

    python benchmarks/learning_efficiency.py --short                  # a 2-minute check of both loops
    python benchmarks/learning_efficiency.py --seeds 0 1 --iterations 400 --out results/learning_efficiency
    python benchmarks/learning_efficiency.py --iterations 400 -- algo=ppo_cpu +experiment=ablation_no_cpg
    python benchmarks/learning_efficiency.py --resume ...             # the same command, after a Ctrl-C

Both loops train on ``synloco.train.make_env`` of the same Hydra config (the
trailing overrides): synloco's through ``synloco.train.train``, rsl_rl's through
``synloco.peers.rsl_rl.train_rsl_rl`` (needs ``pip install -e '.[peer]'``).
Each run's per-iteration metrics go to ``<out>/metrics_<loop>_s<seed>.jsonl``, its checkpoints to
``outputs/benchmark_runs/<out's name>/<loop>_s<seed>/``;
the figure ``<out>/learning_efficiency.png`` plots ``tracking_lin_vel``,
``tracking_ang_vel``, the velocity errors, the command slope and the learning
rate against env steps; ``<out>/summary.json`` and the printed table give the env
steps each run needs to bring the linear-velocity error on the training commands
(a moving average over ``--window`` iterations) under each ``--criteria`` value,
and the ratio synloco / rsl_rl (<= 1: synloco needs no more steps).
Run nothing else on the machine meanwhile: two trainings on two cores slow each other.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path

import numpy as np

from synloco.eval.curves import load_metrics, moving_average, series, steps_to_reach

os.environ.setdefault("MUJOCO_GL", "disable")
REPO = Path(__file__).resolve().parents[1]
LOOPS = ("synloco", "rsl_rl")
PANELS = (("reward/tracking_lin_vel", "tracking_lin_vel (term)"), ("reward/tracking_ang_vel", "tracking_ang_vel (term)"),
          ("train/lin_vel_error", "|v*_xy - v_xy| [m/s]"), ("train/ang_vel_error", "|w*_z - w_z| [rad/s]"),
          ("train/vx_command_slope", "v_x command slope"), ("train/lr_mean", "learning rate (lr_mean, else lr)"))
SHORT = ["algo.num_envs=64", "algo.steps_per_env=24", "env.nthread=2"]
RSL_RL_CHECKPOINT_EVERY = 10  # iterations (synloco's loop writes checkpoint_last.pt when stopped and at the end)


def compose(overrides: list[str], seed: int, run_dir: Path):
    from hydra import compose as hydra_compose, initialize_config_dir

    import synloco.train  # noqa: F401  (registers the config schema)

    with initialize_config_dir(config_dir=str(REPO / "conf"), version_base=None):
        # recipe=none: both loops on the config's fixed values (rsl_rl's loop has no recipe); an override may set one
        return hydra_compose("config", overrides=["recipe=none", *overrides, f"seed={seed}", f"run_dir={run_dir}",
                                                  "logger.mode=disabled", "checkpoint_every=0"])


def run_dir(out: Path, name: str) -> Path:
    """Where a benchmark's training run keeps its checkpoints: under the ignored ``outputs/``, not in ``out``
    (a study folder in ``results/`` holds the metrics, never a checkpoint)."""
    return REPO / "outputs" / "benchmark_runs" / out.resolve().name / name


def run(loop: str, seed: int, iterations: int, overrides: list[str], out: Path, resume: bool = False) -> list[dict]:
    """Train one loop on one seed; writes and returns its per-iteration metrics.

    Each loop keeps ``checkpoint_last.pt`` in its run folder (:func:`run_dir`; rsl_rl's loop
    rewrites it every ``RSL_RL_CHECKPOINT_EVERY`` iterations too), which a stop by Ctrl-C or
    SIGTERM leaves. With ``resume`` the loop continues from it, the rows before the stop included.
    A run that stops before ``iterations`` writes no metrics here and exits, saying how to continue it.
    """
    from tqdm.auto import tqdm

    where = run_dir(out, f"{loop}_s{seed}")
    last = where / "checkpoint_last.pt"
    resuming = resume and last.is_file()
    if not resuming and where.is_dir() and any(where.iterdir()):
        raise SystemExit(f"{where} holds an earlier run of {loop} seed {seed}: --resume continues it; remove the "
                         "folder to start over")
    extra = [f"resume={last}"] if resuming and loop == "synloco" else []
    cfg = compose([*overrides, f"algo.iterations={iterations}", *extra], seed, where)
    if loop == "synloco":
        from synloco.rundir import METRICS, logged_rows
        from synloco.train import train

        train(cfg)
        history = logged_rows(where / METRICS, iterations)
    else:
        from synloco.peers.rsl_rl import train_rsl_rl

        where.mkdir(parents=True, exist_ok=True)
        bar = tqdm(total=iterations, desc=f"rsl_rl s{seed}", unit="it", dynamic_ncols=True)
        history = train_rsl_rl(cfg, on_iteration=lambda m: bar.update(m["train/iteration"] - bar.n),
                               checkpoint=last, checkpoint_every=RSL_RL_CHECKPOINT_EVERY,
                               resume=last if resuming else None)
        bar.close()
    if not history or history[-1]["train/iteration"] < iterations:
        done = history[-1]["train/iteration"] if history else 0
        raise SystemExit(f"{loop} seed {seed} stopped at iteration {done} of {iterations}: the same command "
                         f"with --resume continues it from {last}")
    path = out / f"metrics_{loop}_s{seed}.jsonl"
    write_metrics(path, history)
    return history


def write_metrics(path: Path, history: list[dict]) -> None:
    """One JSON line per iteration (non-finite values as null), as :func:`load` reads them."""
    with open(path, "w") as f:
        for m in history:
            f.write(json.dumps({k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                                for k, v in m.items()}) + "\n")


def write_summary(table: dict, out: Path, tool: str, argv, replot: bool) -> None:
    """``<out>/summary.json``: ``table`` and the command that made its runs (a replot keeps the file's)."""
    summary = out / "summary.json"
    made_by = json.loads(summary.read_text()).get("command") if replot and summary.is_file() else None
    table["command"] = made_by or f"python benchmarks/{tool} " + " ".join(sys.argv[1:] if argv is None else argv)
    summary.write_text(json.dumps(table, indent=1))


def load_runs(out: Path) -> dict[tuple[str, int], list[dict]]:
    """Every ``<out>/metrics_<name>_s<seed>.jsonl[.gz]``, keyed ``(name, seed)``."""
    runs = {}
    for path in sorted(out.glob("metrics_*_s*.jsonl*")):
        name, seed = path.name[len("metrics_"):].split(".")[0].rsplit("_s", 1)
        runs[(name, int(seed))] = load_metrics(path)
    return runs


def _nan_median(values) -> float:
    """The median of the finite values, NaN when there are none (a run that logs no such value)."""
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    return float(np.median(values)) if values.size else float("nan")


def summarise(runs: dict[tuple[str, int], list[dict]], criteria, window: int) -> dict:
    """Steps to each criterion per run, the mean per loop and the ratio synloco / rsl_rl."""
    table = {"window": window, "criteria": list(criteria), "runs": {}, "ratio": {}}
    for (loop, seed), h in sorted(runs.items()):
        table["runs"][f"{loop}_s{seed}"] = {
            "frames": h[-1]["train/frames"], "final_lin_vel_error": float(moving_average(
                series(h, "train/lin_vel_error"), window)[-1]),
            "final_lr": h[-1].get("train/lr"), "median_lr": _nan_median(series(h, "train/lr_mean")),
            "steps_to": {str(c): steps_to_reach(h, c, window) for c in criteria}}
    for c in criteria:
        means = {}
        for loop in LOOPS:
            got = [r["steps_to"][str(c)] for k, r in table["runs"].items() if k.startswith(loop + "_s")]
            # a run that never reaches it counts as its whole budget: a lower bound on its need
            fill = [g if g is not None else table["runs"][k]["frames"] * 1.0
                    for g, k in zip(got, [k for k in table["runs"] if k.startswith(loop + "_s")])]
            means[loop] = (float(np.mean(fill)), all(g is not None for g in got)) if got else None
        if means.get("synloco") and means.get("rsl_rl"):
            (s, s_ok), (r, r_ok) = means["synloco"], means["rsl_rl"]
            table["ratio"][str(c)] = {"synloco": s, "rsl_rl": r, "ratio": s / r if s_ok or r_ok else None,
                                      "reached": {"synloco": s_ok, "rsl_rl": r_ok}}
    return table


def plot(runs: dict[tuple[str, int], list[dict]], path: Path, window: int) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 3, figsize=(14, 7), sharex=True)
    loops = sorted({loop for loop, _ in runs}, key=lambda n: (LOOPS.index(n) if n in LOOPS else len(LOOPS), n))
    others = iter(["tab:green", "tab:red", "tab:purple", "tab:brown", "tab:gray"])  # runs named by a study
    colours = {loop: {"synloco": "tab:blue", "rsl_rl": "tab:orange"}.get(loop) or next(others) for loop in loops}
    for (loop, seed), h in sorted(runs.items()):
        steps = series(h, "train/frames") / 1e6
        for ax, (key, label) in zip(axes.flat, PANELS):
            y = series(h, key)
            y = moving_average(y, window)
            ax.plot(steps, y, color=colours[loop], ls="-" if seed == min(s for _, s in runs) else "--",
                    label=f"{loop} seed {seed}")
            ax.set_title(label)
            if key == "train/lr_mean":
                ax.set_yscale("log")
    for ax in axes[-1]:
        ax.set_xlabel("env steps [M]")
    axes.flat[0].legend(fontsize=8)
    if loops == list(LOOPS):
        what = "synloco vs rsl_rl PPO on the same Go1 env"
    elif len(loops) == 1:
        what = f"{loops[0]}'s PPO on the Go1 env"
    else:
        what = " vs ".join(loops) + " on the Go1 env"
    fig.suptitle(f"{what} (moving average over {window} iterations)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def report(table: dict) -> str:
    lines = [f"{'run':<14}{'frames':>12}{'final err':>11}{'median lr':>11}"  # lr: mean over each iteration's steps
             + "".join(f"{'err<' + str(c):>12}" for c in table["criteria"])]
    for name, r in table["runs"].items():
        lines.append(f"{name:<14}{r['frames']:>12,}{r['final_lin_vel_error']:>11.3f}{r['median_lr']:>11.2e}"
                     + "".join(f"{(f'{v / 1e6:.2f}M' if v is not None else 'not reached'):>12}"
                               for v in r["steps_to"].values()))
    for c, r in table["ratio"].items():
        if r["ratio"] is None:
            lines.append(f"criterion err < {c}: reached by neither loop within the budget")
            continue
        lines.append(f"criterion err < {c}: steps synloco / rsl_rl = {r['ratio']:.2f}"
                     + ("" if all(r["reached"].values()) else "  (a run that did not reach it counts its budget)"))
    return "\n".join(lines)


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--short", action="store_true", help="64 robots, 20 iterations, seed 0: a quick check")
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    p.add_argument("--iterations", type=int, default=300)
    p.add_argument("--loops", nargs="+", default=list(LOOPS), choices=LOOPS)
    p.add_argument("--criteria", type=float, nargs="+", default=[0.5, 0.35, 0.25], help="lin-vel errors [m/s]")
    p.add_argument("--window", type=int, default=20, help="moving-average window [iterations]")
    p.add_argument("--out", type=Path, default=REPO / "outputs" / "learning_efficiency")
    p.add_argument("--replot", action="store_true",
                   help="only re-read <out>/metrics_*.jsonl[.gz], plot and tabulate")
    p.add_argument("--resume", action="store_true",
                   help="continue each run from its run folder's checkpoint_last.pt, as if it had never stopped")
    p.add_argument("overrides", nargs="*", help="Hydra overrides of the training config (after --)")
    args = p.parse_args(argv)
    overrides = list(args.overrides)
    if args.short:
        args.seeds, args.iterations, args.window = args.seeds[:1], 20, 5
        overrides = SHORT + overrides
    args.out.mkdir(parents=True, exist_ok=True)
    runs = {}
    if args.replot:
        runs = load_runs(args.out)
    else:
        for seed in args.seeds:
            for loop in args.loops:
                runs[(loop, seed)] = run(loop, seed, args.iterations, overrides, args.out, args.resume)
    table = summarise(runs, args.criteria, args.window)
    write_summary(table, args.out, "learning_efficiency.py", argv, args.replot)
    plot(runs, args.out / "learning_efficiency.png", args.window)
    print(report(table))
    print(f"figure: {args.out / 'learning_efficiency.png'}")
    return table


if __name__ == "__main__":
    main()
