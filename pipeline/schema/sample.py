"""sample: problems per family with plan-length control (conf/sample/default.yaml)."""

from __future__ import annotations

from dataclasses import dataclass, field
from itertools import pairwise
from typing import Any

from pipeline.schema.fields import MAX_SECONDS, choices, rule
from pipeline.schema.planner import PlannerMode

Dedupe = choices("Dedupe", ("exact", "renaming"))
Holdout = choices("Holdout", ("exact", "renaming"))
EvalLengths = choices("EvalLengths", ("uniform", "train"))


def _increasing(edges: list[float]) -> str | None:
    if len(edges) >= 2 and all(b > a for a, b in pairwise(edges)):
        return None
    return "expected increasing bin edges such as [0, 10, 20, 30, .inf]"


@dataclass
class GoalAtoms:
    min: int = field(metadata=rule(min=1))
    max: int = field(metadata=rule(min=1))


@dataclass
class Generic:
    goal_atoms: GoalAtoms
    max_walk: int = field(metadata=rule(min=1))
    pre_walk: int = field(metadata=rule(min=0))


@dataclass
class Counts:
    train: int = field(metadata=rule(min=0))
    eval: int = field(metadata=rule(min=0))


@dataclass
class Sample:
    n: int = field(metadata=rule(min=1))
    # Per family name: its own train and eval problem counts instead of n and eval_ratio (the paper's numbers).
    counts: dict[str, Counts]
    # Per family name: sizes and length in family.yaml's form, replacing the folder's for sampling
    # (pipeline.sampling.quotas.as_sampled checks them; sample_problems reports what is wrong).
    families: dict[str, dict[str, Any]]
    seed: int
    eval_ratio: float = field(metadata=rule(min=0, lt=1))
    bins: list[float] = field(metadata=rule(check=_increasing))
    train_ratio: list[float] = field(metadata=rule(min=0, min_len=1))
    # The eval split's spread over the bins where family.yaml gives no eval_ratio: uniform (an evaluation set)
    # or train (train_ratio: a random holdout such as the paper's 10% eval-loss split).
    eval_lengths: EvalLengths
    max_draws_per_problem: int = field(metadata=rule(min=1))
    give_up_after: int = field(metadata=rule(min=1))
    # Not speed: a batch's sizes are steered by what the draws before the batch filled, so the
    # batch size changes which problems are drawn.
    batch: int = field(metadata=rule(min=1))
    dedupe: Dedupe
    # What keeps the eval split apart from the train split: exact (no problem in both) or renaming (no problem
    # in one split is a renaming of one in the other: a class of renamings stays in the split it first went to).
    holdout: Holdout
    # True: the run's benchmark stage runs first and no training draw is a renaming of one of its problems
    # (the same fingerprint as holdout=renaming), so that no test problem is trained on.
    benchmark_holdout: bool
    # False: a family bin short of its quota fails sample_problems and benchmark (exit 1, naming family, bin and
    # shortfall) instead of a warning (pipeline.sampling.shortfall); experiment=paper sets it. Not hashed (speed):
    # it says whether a stage ends, never what it draws.
    allow_shortfall: bool = field(metadata=rule(speed=True))
    labeler: PlannerMode  # labels optimal lengths, for a family whose family.yaml names no labeler
    optimal_timeout: float = field(metadata=rule(gt=0, max=MAX_SECONDS, expect="seconds > 0, at most a week"))
    fallback_mode: PlannerMode
    fallback_timeout: float = field(metadata=rule(gt=0, max=MAX_SECONDS, expect="seconds > 0, at most a week"))
    # Seconds a family's generator may take for one draw (pipeline.sampling.deadline). Speed, as llm.timeout: a
    # draw past it is rejected for this run but never cached, so the limit changes no cached draw.
    generator_timeout: float = field(
        metadata=rule(gt=0, max=MAX_SECONDS, speed=True, expect="seconds > 0, at most a week")
    )
    generic: Generic
