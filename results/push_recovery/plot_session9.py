"""Session 9 (README.md): falls over every push phase at each evaluated checkpoint, and the training count of
feet down in their planned swing (``reward/swing_contact``, the mean of 100 iterations), per arm.

    python results/push_recovery/plot_session9.py   # -> falls_session9.png
"""
import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plot_common import HERE, rows, save, window_sums  # noqa: E402

ARMS = {  # label: (training metrics, evaluations "<dir>_<iteration>", colour)
    "hip_mean 0": ("s9_hip0", "hip0", "tab:gray"),
    "stance width + air-time target 0.3 s": ("s9_swair", "swair", "tab:olive"),
    "stance width + swing contact": ("s9_swc", "swc", "tab:blue"),
    "  then foot weight 0.3": ("s9_swc03", "swc03", "tab:cyan"),
    "  then termination -200": ("s9_swct", "swct", "tab:red"),
    "  then 1500 more (asked with pushes every 2.5 s, trained with 5 s; shipped at 4500)": ("s9_swcp", "swcp", "tab:green"),
}


fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(12, 4.2))
ax0.axhline(23.4, color="k", ls=":", lw=1, label="previous default (23.4 %)")
ax0.axhline(5.0, color="k", ls="--", lw=1, label="target (5 %)")
for label, (metrics, prefix, colour) in ARMS.items():
    points = []
    for d in sorted((HERE / "eval_s9").glob(f"{prefix}_[0-9]*")):
        if d.name.count("_") != 1:
            continue  # *_fixed, *_full
        m = json.loads((d / "metrics.json").read_text())
        points.append((m["iteration"], 100 * (1 - m["robustness"]["training_pushes"]["survival_rate"])))
    if points and label.startswith("  then"):  # branches of the shipped arm: start at its 3000
        m = json.loads((HERE / "eval_s9" / "swc_3000" / "metrics.json").read_text())
        points.append((3000, 100 * (1 - m["robustness"]["training_pushes"]["survival_rate"])))
    if points:
        x, y = zip(*sorted(points))
        ax0.plot(x, y, "o-", color=colour, label=label)
    r = [row for row in rows(metrics) if "reward/swing_contact" in row]
    if r:
        it = [row["train/iteration"] for row in r]
        v = [row["reward/swing_contact"] for row in r]
        k = 100
        ax1.plot(it[k - 1:], [x / k for x in window_sums(v, k)], color=colour, label=label)
ax0.set(xlabel="iteration", ylabel="falls, training push at any phase (%)", title="Evaluation (256 robots, seed 0)")
ax1.set(xlabel="iteration", ylabel="feet down in their planned swing (per step)",
        title="Training: swing-contact count (arms with the term)")
save(fig, (ax0, ax1), "falls_session9")
