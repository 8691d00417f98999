"""report: evaluate's results as tables, pictures and one page.

Reads evaluate's ``summary`` (required) and, when those stages finished in
this run, gen_domains' domain results, make_cot's ``stats`` and every training
method's ``metrics``. Writes ``report.md`` (with PNGs beside it),
``report.html`` (self-contained) and ``results.json``. It measures nothing
itself: every measured number is evaluate's, and the paper's published Table 1
rows are labelled as such.
"""

from __future__ import annotations

import logging

from omegaconf import DictConfig

from pipeline.outputs import Output
from pipeline.report import plots
from pipeline.report.build import Settings, render
from pipeline.report.inputs import read_inputs
from pipeline.stages import Stage, register
from pipeline.train.methods import methods

log = logging.getLogger("pipeline.report")


def _settings(r: DictConfig) -> Settings:
    return Settings(title=str(r.title), digits=int(r.digits), published=bool(r.published), plots=bool(r.plots),
                    html=bool(r.html), dpi=int(r.dpi), value_labels_max=int(r.value_labels_max))  # fmt: skip


@register
class Report(Stage):
    name = "report"
    requires = ("evaluate",)
    config_keys = ("report",)
    outputs = (
        Output("report", "report.md", format="text"),
        Output("results", "results.json", format="json"),
        Output("html", "report.html", format="text", optional=True),  # report.html=true
        # the pictures (report.plots=true), drawn by the stage (no record format): success_by_bin.png, ...
        *(Output(f"plot_{kind}", file, format="folder", optional=True) for kind, file in plots.FILES.items()),
    )

    @property
    def optional(self) -> tuple[str, ...]:
        """Shown when they finished in this run (their manifests then count among its inputs)."""
        return ("gen_domains", "make_cot", "base_model", *methods())

    def run(self, ctx) -> dict:
        inputs = read_inputs(ctx)
        r = render(inputs, ctx.dir, _settings(ctx.cfg.report))
        ctx.write("report", r.markdown)
        ctx.write("results", r.results)
        files = {"report": "report.md", "results": "results.json", **r.images}
        if r.html is not None:
            ctx.write("html", r.html)
            files["html"] = "report.html"
        # A rerun with plots or html switched off must not leave the last run's files looking current.
        for out in self.outputs:
            if out.file not in files.values():
                ctx.output_path(out.name).unlink(missing_ok=True)
        report = ctx.output_path("report")
        log.info("report: %s", report)
        return {
            "report": str(report),
            "files": files,
            "models": list(inputs.models),
            "counts": {"models": len(inputs.models), "families": len(inputs.families), "files": len(files)},
        }
