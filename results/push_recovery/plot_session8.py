"""Session 8: falls against iterations for each reward arm, all resumed exactly from the shipped policy's
run at 2000 iterations with the push every 5 s at every phase. Left: evaluation falls (``training_pushes``,
256 robots, the push at 15 +- 1 s; ``eval_s8/``, and ``eval_anyphase/jitter_*`` for the unchanged run).
Right: the fraction of training episodes that ended in a fall, per 100 iterations (``s8_*_metrics.jsonl.gz``).

    python results/push_recovery/plot_session8.py   # writes results/push_recovery/falls_session8.png
"""
import gzip
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = Path(__file__).parent
ARMS = {  # arm: (label, colour, evaluation folder, training metrics)
    "jitter": ("unchanged (session 7's run continued)", "k", HERE / "eval_anyphase", HERE / "jitter_metrics.jsonl.gz"),
    "positive": ("reward.only_positive=true", "C3", HERE / "eval_s8", HERE / "s8_positive_metrics.jsonl.gz"),
    "termination": ("+reward.terms.termination=-200", "C1", HERE / "eval_s8", HERE / "s8_termination_metrics.jsonl.gz"),
    "wide": ("reward.foot_position_width=0.253", "C0", HERE / "eval_s8", HERE / "s8_wide_metrics.jsonl.gz"),
    "widefp": ("width 0.253 + foot_position weight 0.6", "C2", HERE / "eval_s8", HERE / "s8_widefp_metrics.jsonl.gz"),
}


def falls(d: Path) -> float:
    return 1.0 - json.loads((d / "metrics.json").read_text())["robustness"]["training_pushes"]["survival_rate"]


def eval_falls(folder: Path, arm: str) -> dict[int, float]:
    out = {2000: falls(HERE / "eval_anyphase" / "jitter_2000")}  # every arm starts at the shipped policy
    for d in folder.glob(f"{arm}_*"):
        it = d.name[len(arm) + 1:]
        if it.isdigit():
            out[int(it)] = falls(d)
    return dict(sorted(out.items()))


def train_falls(path: Path, lo: int = 1900, hi: int = 4500, w: int = 100) -> dict[int, float]:
    rows = [json.loads(line) for line in gzip.open(path, "rt")]
    out = {}
    for a in range(lo, hi, w):
        rs = [r for r in rows if a < r["train/iteration"] <= a + w and r.get("train/episodes_done")]
        n = sum(r["train/episodes_done"] for r in rs)
        if n >= 300:  # a full window (about 670-780 episodes); a run's last, partial one is left out
            out[a + w] = sum(r["train/episodes_done"] * r["train/fall_fraction"] for r in rs) / n
    return out


fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(11.0, 4.2))
for arm, (label, colour, folder, metrics) in ARMS.items():
    ev = eval_falls(folder, arm)
    if arm == "jitter":
        ev = {k: v for k, v in ev.items() if k >= 2000}
    ax0.plot(list(ev), [100 * v for v in ev.values()], "o-", color=colour, label=label)
    tr = train_falls(metrics)
    ax1.plot(list(tr), [100 * v for v in tr.values()], "-", color=colour, label=label)
ax0.axhline(5.0, color="k", ls="--", lw=1, label="issue 8's target (< 5 %)")
ax0.set_title("evaluation: one push at 15 ± 1 s, 0.5 m/s (256 robots)", fontsize=10)
ax0.set_ylabel("falls (%)")
ax1.set_title("training: episodes ending in a fall (pushes every 5 s), per 100 iterations", fontsize=10)
for ax in (ax0, ax1):
    ax.set_xlabel("iterations of the shipped policy's run (6144 env steps each)")
    ax.set_ylim(0, 50)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig(HERE / "falls_session8.png", dpi=110)
print(HERE / "falls_session8.png")
