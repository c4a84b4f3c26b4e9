"""Falls against iterations for each arm: left, the push at 15 s exactly (one gait phase,
``eval/<arm>_<iteration>/``); right, the push at 15 +- 1 s (every gait phase, ``eval_anyphase/``).

    python results/push_recovery/plot_falls.py   # writes results/push_recovery/falls.png
"""
import json
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = Path(__file__).parent
LABELS = {"blind": "synloco (the paper's observation)", "linvel": "synloco_linvel (+ true trunk velocity)",
          "legvel": "synloco_legvel (+ leg-odometry velocity)",
          "resumed": "synloco resumed exactly (resume=, no restart)",
          "freshrobots": "synloco resumed, fresh robots (diagnostic)",
          "jitter": "synloco, pushes at every phase (push_jitter_s=1)",
          "jitresumed": "synloco resumed exactly, pushes at every phase",
          "jitters1": "synloco, pushes at every phase, seed 1"}

COLORS = dict(zip(LABELS, ["C0", "C3", "C2", "C4", "C1", "C5", "C6", "C7"]))


def falls(folder: Path) -> tuple[float, dict]:
    start, curves = None, defaultdict(dict)
    for d in sorted(folder.iterdir()):
        arm, _, it = d.name.partition("_")
        if not (it.isdigit() or d.name == "reference_it9500"):
            continue  # gait evaluations (*_fixed)
        m = json.loads((d / "metrics.json").read_text())["robustness"]["training_pushes"]
        if d.name == "reference_it9500":
            start = 1.0 - m["survival_rate"]
        elif arm in LABELS and it.isdigit():
            curves[arm][int(it)] = 1.0 - m["survival_rate"]
    return start, curves


fig, axes = plt.subplots(1, 2, figsize=(11.0, 4.2), sharey=True)
titles = {"eval": "push at 15 s: one gait phase (as trained before)", "eval_anyphase": "push at 15 ± 1 s: every gait phase"}
for ax, (folder, title) in zip(axes, titles.items()):
    start, curves = falls(HERE / folder)
    for arm, pts in curves.items():
        its = [0] + sorted(pts)
        ax.plot(its, [100 * start] + [100 * pts[i] for i in its[1:]],
                "s--" if arm in ("resumed", "freshrobots", "jitresumed") else "o-", color=COLORS[arm],
                label=LABELS[arm])
    ax.axhline(5.0, color="k", ls="--", lw=1, label="issue 8's target (< 5 %)")
    ax.set_title(title, fontsize=10)
    ax.set_xlabel("iterations after the reference's 9500 (6144 env steps each)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
axes[0].set_ylabel("falls (% of 256 robots, training_pushes)")
axes[0].set_ylim(0, 65)
fig.tight_layout()
fig.savefig(HERE / "falls.png", dpi=110)
print(HERE / "falls.png")
