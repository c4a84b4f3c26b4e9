"""Training curves from a run's per-iteration metrics: reading the log, smoothing, steps to a criterion.

Shared by the ablation tool (``synloco.eval.ablation``) and ``benchmarks/learning_efficiency.py``.
A metrics log is one JSON row per iteration (``metrics.jsonl``, or gzip-compressed ``.jsonl.gz``).
"""

from __future__ import annotations

import gzip
import json
from pathlib import Path

import numpy as np


def load_metrics(path: str | Path) -> list[dict]:
    """The rows of a metrics log (``.jsonl``, or gzip-compressed ``.jsonl.gz``)."""
    path = Path(path)
    text = gzip.decompress(path.read_bytes()).decode() if path.suffix == ".gz" else path.read_text()
    return [json.loads(line) for line in text.splitlines() if line.strip()]


def series(history: list[dict], key: str) -> np.ndarray:
    """``key`` per iteration (NaN where missing; ``train/lr_mean`` falls back to ``train/lr``)."""
    fallback = "train/lr" if key == "train/lr_mean" else key
    return np.array([np.nan if h.get(key, h.get(fallback)) is None else float(h.get(key, h.get(fallback)))
                     for h in history])


def moving_average(x: np.ndarray, window: int) -> np.ndarray:
    """Trailing mean over ``window`` values (fewer at the start), NaNs skipped."""
    out = np.full(len(x), np.nan)
    for i in range(len(x)):
        w = x[max(0, i - window + 1):i + 1]
        if np.isfinite(w).any():
            out[i] = np.nanmean(w)
    return out


def steps_to_reach(history: list[dict], threshold: float, window: int) -> float | None:
    """Env steps at the first iteration whose moving-average linear-velocity error is under ``threshold``
    (the training commands' ``train/lin_vel_error``), or None when no iteration is."""
    err = moving_average(series(history, "train/lin_vel_error"), window)
    hit = np.flatnonzero(err < threshold)
    return float(history[hit[0]]["train/frames"]) if len(hit) else None
