"""report: evaluate's results as tables, pictures and one page.

Reads evaluate's ``summary`` (required) and, when those stages finished in
this run, gen_domains' domain results, make_cot's ``stats`` and every training
method's ``metrics``; with ``report.compare_runs``, the same of other runs'
folders (read directly: they are not this run's upstream). Writes ``report.md``
(with PNGs beside it), ``report.html`` (self-contained) and ``results.json``.
It measures nothing itself: every measured number is evaluate's, and the
paper's published rows (Tables 1-4) are labelled as such.
"""

from __future__ import annotations

import logging

from omegaconf import OmegaConf

from pipeline.evaluation.summary import solved
from pipeline.kinds import kinds
from pipeline.outputs import Output
from pipeline.report import plots
from pipeline.report.build import Settings, render
from pipeline.report.inputs import read_inputs
from pipeline.report.runs import folder_of, read_run
from pipeline.stages import Stage, register
from pipeline.stages.evaluate import Evaluate
from pipeline.train.methods import methods

log = logging.getLogger("pipeline.report")


def _settings(ctx) -> Settings:
    """The report's settings from its typed block (ctx.cfg.report); the kinds' sections read their own keys in the
    group as composed (TaskKind.report_keys)."""
    r = ctx.cfg.report
    return Settings(
        title=r.title,
        digits=r.digits,
        published=r.published,
        plots=r.plots,
        html=r.html,
        dpi=r.dpi,
        value_labels_max=r.value_labels_max,
        overall=r.overall,
        overall_exclude=tuple(r.overall_exclude),
        config=OmegaConf.to_container(ctx.config.report, resolve=True),
    )


def kind_answers(ctx, exclude=()) -> tuple[list, dict[str, dict[str, bool]]]:
    """evaluate's answers that a task kind's report section reads (TaskKind.report_keep: its episodes; none in a
    PDDL-only run), and per row the problems the other answers solved (summary.solved: what the PDDL rows' paired
    tests read; the families ``exclude`` names left out, as the overall columns leave them out). Only the kinds'
    lines become records: a PDDL-only run costs one JSON parse per line, and results
    written before a field was renamed (which EvalAnswer would refuse) still report as before."""
    keeps = [k.report_keep for k in kinds().values()]
    others: list[dict] = []

    def keep(line: dict) -> bool:  # one pass over the file: the lines no kind keeps are set aside as they are
        if any(k(line) for k in keeps):
            return True
        if line.get("family") not in exclude:
            others.append(line)
        return False

    answers = ctx.read(Evaluate.results, keep=keep)
    return answers, solved(others)


def _compared(ctx, s: Settings) -> list:
    """The runs of report.compare_runs (this run's own folder skipped), each read from its folder."""
    outputs, out = ctx.run_dir.parent, []
    for spec in dict.fromkeys(ctx.cfg.report.compare_runs):
        if folder_of(spec, outputs).resolve() == ctx.run_dir.resolve():
            continue
        out.append(read_run(spec, outputs, s.overall, list(s.overall_exclude)))
    return out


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
        return ("gen_domains", "sample_problems", "make_cot", "base_model", *methods())

    def run(self, ctx) -> dict:
        inputs = read_inputs(ctx)
        settings = _settings(ctx)
        inputs.compared = _compared(ctx, settings)
        answers, inputs.solved = kind_answers(ctx, set(settings.overall_exclude))
        r = render(inputs, ctx.dir, settings, answers)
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
            # the other runs are no upstream of this one: their evaluate config hashes say which results were shown
            **({"compared": {run.name: run.eval_hash for run in inputs.compared}} if inputs.compared else {}),
        }
