"""benchmark: the fixed evaluation sets drawn once on the reference domains (conf/benchmark/default.yaml)."""

from __future__ import annotations

from dataclasses import dataclass, field
from itertools import pairwise

from pipeline.schema.fields import MAX_SECONDS, choices, rule
from pipeline.schema.planner import PlannerMode

Lengths = choices("BenchmarkLengths", ("uniform", "family"))


def _increasing(edges: list[float]) -> str | None:
    if len(edges) >= 2 and all(b > a for a, b in pairwise(edges)):
        return None
    return "expected increasing bin edges such as [0, 10, 20, 30, .inf]"


@dataclass
class BenchmarkSet:
    # Problems of the set, task types drawn at random; or null with per_task_type.
    n: int | None = field(metadata=rule(min=1))
    # Problems per task type (the family's task types), drawn separately; or null with n.
    per_task_type: dict[str, int] | None = field(metadata=rule(min=1))
    # uniform: uniform over benchmark.bins up to max_length; family: family.yaml's length (its eval weights).
    lengths: Lengths


@dataclass
class Labels:
    """How a plain PDDL folder's problems are labelled (benchmark.folder, or eval.benchmark=<a plain folder>)."""

    # The first search, per problem: an optimal mode's plan is the optimal length (reference: optimal).
    mode: PlannerMode
    timeout: float = field(metadata=rule(gt=0, max=MAX_SECONDS, expect="seconds > 0, at most a week"))
    # When the first search finds no plan in time: this planner's plan is the best-known length.
    fallback_mode: PlannerMode
    fallback_timeout: float = field(metadata=rule(gt=0, max=MAX_SECONDS, expect="seconds > 0, at most a week"))
    # Plan-length bins of the labelled problems (their length_bin in the report).
    bins: list[float] = field(metadata=rule(check=_increasing))


@dataclass
class Benchmark:
    seed: int
    bins: list[float] = field(metadata=rule(check=_increasing))
    max_length: int = field(metadata=rule(min=1))
    # Family (a folder under domains/ or a path) -> its set.
    sets: dict[str, BenchmarkSet]
    # A plain PDDL folder (PlanBench's, an IPC domain's) to import instead of drawing the sets; null: draw them.
    folder: str | None = field(metadata=rule(min_len=1, expect="a folder of PDDL files (a domain and its problems)"))
    labels: Labels
