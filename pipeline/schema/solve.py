"""solve: optimal, FF-style and suboptimal plans with state traces (conf/solve/default.yaml).

The per-call time limit is the planner's (``planner.timeout``), shared with evaluate's planner row.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from pipeline.schema.fields import rule
from pipeline.schema.planner import PlannerMode


@dataclass
class Solve:
    ff: bool  # the FF-style plan of planner.mode (false: the labelled plan and the variants only)
    variants: int = field(metadata=rule(min=0))
    variant_modes: list[PlannerMode]
    eliminate: bool  # greedy action elimination on every planner plan (the record keeps length_raw)
    unit_costs: bool  # ignore :action-costs: every step costs 1 for the planners and the records' cost
