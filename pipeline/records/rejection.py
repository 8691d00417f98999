"""What a stage dropped and why: one reason enum for the whole pipeline, plus free detail.

``reason`` is what reports count by; ``detail`` says what exactly happened
(the planner's message, the failing precondition, ...).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

from pipeline.records.base import Record


class Reason(StrEnum):
    # planners (sample_problems labels, solve plans, the evaluation's planner row)
    UNSOLVABLE = "unsolvable"
    TIMEOUT = "timeout"
    MEMOUT = "memout"
    PLANNER_ERROR = "planner_error"
    NOT_FOUND = "not_found"
    # sample_problems
    DRAW_FAILED = "draw_failed"
    TOO_LONG = "too_long"
    OUTSIDE_BINS = "outside_bins"
    DUPLICATE = "duplicate"
    BIN_FULL = "bin_full"
    IN_BENCHMARK = "in_benchmark"  # a renaming of a benchmark problem (sample.benchmark_holdout)
    # solve
    INVALID_REFERENCE = "invalid_reference"
    UNSOLVED = "unsolved"
    # make_cot
    PLAN_INVALID = "plan_invalid"
    NO_FINAL = "no_final"
    FINAL_FAILS = "final_fails"
    FINAL_DIFFERS = "final_differs"
    CLAIMS_CONTRADICT = "claims_contradict"
    LLM_CHECK_FAILED = "llm_check_failed"
    LLM_FAILED = "llm_failed"
    PREFERENCE_NOT_WORSE = "preference_not_worse"
    # gen_domains
    NO_VALID_DOMAIN = "no_valid_domain"
    # anything a task kind of its own reports
    OTHER = "other"


@dataclass
class Rejection(Record):
    """One dropped item: the store key of the work it came from, the reason, the detail, and context."""

    reason: Reason
    detail: str = ""
    key: str = ""  # filled in by the runner from the item the rejection came from
    family: str | None = None
    problem_id: str | None = None
    info: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self):
        self.reason = Reason(self.reason)  # from JSON: the string value
