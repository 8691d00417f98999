"""planner: the symbolic planner of solve and of evaluate's planner row (conf/planner/*.yaml)."""

from __future__ import annotations

from dataclasses import dataclass, field

from pipeline.planners import MODES
from pipeline.schema.fields import MAX_SECONDS, choices, rule

# The planner modes are data in pipeline.planners; every key that names one takes this type.
PlannerMode = choices("PlannerMode", MODES)


@dataclass
class Planner:
    mode: PlannerMode
    # The one per-call limit of solve's plans and of evaluate's planner row (sample_problems'
    # labeller has its own, shorter budgets: sample.optimal_timeout, sample.fallback_timeout).
    timeout: float = field(metadata=rule(gt=0, max=MAX_SECONDS, expect="seconds > 0, at most a week"))
    memory_mb: int = field(metadata=rule(min=64, expect="a whole number of MB >= 64"))
