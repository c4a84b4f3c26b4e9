"""Session 10 (README.md): falls over every push phase at each evaluated checkpoint (seed 0, 256 robots; held out:
seed 1, 512 robots, hollow), and the training episodes that end in a fall (the mean over 100 iterations), per arm.

    python results/push_recovery/plot_session10.py   # -> falls_session10.png
"""
import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plot_common import HERE, rows, save, window_sums  # noqa: E402

ARMS = {  # label: (training metrics, evaluations "<prefix>_<iteration>" in eval_s10 (and eval_s9), colour)
    "session 9's default, continued (push every 5 s)": ("s9_swcp", "swcp", "tab:gray"),
    "lateral foot error free (from 4500)": ("s10_lat", "lat", "tab:olive"),
    "push every 2.5 s (from 4500)": ("s10_p25", "p25", "tab:blue"),
    "  then non-foot termination (from 5500)": ("s10_nf", "nf", "tab:red"),
    "  then the push every 5 s again (from 6500)": ("s10_nf5", "nf5", "tab:green"),
}


def falls(d):
    m = json.loads((d / "metrics.json").read_text())
    return m["iteration"], 100 * (1 - m["robustness"]["training_pushes"]["survival_rate"])


fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(12, 4.2))
ax0.axhline(5.0, color="k", ls="--", lw=1, label="target (5 %)")
start = falls(HERE / "eval_s9" / "swcp_4500")
for label, (metrics, prefix, colour) in ARMS.items():
    dirs = [d for ev in ("eval_s9", "eval_s10") for d in (HERE / ev).glob(f"{prefix}_[0-9]*")
            if d.name.count("_") == 1]
    points = sorted(falls(d) for d in dirs)
    branch = {"lat": start, "p25": start, "nf": falls(HERE / "eval_s10" / "p25_5500")}.get(prefix)
    if prefix == "nf5" and (HERE / "eval_s10" / "nf_6500").is_dir():
        branch = falls(HERE / "eval_s10" / "nf_6500")
    if points and branch:
        points = [branch] + points
    if points:
        x, y = zip(*points)
        ax0.plot(x, y, "o-", color=colour, label=label)
    held = sorted(falls(d) for d in (HERE / "eval_s10").glob(f"heldout_{prefix}_[0-9]*"))
    if held:
        x, y = zip(*held)
        ax0.plot(x, y, "o", mfc="none", color=colour)
    r = [row for row in rows(metrics) if row["train/iteration"] > 4000 and "train/fall_fraction" in row]
    if r:
        k = 100
        ep = [row["train/episodes_done"] for row in r]
        fell = [row["train/episodes_done"] * row["train/fall_fraction"] for row in r]
        it = [row["train/iteration"] for row in r][k - 1:]
        ax1.plot(it, [100 * f / max(e, 1) for f, e in zip(window_sums(fell, k), window_sums(ep, k))],
                 color=colour, label=label)
ax0.set(xlabel="iteration", ylabel="falls, training push at any phase (%)",
        title="Evaluation (256 robots, seed 0; hollow: held out)")
ax1.set(xlabel="iteration", ylabel="training episodes ending in a fall (%)",
        title="Training (its own pushes and termination)")
save(fig, (ax0, ax1), "falls_session10")
