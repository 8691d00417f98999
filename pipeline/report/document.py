"""The report as a list of neutral blocks, and its Markdown writer.

Tables and text are built once as blocks; ``to_markdown`` here and
``html.to_html`` render the same blocks, so report.md and report.html can
never disagree about a number.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

MISSING = "–"  # a cell with no value (no problems there, or not measured)


@dataclass
class Heading:
    text: str
    level: int = 2


@dataclass
class Text:
    """A plain paragraph (no markup: both writers escape it their own way)."""

    text: str


@dataclass
class Row:
    cells: list[str]


@dataclass
class GroupLabel:
    """A row that labels the rows after it (e.g. the paper's published rows)."""

    text: str


@dataclass
class Table:
    header: list[str]
    rows: list[Row | GroupLabel]
    # Optional spanning header above `header`: (label, columns spanned); HTML draws it, Markdown folds it in.
    groups: list[tuple[str, int]] = field(default_factory=list)
    note: str = ""


@dataclass
class Image:
    file: str  # relative to the report folder
    alt: str


Block = Heading | Text | Table | Image


def fmt(value, digits: int) -> str:
    """A number for a table cell: fixed decimals (a rate of 1 reads 1.00); None, NaN, infinities read as missing.

    Counts pass digits=0.
    """
    if value is None:
        return MISSING
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return f"{value:.{digits}f}" if math.isfinite(value) else MISSING
    return str(value)


def _md_cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _md_header(table: Table) -> list[str]:
    """Fold the spanning groups into the column names: Markdown tables have one header row."""
    if not table.groups:
        return list(table.header)
    labels: list[str] = []
    for label, span in table.groups:
        labels += [label] * span
    return [f"{h} ({g})" if g else h for h, g in zip(table.header, labels, strict=False)]


def table_markdown(table: Table) -> str:
    header = _md_header(table)
    lines = [
        "| " + " | ".join(_md_cell(h) for h in header) + " |",
        "|" + "|".join(" --- " for _ in header) + "|",
    ]
    for row in table.rows:
        if isinstance(row, GroupLabel):
            cells = [f"*{_md_cell(row.text)}*"] + [""] * (len(header) - 1)
        else:
            cells = [_md_cell(c) for c in row.cells]
        lines.append("| " + " | ".join(cells) + " |")
    if table.note:
        lines += ["", f"*{table.note}*"]
    return "\n".join(lines)


def to_markdown(blocks: list[Block]) -> str:
    parts = []
    for block in blocks:
        if isinstance(block, Heading):
            parts.append("#" * block.level + " " + block.text)
        elif isinstance(block, Text):
            parts.append(block.text)
        elif isinstance(block, Table):
            parts.append(table_markdown(block))
        elif isinstance(block, Image):
            parts.append(f"![{block.alt}]({block.file})")
        else:  # a new block type must get a writer, not vanish
            raise TypeError(f"unknown report block {block!r}")
    return "\n\n".join(parts) + "\n"
