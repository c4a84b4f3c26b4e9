"""Falls against iterations for the three arms (reads eval/<arm>_<iteration>/metrics.json).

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
          "freshrobots": "synloco resumed, fresh robots (diagnostic)"}
curves = defaultdict(dict)
ref = json.loads((HERE / "eval" / "reference_it9500" / "metrics.json").read_text())
start = 1.0 - ref["robustness"]["training_pushes"]["survival_rate"]
for d in sorted((HERE / "eval").iterdir()):
    arm, _, it = d.name.partition("_")
    if arm in LABELS and it.isdigit():
        m = json.loads((d / "metrics.json").read_text())["robustness"]["training_pushes"]
        curves[arm][int(it)] = 1.0 - m["survival_rate"]
fig, ax = plt.subplots(figsize=(6.4, 4.0))
for arm, pts in curves.items():
    its = [0] + sorted(pts)
    ax.plot(its, [100 * start] + [100 * pts[i] for i in its[1:]], "o-" if arm not in ("resumed", "freshrobots") else "s--",
            label=LABELS[arm])
ax.axhline(5.0, color="k", ls="--", lw=1, label="issue 8's target (< 5 %)")
ax.set_xlabel("iterations after the reference's 9500 (6144 env steps each)")
ax.set_ylabel("falls (% of 256 robots, training_pushes)")
ax.set_ylim(0, None)
ax.grid(alpha=0.3)
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(HERE / "falls.png", dpi=120)
print(HERE / "falls.png")
