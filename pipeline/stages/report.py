"""report: evaluate's results as tables, pictures and one page.

Reads ``<run>/evaluate/summary.json`` (required) and, when those stages
finished, gen_domains' domain quality and make_cot's ``stats.json``. Writes
``report.md`` (with PNGs beside it), ``report.html`` (self-contained) and
``results.json``. It measures nothing itself: every measured number is
evaluate's, and the paper's published Table 1 rows are labelled as such.
"""

from __future__ import annotations

import logging

from omegaconf import DictConfig

from pipeline.report.build import Settings, write_report
from pipeline.report.inputs import add_optional, read_evaluate
from pipeline.stages import Stage, register

log = logging.getLogger("pipeline.report")


def _settings(r: DictConfig) -> Settings:
    return Settings(title=str(r.title), digits=int(r.digits), published=bool(r.published), plots=bool(r.plots),
                    html=bool(r.html), dpi=int(r.dpi), value_labels_max=int(r.value_labels_max))  # fmt: skip


@register
class Report(Stage):
    name = "report"
    requires = ("evaluate",)
    config_keys = ("report",)
    rejected_file = None  # nothing is dropped: the report shows every model evaluate wrote

    def validate_config(self, cfg: DictConfig) -> list[str]:
        r = cfg.get("report")
        if r is None:
            return ["report: missing (conf/report/default.yaml)"]
        problems = []
        for key in ("published", "plots", "html"):
            if not isinstance(r.get(key), bool):
                problems.append(f"report.{key}={r.get(key)!r}: expected true or false")
        d = r.get("digits")
        if not isinstance(d, int) or isinstance(d, bool) or not 0 <= d <= 6:
            problems.append(f"report.digits={d!r}: expected a whole number from 0 to 6")
        for key in ("dpi", "value_labels_max"):
            v = r.get(key)
            if not isinstance(v, int) or isinstance(v, bool) or v < (1 if key == "dpi" else 0):
                problems.append(f"report.{key}={v!r}: expected a whole number >= {1 if key == 'dpi' else 0}")
        if not isinstance(r.get("title"), str) or not r.get("title").strip():
            problems.append(f"report.title={r.get('title')!r}: expected a non-empty text")
        return problems

    def run(self, ctx) -> dict:
        inputs = read_evaluate(ctx.upstream_dir("evaluate"), str(ctx.cfg.run))
        add_optional(inputs, ctx.run_dir)
        files = write_report(inputs, ctx.dir, _settings(ctx.cfg.report))
        report = ctx.dir / files["report"]
        log.info("report: %s", report)
        return {
            "report": str(report),
            "files": files,
            "models": list(inputs.models),
            "counts": {"models": len(inputs.models), "families": len(inputs.families), "files": len(files)},
        }
