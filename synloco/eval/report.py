"""Markdown and CSV evaluation reports, our numbers beside the paper's (SYNLOCO Sec. V).

:func:`write_trunk_table` writes the trunk-state table (ours and
:data:`~synloco.eval.metrics.PAPER_TRUNK_TABLE`) as Markdown and CSV;
:func:`write_report` writes a Markdown report of :class:`Section` s whose
images are linked relative to the report.
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from synloco.eval.metrics import PAPER_TRUNK_TABLE, TRUNK_TABLE_COLUMNS, TRUNK_TABLE_ROWS, trunk_state_table


@dataclass(frozen=True)
class Section:
    """One report section: a title, Markdown text, Markdown tables, then images (PNG paths)."""

    title: str
    text: str = ""
    tables: Sequence[str] = field(default_factory=tuple)
    images: Sequence[str | Path] = field(default_factory=tuple)


def format_number(value: float, digits: int = 3) -> str:
    """``value`` with ``digits`` decimals; ``"/"`` for nan (the paper's mark for "not reported")."""
    return "/" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value:.{digits}f}"


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[object]], digits: int = 3) -> str:
    """A Markdown table; floats get ``digits`` decimals, nan shows as ``/``."""
    if any(len(r) != len(header) for r in rows):
        raise ValueError(f"every row must have {len(header)} cells like the header {list(header)}")

    def cell(v: object) -> str:
        return format_number(v, digits) if isinstance(v, float) else str(v)

    lines = ["| " + " | ".join(map(str, header)) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(cell(v) for v in r) + " |" for r in rows]
    return "\n".join(lines)


def _column_name(col: str | float) -> str:
    return col if isinstance(col, str) else f"{col:g}"


def trunk_table_markdown(ours: Mapping[str, Sequence[float]]) -> str:
    """The trunk-state table with ``ours (paper)`` in each cell; ``ours`` as :func:`trunk_state_table` returns."""
    header = ["trunk state", *(f"{_column_name(c)} m/s" if c != "varying" else c for c in TRUNK_TABLE_COLUMNS)]
    rows = [
        [label, *(f"{format_number(o)} ({format_number(p)})" for o, p in zip(ours[key], PAPER_TRUNK_TABLE[key]))]
        for key, label in TRUNK_TABLE_ROWS.items()
    ]
    return markdown_table(header, rows)


def write_trunk_table(
    stats: Mapping[str | float, Mapping[str, float]], out_dir: str | Path, name: str = "trunk_states"
) -> tuple[Path, Path]:
    """Writes ``<name>.md`` and ``<name>.csv`` of our trunk states beside the paper's; returns both paths.

    ``stats`` maps a command label ("varying", 0.25, 0.5, 0.75, 1.0) to
    :func:`~synloco.eval.metrics.trunk_state_stats`. The CSV has one row per
    trunk state and the columns ``<command>_ours`` and ``<command>_paper``
    (empty where a value is nan); the Markdown cells read ``ours (paper)``.
    """
    ours = trunk_state_table(stats)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    md_path, csv_path = out_dir / f"{name}.md", out_dir / f"{name}.csv"
    md_path.write_text(
        "Trunk states at forward commands (SYNLOCO Sec. V, Table \"Trunk states\"): "
        "ours (paper, real Go1).\n\n" + trunk_table_markdown(ours) + "\n"
    )
    with csv_path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(
            ["trunk_state", *(f"{_column_name(c)}_{who}" for c in TRUNK_TABLE_COLUMNS for who in ("ours", "paper"))]
        )
        for key in TRUNK_TABLE_ROWS:
            cells = [v for pair in zip(ours[key], PAPER_TRUNK_TABLE[key]) for v in pair]
            writer.writerow([key, *("" if math.isnan(v) else f"{v:.6g}" for v in cells)])
    return md_path, csv_path


def write_report(
    out_dir: str | Path, sections: Sequence[Section], title: str = "SYNLOCO evaluation", name: str = "report.md"
) -> Path:
    """Writes ``out_dir/<name>``: the title, then each section; returns its path.

    Images are linked relative to ``out_dir``, so the folder can be moved as a
    whole; a missing image is a FileNotFoundError rather than a broken link.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    parts = [f"# {title}\n"]
    for section in sections:
        parts.append(f"## {section.title}\n")
        if section.text:
            parts.append(section.text.strip() + "\n")
        parts += [table.strip() + "\n" for table in section.tables]
        for image in section.images:
            image = Path(image)
            if not image.is_file():
                raise FileNotFoundError(f"section {section.title!r}: image {image} does not exist")
            link = Path(os.path.relpath(image.resolve(), out_dir.resolve())).as_posix()
            parts.append(f"![{image.stem}]({link})\n")
    path = out_dir / name
    path.write_text("\n".join(parts))
    return path
