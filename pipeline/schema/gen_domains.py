"""gen_domains: where each family's domain comes from, and how generated ones are checked (conf/gen_domains/)."""

from __future__ import annotations

from dataclasses import dataclass, field

from pipeline.schema.fields import MAX_SECONDS, choices, rule
from pipeline.schema.planner import PlannerMode
from pipeline.schema.sample import Generic

Source = choices("Source", ("reference", "llm", "learn"))
SamRegime = choices("SamRegime", ("auto", "positive", "exact"))


@dataclass
class Validation:
    sampled_problems: int = field(metadata=rule(min=0))
    sizes: int = field(metadata=rule(min=1))  # the sampled problems cycle through the family's smallest sizes
    seed: int
    # Not speed: a domain whose check times out fails the suite.
    timeout: float = field(metadata=rule(gt=0, max=MAX_SECONDS, expect="seconds > 0, at most a week"))
    planner: PlannerMode


@dataclass
class Quality:
    problems: int = field(metadata=rule(min=0))
    timeout: float = field(metadata=rule(gt=0, max=MAX_SECONDS, expect="seconds > 0, at most a week"))
    seed: int


@dataclass
class GenDomains:
    source: Source
    max_repairs: int = field(metadata=rule(min=0))
    prune: bool
    max_prune_checks: int = field(metadata=rule(min=0))
    demos: int = field(metadata=rule(min=1))
    demos_seed: int
    sam_regime: SamRegime
    prompt_demos: int = field(metadata=rule(min=0))
    prompt_examples: int = field(metadata=rule(min=0))
    walk: Generic  # the generic sampler's walks for folders without a generator (sample.generic)
    validation: Validation
    quality: Quality
