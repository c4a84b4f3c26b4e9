"""What the session plots share: this folder and its training metrics (``<name>_metrics.jsonl.gz``)."""
import gzip
import json
from pathlib import Path

HERE = Path(__file__).resolve().parent


def rows(name):
    """The rows of ``<name>_metrics.jsonl.gz`` here, one dict per iteration ([] if the file is absent)."""
    path = HERE / f"{name}_metrics.jsonl.gz"
    return [json.loads(line) for line in gzip.open(path, "rt")] if path.is_file() else []
