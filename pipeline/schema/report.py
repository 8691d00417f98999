"""report: tables and plots from evaluate's results (conf/report/default.yaml)."""

from __future__ import annotations

from dataclasses import dataclass, field

from pipeline.evaluation.summary import FAMILY_MEAN, POOLED
from pipeline.schema.fields import choices, rule

Overall = choices("Overall", (POOLED, FAMILY_MEAN))


def _run_name(value) -> str | None:
    return None if str(value).strip() else "a run name or a run folder, not an empty text"


@dataclass
class Report:
    title: str = field(metadata=rule(min_len=1))
    digits: int = field(metadata=rule(min=0, max=6))
    published: bool
    plots: bool
    html: bool
    dpi: int = field(metadata=rule(min=1))
    value_labels_max: int = field(metadata=rule(min=0))
    overall: Overall
    overall_exclude: list[str]
    compare_runs: list[str] = field(metadata=rule(each=_run_name))
    # A task kind adds keys of its own here, its report section's settings (pipeline.schema.register_keys).
