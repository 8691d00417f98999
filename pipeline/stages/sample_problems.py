"""sample_problems: problems per family with plan-length bins and quotas, deduplicated, split.

The stage asks each family's task kind for its problems (``kind.sample``, in
``families`` order); the PDDL kind's sampler is :mod:`pipeline.kinds.pddl.sample`.
How many problems a family gets, and its lengths: ``sample.counts`` or ``sample.n``,
and family.yaml's ``length`` (:mod:`pipeline.sampling.quotas`). Draws are cached by the runner in ``cache.jsonl``,
keyed by everything that
determines them, so a rerun or a resumed run replays them without solving
again; the selection is recomputed, in draw order, and is the same every time.

Outputs: ``problems.jsonl`` (one Problem a line) and the ``pddl`` folder
(``domains/<family>/domain.pddl``, ``problems/<family>/<id>.pddl``; the records'
file paths are relative to it). Every draw not kept is in ``rejected.jsonl``
with its reason; the manifest's summary gives, per family, quotas, what was
filled, the bins that could not be filled and the draws dropped by reason.
"""

from __future__ import annotations

from omegaconf import DictConfig

from pipeline.errors import ConfigError, PipelineError, StageFailed
from pipeline.families import load_family
from pipeline.kinds import kind
from pipeline.kinds.groups import unused_groups
from pipeline.outputs import Output
from pipeline.planners import MODES
from pipeline.records import Problem
from pipeline.sampling.quotas import as_sampled, length_problems
from pipeline.sampling.shortfall import check as check_shortfall
from pipeline.sampling.shortfall import shortfalls
from pipeline.stages import Stage, register, with_kind_groups


def _family_problems(ref: str, sample) -> list[str]:
    """What is wrong with a family folder: its kind, its labeller, its lengths and counts, and what its kind
    checks (PDDL: the examples)."""
    try:
        family = load_family(ref)
        if family.labeler is not None and family.labeler not in MODES:
            return [f"family '{ref}': labeler '{family.labeler}' is not a planner mode ({', '.join(MODES)})"]
        lengths = length_problems(family, sample)
        if lengths:
            return lengths
        return [f"family '{ref}': {p}" for p in kind(family.kind).check_family(as_sampled(family, sample))]
    except ConfigError as exc:  # an unknown kind
        return [f"family '{ref}': {p}" for p in exc.problems]
    except PipelineError as exc:
        return [f"family '{ref}': {exc}"]


@register
class SampleProblems(Stage):
    name = "sample_problems"
    optional = ("gen_domains",)  # its domains, when it ran; else each family's reference domain
    config_keys = with_kind_groups("families", "sample")
    problems = Output("problems", "problems.jsonl", Problem)
    pddl = Output("pddl", "pddl", format="folder")  # the records' domain_file and problem_file are relative to it

    def config_ignored(self, cfg: DictConfig) -> tuple[str, ...]:
        return (*self.config_ignore, *unused_groups(cfg))

    def upstream(self, cfg: DictConfig) -> tuple[str, ...]:
        # sample.benchmark_holdout: the benchmark is drawn first, and its problems are kept out of training.
        return (*self.requires, "benchmark") if cfg.sample.benchmark_holdout else self.requires

    def after(self) -> tuple[str, ...]:
        return (*super().after(), "benchmark")

    def validate_config(self, cfg: DictConfig) -> list[str]:
        # The schema checks each value (pipeline/schema/sample.py); here what spans keys, and the families.
        s = cfg.sample
        problems = []
        if len(s.train_ratio) != len(s.bins) - 1:
            problems.append(f"sample.train_ratio has {len(s.train_ratio)} entries for {len(s.bins) - 1} bins")
        for ref in cfg.families or []:
            problems += _family_problems(ref, s)
        return problems

    def run(self, ctx) -> dict:
        ctx.output_path("pddl").mkdir(parents=True, exist_ok=True)
        problems: list[Problem] = []
        families: dict[str, dict] = {}
        for ref in ctx.cfg.families:
            family = load_family(ref)
            sampled = kind(family.kind).sample(ctx, family)
            problems += sampled.problems
            families[family.name] = {**sampled.summary, "problems": len(sampled.problems)}
        ctx.write("problems", problems)  # written first: what was drawn stays there to read when quotas fail
        check_shortfall(
            "sample_problems",
            [s for name, f in families.items() for s in shortfalls(f.get("unfilled") or {}, name)],
            ctx.cfg.sample.allow_shortfall,
        )
        failed = [name for name, f in families.items() if f["problems"] == 0]
        if failed and len(failed) == len(families):
            dropped = "; ".join(f"{name}: {f.get('dropped') or 'no draws'}" for name, f in families.items())
            raise StageFailed(f"no family produced a problem (dropped by reason: {dropped})")
        return {"families": families, "failed_families": failed}
