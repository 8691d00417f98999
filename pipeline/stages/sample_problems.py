"""sample_problems: problems per family with plan-length bins and quotas, deduplicated, split.

The stage asks each family's task kind for its problems (``kind.sample``, in
``families`` order); the PDDL kind's sampler is :mod:`pipeline.kinds.pddl.sample`.
Draws are cached by the runner in ``cache.jsonl``, keyed by everything that
determines them, so a rerun or a resumed run replays them without solving
again; the selection is recomputed, in draw order, and is the same every time.

Outputs: ``problems.jsonl`` (one Problem a line) and the ``pddl`` folder
(``domains/<family>/domain.pddl``, ``problems/<family>/<id>.pddl``; the records'
file paths are relative to it). Every draw not kept is in ``rejected.jsonl``
with its reason; the manifest's summary gives, per family, quotas, what was
filled, the bins that could not be filled and the draws dropped by reason.
"""

from __future__ import annotations

import itertools

from omegaconf import DictConfig

from pipeline.errors import ConfigError, PipelineError, StageFailed
from pipeline.families import load_family
from pipeline.kinds import kind
from pipeline.outputs import Output
from pipeline.pddl import load_task
from pipeline.planners import MODES
from pipeline.records import Problem
from pipeline.stages import Stage, register


def _family_problems(ref: str) -> list[str]:
    """What is wrong with a family folder: its kind, its labeller, and (PDDL) its example problems."""
    try:
        family = load_family(ref)
        kind(family.kind)
        if family.labeler is not None and family.labeler not in MODES:
            return [f"family '{ref}': labeler '{family.labeler}' is not a planner mode ({', '.join(MODES)})"]
        if family.kind == "pddl":  # other kinds have no PDDL examples to parse
            for example in family.example_problems:
                load_task(family.domain_file, example)
    except ConfigError as exc:  # an unknown kind
        return [f"family '{ref}': {p}" for p in exc.problems]
    except PipelineError as exc:
        return [f"family '{ref}': {exc}"]
    return []


@register
class SampleProblems(Stage):
    name = "sample_problems"
    optional = ("gen_domains",)  # its domains, when it ran; else each family's reference domain
    config_keys = ("families", "sample")
    outputs = (Output("problems", "problems.jsonl", Problem), Output("pddl", "pddl", format="folder"))

    def validate_config(self, cfg: DictConfig) -> list[str]:
        if "sample" not in cfg:
            return ["sample: missing (conf/sample/default.yaml)"]
        s = cfg.sample
        problems = []
        if not isinstance(s.n, int) or s.n < 1:
            problems.append(f"sample.n={s.n!r}: expected a whole number >= 1")
        if not isinstance(s.seed, int):
            problems.append(f"sample.seed={s.seed!r}: expected a whole number")
        if not (0 <= float(s.eval_ratio) < 1):
            problems.append(f"sample.eval_ratio={s.eval_ratio!r}: expected a number in [0, 1)")
        try:
            edges = [float(e) for e in s.bins]
        except (TypeError, ValueError):
            edges = []
        if len(edges) < 2 or any(b <= a for a, b in itertools.pairwise(edges)):
            problems.append(f"sample.bins={list(s.bins)}: expected increasing bin edges such as [0,10,20,30,inf]")
        elif len(s.train_ratio) != len(edges) - 1:
            problems.append(f"sample.train_ratio has {len(s.train_ratio)} entries for {len(edges) - 1} bins")
        if s.dedupe not in ("exact", "renaming"):
            problems.append(f"sample.dedupe={s.dedupe!r}: expected exact or renaming")
        for key in ("labeler", "fallback_mode"):
            if s[key] not in MODES:
                problems.append(f"sample.{key}={s[key]!r}: expected one of {', '.join(MODES)}")
        for key in ("optimal_timeout", "fallback_timeout"):
            if not isinstance(s[key], (int, float)) or s[key] <= 0:
                problems.append(f"sample.{key}={s[key]!r}: expected seconds > 0")
        for ref in cfg.families or []:
            problems += _family_problems(ref)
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
        ctx.write("problems", problems)
        failed = [name for name, f in families.items() if f["problems"] == 0]
        if failed and len(failed) == len(families):
            dropped = "; ".join(f"{name}: {f.get('dropped') or 'no draws'}" for name, f in families.items())
            raise StageFailed(f"no family produced a problem (dropped by reason: {dropped})")
        return {"families": families, "failed_families": failed}
