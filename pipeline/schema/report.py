"""report: tables and plots from evaluate's results (conf/report/default.yaml)."""

from __future__ import annotations

from dataclasses import dataclass, field

from pipeline.schema.fields import rule


@dataclass
class Report:
    title: str = field(metadata=rule(min_len=1))
    digits: int = field(metadata=rule(min=0, max=6))
    published: bool
    plots: bool
    html: bool
    dpi: int = field(metadata=rule(min=1))
    value_labels_max: int = field(metadata=rule(min=0))
