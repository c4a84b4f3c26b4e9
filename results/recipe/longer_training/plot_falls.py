"""Falls under the training push against env steps, from the evaluations in eval/ (falls.png, falls.json).

    python results/recipe/longer_training/plot_falls.py

eval/it<N>_<contact>/ holds the 256-robot draw (evaluation seed 0) at iteration N, eval/it<N>_<contact>_seed1/
the 512-robot draw (seed 1) from iteration 300 on; the squares pool both draws (95 % Wilson intervals).
"""

from __future__ import annotations

import json
from pathlib import Path

from matplotlib.figure import Figure

from synloco.eval.metrics import wilson_interval

HERE = Path(__file__).resolve().parent
CONTACTS = ("fast", "menagerie")


def falls(folder: Path) -> tuple[int, int, int]:
    """(iteration, robots, falls) of one evaluation's training_pushes scenario."""
    m = json.loads((folder / "metrics.json").read_text())
    tp = m["robustness"]["training_pushes"]
    return int(m["iteration"]), int(tp["robots"]), round((1.0 - tp["survival_rate"]) * tp["robots"])


def _row(folders: list[Path]) -> dict:
    """One checkpoint's draws pooled: iteration, env steps, robots, falls, the rate and its 95 % interval."""
    it, robots, fell = 0, 0, 0
    for folder in folders:
        it, n, f = falls(folder)
        robots, fell = robots + n, fell + f
    frames = json.loads((folders[0] / "metrics.json").read_text())["frames"]
    return {"iteration": it, "env_steps": frames, "draws": len(folders), "robots": robots, "falls": fell,
            "rate": fell / robots, "ci95": list(wilson_interval(fell, robots))}


def table() -> dict[str, dict[str, list[dict]]]:
    """Per contact preset: ``draw0``, the 256-robot draw at every checkpoint, and ``pooled``, both draws
    at the checkpoints that have the second one."""
    out = {}
    for contact in CONTACTS:
        first = sorted((HERE / "eval").glob(f"it*_{contact}"), key=lambda f: falls(f)[0])
        second = {f.name.removesuffix("_seed1"): f for f in (HERE / "eval").glob(f"it*_{contact}_seed1")}
        out[contact] = {"draw0": [_row([f]) for f in first],
                        "pooled": [_row([f, second[f.name]]) for f in first if f.name in second]}
    return out


def main() -> None:
    data = table()
    (HERE / "falls.json").write_text(json.dumps(data, indent=1) + "\n")
    fig = Figure(figsize=(6.4, 3.8))
    ax = fig.add_subplot()
    for contact, color in zip(CONTACTS, ("tab:blue", "tab:red")):
        for series, style, label in (("draw0", dict(ls="-", marker="o", ms=4), "256 robots"),
                                     ("pooled", dict(ls="none", marker="s", ms=6, mfc="none"), "768 robots")):
            rows = data[contact][series]
            x = [r["env_steps"] / 1e6 for r in rows]
            y = [100 * r["rate"] for r in rows]
            err = [[100 * (r["rate"] - r["ci95"][0]) for r in rows], [100 * (r["ci95"][1] - r["rate"]) for r in rows]]
            ax.errorbar(x, y, yerr=err if series == "pooled" else None, color=color, capsize=3,
                        label=f"{contact}, {label}", **style)
    ax.axhline(5.0, color="k", ls="--", lw=1, label="target 5 %")
    ax.axvline(29.5, color="0.5", ls=":", lw=1, label="the recipe's 300 iterations")
    ax.set_xlabel("env steps (M)")
    ax.set_ylabel("falls under the training push (%)")
    ax.set_title("recipe=synloco, seed 1, trained on past its budget", fontsize=10)
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(HERE / "falls.png", dpi=120)


if __name__ == "__main__":
    main()
