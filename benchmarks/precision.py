"""Does training in bfloat16 learn what float32 learns? Same config, seeds and env steps, both precisions.

    python benchmarks/precision.py --seeds 0 1 --iterations 40 --out results/precision -- +experiment=anchor_legged_gym
    python benchmarks/precision.py --replot --out results/precision
    python benchmarks/precision.py --keep ...    # train only the runs <out> has no metrics file of

``algo.precision=bfloat16`` runs the networks' hidden layers in bfloat16 (``synloco.modules.policy.MLP``),
which changes the numbers, so the question is one of distribution: over the seeds, do the learning
curves of the two precisions overlap? Each run's metrics go to ``<out>/metrics_<precision>_s<seed>.jsonl``
(``--replot`` re-reads them, also ``.jsonl.gz``), the figure to ``<out>/precision.png``, and
``<out>/summary.json`` and the printed table give, per run, the last ``--window`` iterations' mean of
the velocity errors, the command slope and the action std, and the seconds per iteration; per metric the
gap between the precisions' means against the spread between seeds within each precision.
Run nothing else on the machine meanwhile: the seconds per iteration are part of the answer.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from learning_efficiency import (PANELS, REPO, compose, load_runs, moving_average, run_dir, series,  # noqa: E402
                                 write_metrics, write_summary)

PRECISIONS = ("float32", "bfloat16")
METRICS = ("train/lin_vel_error", "train/ang_vel_error", "train/vx_command_slope", "train/action_std",
           "time/iteration_s")


def run(precision: str, seed: int, iterations: int, overrides: list[str], out: Path) -> list[dict]:
    """Train synloco's loop at ``precision`` on one seed; writes and returns its per-iteration metrics."""
    from synloco.train import train

    cfg = compose([*overrides, f"algo.iterations={iterations}", f"algo.precision={precision}"], seed,
                  run_dir(out, f"{precision}_s{seed}"))
    history = train(cfg)["history"]
    write_metrics(out / f"metrics_{precision}_s{seed}.jsonl", history)
    return history


def summarise(runs: dict[tuple[str, int], list[dict]], window: int) -> dict:
    """Each run's last-window means; per metric each precision's mean and seed range, and the gap."""
    table = {"window": window, "runs": {}, "compare": {}}
    for (precision, seed), h in sorted(runs.items()):
        table["runs"][f"{precision}_s{seed}"] = {"frames": h[-1]["train/frames"], **{
            k: float(np.nanmean(series(h, k)[-window:])) for k in METRICS}}
    for k in METRICS:
        per = {p: [r[k] for name, r in table["runs"].items() if name.startswith(p + "_s")] for p in PRECISIONS}
        if all(per.values()):
            spread = max(max(v) - min(v) for v in per.values())
            gap = float(np.mean(per["bfloat16"]) - np.mean(per["float32"]))
            table["compare"][k] = {"float32": per["float32"], "bfloat16": per["bfloat16"], "gap": gap,
                                   "seed_spread": spread}
    return table


def report(table: dict) -> str:
    lines = [f"{'run':<16}{'frames':>12}" + "".join(f"{k.split('/')[-1]:>20}" for k in METRICS)]
    for name, r in table["runs"].items():
        lines.append(f"{name:<16}{r['frames']:>12,}" + "".join(f"{r[k]:>20.3f}" for k in METRICS))
    for k, c in table["compare"].items():
        lines.append(f"{k}: bfloat16 - float32 = {c['gap']:+.3f} (means), seed spread within a precision "
                     f"up to {c['seed_spread']:.3f}")
    return "\n".join(lines)


def plot(runs: dict[tuple[str, int], list[dict]], path: Path, window: int) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = [p for p in PANELS if p[0] != "train/lr_mean"] + [("train/action_std", "action std")]
    fig, axes = plt.subplots(2, 3, figsize=(14, 7), sharex=True)
    colours = {"float32": "tab:blue", "bfloat16": "tab:red"}
    seeds = sorted({s for _, s in runs})
    for (precision, seed), h in sorted(runs.items()):
        steps = series(h, "train/frames") / 1e6
        for ax, (key, label) in zip(axes.flat, panels):
            ax.plot(steps, moving_average(series(h, key), window), color=colours[precision],
                    ls=["-", "--", ":", "-."][seeds.index(seed) % 4], label=f"{precision} seed {seed}")
            ax.set_title(label)
    for ax in axes[-1]:
        ax.set_xlabel("env steps [M]")
    axes.flat[0].legend(fontsize=8)
    fig.suptitle(f"float32 vs bfloat16 hidden layers, same config and seeds (moving average over {window} iterations)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    p.add_argument("--iterations", type=int, default=40)
    p.add_argument("--precisions", nargs="+", default=list(PRECISIONS), choices=PRECISIONS)
    p.add_argument("--window", type=int, default=10, help="iterations averaged at the end and in the figure")
    p.add_argument("--out", type=Path, default=REPO / "outputs" / "precision")
    p.add_argument("--replot", action="store_true", help="only re-read <out>/metrics_*.jsonl[.gz]")
    p.add_argument("--keep", action="store_true",
                   help="train only the precisions and seeds that have no metrics file in <out> yet")
    p.add_argument("overrides", nargs="*", help="Hydra overrides of the training config (after --)")
    args = p.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    runs = load_runs(args.out)  # runs already there are kept
    if not args.replot:
        for seed in args.seeds:
            for precision in args.precisions:
                if not (args.keep and (precision, seed) in runs):
                    runs[(precision, seed)] = run(precision, seed, args.iterations, list(args.overrides), args.out)
    table = summarise(runs, args.window)
    write_summary(table, args.out, "precision.py", argv, args.replot)
    plot(runs, args.out / "precision.png", args.window)
    print(report(table))
    print(f"figure: {args.out / 'precision.png'}")
    return table


if __name__ == "__main__":
    main()
