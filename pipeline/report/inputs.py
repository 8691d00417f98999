"""What the report shows: evaluate's summary (required) and the optional outputs of earlier stages.

The report never recomputes a metric: every number comes from evaluate's
``summary``, which aggregates the validator's verdicts. The optional inputs
(gen_domains' domain results, make_cot's dataset statistics, each training
method's metrics) are read through ``ctx.read`` (``MakeCot.stats``, ...) only when their
stage finished in this run; a stage that did not is simply left out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from pipeline.errors import InputFileError
from pipeline.records import DomainResult
from pipeline.report import published
from pipeline.stages import registry
from pipeline.stages.evaluate import Evaluate
from pipeline.stages.gen_domains import GenDomains
from pipeline.stages.make_cot import MakeCot
from pipeline.stages.sample_problems import SampleProblems
from pipeline.train.methods import methods

SPLIT_ORDER = ("seen", "unseen")


@dataclass
class ReportInputs:
    run: str
    families: dict[str, str]  # family -> split, seen first, then unseen, then any other
    bins: list[str]
    models: dict[str, dict]  # evaluate's summary["models"], numbers cleaned (NaN -> None)
    quality: dict[str, dict] = field(default_factory=dict)  # family -> gen_domains result (with "quality")
    domain_source: str | None = None  # where gen_domains' domains came from (reference, llm, learn), when it ran
    dataset: dict | None = None  # make_cot's stats.json
    training: dict[str, dict] = field(default_factory=dict)  # training method -> that stage's metrics
    eval_config: dict = field(default_factory=dict)  # evaluate's `eval` config, from its manifest ({} if absent)
    cot_config: dict = field(default_factory=dict)  # make_cot's config (cot, llm, model), from its manifest
    overall: dict = field(default_factory=dict)  # how the overall columns aggregate (report.overall*, see overall.py)
    sampling: dict[str, dict] = field(default_factory=dict)  # sample_problems' per-family summary, when it ran
    compared: list = field(default_factory=list)  # report.compare_runs: runs.Run of the other runs, in order
    # per row, {problem id: solved} of the answers no task kind's section reads (summary.solved); {}: not read
    solved: dict[str, dict[str, bool]] = field(default_factory=dict)


def clean(value):
    """JSON-safe copy: NaN and infinities become None (JSON has no NaN; a table shows them as missing)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: clean(v) for k, v in value.items()}
    if isinstance(value, list):
        return [clean(v) for v in value]
    return value


def order_families(families: dict[str, str]) -> dict[str, str]:
    """Seen families first, then unseen, then others; the paper's column order first within each."""
    paper = list(published.FAMILIES.values())

    def key(item: tuple[int, tuple[str, str]]):
        index, (name, split) = item
        split_rank = SPLIT_ORDER.index(split) if split in SPLIT_ORDER else len(SPLIT_ORDER)
        return split_rank, paper.index(name) if name in paper else len(paper), index

    return dict(pair for _, pair in sorted(enumerate(families.items()), key=key))


def _bins(summary: dict, models: dict[str, dict]) -> list[str]:
    bins = list(summary.get("bins") or [])
    for m in models.values():  # a bin only a model's breakdown names still gets a column
        bins += [b for b in (m.get("by_bin") or {}) if b not in bins]
    return bins


def from_summary(summary, where: str, run: str) -> ReportInputs:
    """The report's inputs from evaluate's summary (``where``: the file, for messages)."""
    if not isinstance(summary, dict):
        raise InputFileError(f'{where}: expected a JSON object (evaluate\'s summary: {{"families", "bins", "models"}})')
    summary = clean(summary)
    models = summary.get("models")
    if not isinstance(models, dict):
        raise InputFileError(f'{where}: expected a "models" object (model name -> results)')
    for name, m in models.items():
        if not isinstance(m, dict) or not isinstance(m.get("overall"), dict):
            raise InputFileError(f"{where}: model '{name}' has no \"overall\" results object")
    families = dict(summary.get("families") or {})
    for m in models.values():  # tolerate a family that only a model's breakdown names
        for fam in m.get("by_family") or {}:
            families.setdefault(fam, "?")
    return ReportInputs(run=run, families=order_families(families), bins=_bins(summary, models), models=models)


def add_domains(inputs: ReportInputs, results: list[DomainResult]) -> None:
    """gen_domains' results: where the domains came from, and the quality of those it measured."""
    inputs.domain_source = ", ".join(dict.fromkeys(r.source for r in results))
    for r in results:
        if isinstance(r.quality, dict):
            inputs.quality[r.family] = clean(
                {"family": r.family, "source": r.source, "status": r.status, "quality": r.quality}
            )


def manifest_config(manifest, *keys: str) -> dict:
    """``manifest["config"]`` limited to ``keys`` (a stage's config as it ran); {} where a manifest lacks it."""
    config = manifest.get("config") if isinstance(manifest, dict) else None
    if not isinstance(config, dict):
        return {}
    return {k: config[k] for k in keys if isinstance(config.get(k), dict)}


def read_inputs(ctx) -> ReportInputs:
    """Everything the report shows, read through ``ctx`` (optional stages only when they finished)."""
    inputs = from_summary(ctx.read(Evaluate.summary), str(ctx.path(Evaluate.summary)), str(ctx.cfg.run))
    inputs.eval_config = manifest_config(ctx.upstream.get(Evaluate.name), "eval").get("eval", {})
    if ctx.finished(GenDomains):
        add_domains(inputs, ctx.read(GenDomains.domains))
    if ctx.finished(SampleProblems):
        manifest = ctx.upstream.get(SampleProblems.name) or {}
        inputs.sampling = clean(((manifest.get("summary") or {}).get("families")) or {})
    if ctx.finished(MakeCot):
        inputs.dataset = clean(ctx.read(MakeCot.stats))
        inputs.cot_config = manifest_config(ctx.upstream.get(MakeCot.name), "cot", "llm", "model")
    for name in methods():
        if ctx.finished(name):
            inputs.training[name] = clean(ctx.read(registry()[name].metrics))
    return inputs
