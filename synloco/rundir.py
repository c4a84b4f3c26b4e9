"""A training run's folder: one run per folder, one log row per iteration, no partial files.

``train`` claims its ``run_dir`` (:func:`claim_run_dir`): a folder that already
holds a run (``metrics.jsonl`` or ``checkpoint_last.pt``) is refused unless the
run resumes a checkpoint inside it. Resuming into the same folder redoes the
iterations after the checkpoint, so :func:`start_run_files` drops their old rows
from ``metrics.jsonl`` and deletes the ``.tmp`` files a killed checkpoint write left.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from synloco.checkpoint import remove_partial_writes

METRICS = "metrics.jsonl"
RUN_FILES = (METRICS, "checkpoint_last.pt")  # a folder with one of these holds a run


def claim_run_dir(run_dir: Path, resume: str | None) -> None:
    """Raise ``ValueError`` when ``run_dir`` holds another run than the one ``resume`` continues."""
    held = [name for name in RUN_FILES if (run_dir / name).exists()]
    if not held or (resume and Path(resume).resolve().parent == run_dir.resolve()):
        return
    raise ValueError(f"run_dir {str(run_dir)!r} already holds a run ({', '.join(held)}); two runs never share a "
                     f"folder: continue it with resume={str(run_dir / 'checkpoint_last.pt')!r} or give another "
                     "run_dir")


def resumes_last(resume: str | None, run_dir: Path) -> bool:
    """Whether ``resume`` is ``run_dir``'s own ``checkpoint_last.pt`` (then it already holds the start state)."""
    return bool(resume) and Path(resume).resolve() == (run_dir / "checkpoint_last.pt").resolve()


def trim_metrics(path: Path, iteration: int) -> int:
    """Drop the rows of ``path`` after ``iteration`` (they are redone) and any cut-short line, atomically;
    returns how many."""
    if not path.is_file():
        return 0
    lines = [line for line in path.read_text().splitlines() if line.strip()]
    keep = [line for line in lines if _iteration(line) <= iteration]
    if len(keep) < len(lines):
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_text("".join(line + "\n" for line in keep))
        os.replace(tmp, path)
    return len(lines) - len(keep)


def logged_rows(path: Path, iteration: int) -> list[dict]:
    """The rows of the metrics file ``path`` up to ``iteration`` (none when it is missing; cut-short lines skipped)."""
    lines = path.read_text().splitlines() if path.is_file() else []
    return [json.loads(line) for line in lines if _iteration(line) <= iteration]  # a cut-short line is at inf


def _iteration(line: str) -> float:
    """The row's ``train/iteration``; inf for a line cut short by a killed write (it is dropped)."""
    try:
        return json.loads(line).get("train/iteration", 0)
    except json.JSONDecodeError:
        return float("inf")


def start_run_files(run_dir: Path, start_iteration: int) -> list[str]:
    """Before the first iteration: old rows after ``start_iteration`` and partial writes removed; returns notes."""
    notes = []
    dropped = trim_metrics(run_dir / METRICS, start_iteration)
    if dropped:
        notes.append(f"{METRICS}: dropped {dropped} rows after iteration {start_iteration} (they are trained again)")
    stale = remove_partial_writes(run_dir)
    if stale:
        notes.append(f"removed partial checkpoint writes {[p.name for p in stale]}")
    return notes
