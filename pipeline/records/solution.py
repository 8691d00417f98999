"""A plan of a problem, with its state trace, as solve writes it."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from pipeline.records.base import Record

# oracle: a closed-loop kind's reference episode (grid: shortest paths on the agent's own map, exploring first)
PLAN_KINDS = ("optimal", "ff", "suboptimal", "oracle")


@dataclass
class Solution(Record):
    """One valid plan. ``plan_kind``: optimal | ff | suboptimal | oracle; ``states``: the trace, one atom list a step.

    ``best_known``: a suboptimal plan that is the problem's reference (its labeller could not prove
    optimality); ``same_as``: this plan equals the one of that kind (the FF plan is often optimal);
    ``length_raw``: the planner's own length when action elimination (``solve.eliminate``) shortened
    its plan to ``length`` (equal when nothing went; None: no elimination ran); ``cost``: the plan's
    ``:action-costs`` total (its length in a domain without costs; None in records written before costs).
    """

    problem_id: str
    family: str
    split: str
    length_bin: str
    reference_length: int
    plan_kind: str
    plan: list[str]
    length: int
    states: list[list[str]]
    planner: str
    seconds: float
    best_known: bool = False
    same_as: str | None = None
    length_raw: int | None = None
    cost: float | None = None
    # What a kind keeps beyond the plan and its states (grid: every step's Turn, the move chosen there).
    data: dict[str, Any] = field(default_factory=dict)
