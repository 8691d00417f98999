"""Build a report from synthetic evaluate outputs without Hydra (the library path the stage uses)."""

from __future__ import annotations

from pathlib import Path

from pipeline.report.build import Settings, write_report
from pipeline.report.inputs import add_optional, read_evaluate
from report.synthetic import MODELS, write_evaluate

DEFAULTS = {"title": "plan2evolve report", "digits": 2, "published": True, "plots": True, "html": True, "dpi": 60,
            "value_labels_max": 4}  # fmt: skip


def make_report(tmp_path: Path, models: dict = MODELS, **settings) -> Path:
    """Write evaluate outputs under tmp_path/demo and the report into tmp_path/demo/report; returns that folder."""
    evaluate = write_evaluate(tmp_path, models=models)
    inputs = read_evaluate(evaluate, "demo")
    add_optional(inputs, tmp_path / "demo")
    out = tmp_path / "demo" / "report"
    out.mkdir(parents=True, exist_ok=True)
    write_report(inputs, out, Settings(**{**DEFAULTS, **settings}))
    return out
