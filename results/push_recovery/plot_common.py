"""What the session plots share: this folder and its training metrics (``<name>_metrics.jsonl.gz``)."""
import gzip
import json
from pathlib import Path

HERE = Path(__file__).resolve().parent


def rows(name):
    """The rows of ``<name>_metrics.jsonl.gz`` here, one dict per iteration ([] if the file is absent)."""
    path = HERE / f"{name}_metrics.jsonl.gz"
    return [json.loads(line) for line in gzip.open(path, "rt")] if path.is_file() else []


def window_sums(values, k=100):
    """Sums of ``values`` over each window of ``k`` consecutive iterations (len(values) - k + 1 of them)."""
    return [sum(values[i - k + 1:i + 1]) for i in range(k - 1, len(values))]


def save(fig, axes, name):
    """Legends on ``axes``, then ``fig`` written to ``<name>.png`` here."""
    for ax in axes:
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(HERE / f"{name}.png", dpi=110)
    print(HERE / f"{name}.png")
