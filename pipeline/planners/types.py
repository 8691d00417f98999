"""What a planner call gives back: its status and its result.

Kept apart from :mod:`pipeline.planners` so that the backends (which build
results) and the interface (which dispatches to the backends) import these
types from one module and not from each other.
"""

from __future__ import annotations

import enum
from dataclasses import asdict, dataclass, field

from pipeline.records.rejection import Reason


class SolveStatus(enum.StrEnum):
    SOLVED = "solved"
    UNSOLVABLE = "unsolvable"  # proved: no plan exists
    NOT_FOUND = "not_found"  # an incomplete search gave up; a plan may exist
    TIMEOUT = "timeout"
    MEMOUT = "memout"
    ERROR = "error"

    @property
    def found(self) -> bool:
        return self is SolveStatus.SOLVED

    @property
    def reason(self) -> Reason:
        """The rejection reason of a call that found no plan (what reports count by)."""
        if self.found:
            raise ValueError("a solved call is not a rejection")
        return _REASONS[self]


# The rejection reason of each failed status (timeouts and memouts: a larger budget may find a plan).
_REASONS = {
    SolveStatus.UNSOLVABLE: Reason.UNSOLVABLE,
    SolveStatus.NOT_FOUND: Reason.NOT_FOUND,
    SolveStatus.TIMEOUT: Reason.TIMEOUT,
    SolveStatus.MEMOUT: Reason.MEMOUT,
    SolveStatus.ERROR: Reason.PLANNER_ERROR,
}


@dataclass
class SolveResult:
    status: SolveStatus
    mode: str
    planner: str
    plan: list[str] = field(default_factory=list)
    states: list[list[str]] = field(default_factory=list)  # initial state, then one per step
    optimal: bool = False  # the plan is proved optimal
    seconds: float = 0.0
    stats: dict = field(default_factory=dict)
    message: str = ""
    length_raw: int | None = None  # the planner's plan length before action elimination (None: not run)
    cost: float | None = None  # the plan's :action-costs total as the validator sums it (its length without costs)

    @property
    def length(self) -> int | None:
        return len(self.plan) if self.status.found else None

    def to_dict(self, with_states: bool = True) -> dict:
        d = asdict(self)
        d["status"] = self.status.value
        d["length"] = self.length
        if not with_states:
            d.pop("states")
        return d
