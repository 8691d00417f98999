"""unified-planning as the reference the pipeline's own code is checked against."""

from __future__ import annotations

from dataclasses import dataclass

from unified_planning.engines import FailedValidationReason, ValidationResultStatus
from unified_planning.engines.plan_validator import SequentialPlanValidator
from unified_planning.plans import ActionInstance, SequentialPlan
from unified_planning.shortcuts import get_environment

get_environment().credits_stream = None


@dataclass
class OracleVerdict:
    success: bool
    valid: bool  # every step applicable
    first_invalid_step: int | None


def up_plan(problem, actions: list[tuple[str, tuple[str, ...]]]) -> SequentialPlan:
    return SequentialPlan(
        [ActionInstance(problem.action(n), tuple(problem.object(a) for a in args)) for n, args in actions]
    )


def up_validate(problem, actions: list[tuple[str, tuple[str, ...]]]) -> OracleVerdict:
    """unified-planning's sequential plan validator, in the validator's terms."""
    plan = up_plan(problem, actions)
    result = SequentialPlanValidator().validate(problem, plan)
    if result.status == ValidationResultStatus.VALID:
        return OracleVerdict(True, True, None)
    if result.reason == FailedValidationReason.UNSATISFIED_GOALS:
        return OracleVerdict(False, True, None)
    bad = result.inapplicable_action
    index = next(i for i, a in enumerate(plan.actions) if a is bad)
    return OracleVerdict(False, False, index)
