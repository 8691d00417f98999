"""Score a model's answer with the validator: the last <FINAL> block, read by the lenient plan parser.

A weak model's answer is usually the problem case: no <FINAL> block, an empty
plan, unknown actions, arguments of the wrong type. Each is a failed record
with its reason, never an exception.
"""

from __future__ import annotations

from collections import Counter

from pipeline.pddl.ground import StripsTask
from pipeline.pddl.plan_text import extract_final, parse_plan
from pipeline.pddl.validate import validate_steps


def score(task: StripsTask, output: str) -> dict:
    """The eval record fields for one answer."""
    final = extract_final(output)
    if final is None:
        return _failed("no <FINAL> block in the answer", task)
    steps = parse_plan(final)
    verdict = validate_steps(task, steps)
    reason = verdict.reason
    if not steps and not verdict.success:
        reason = "empty plan in <FINAL> (the goal does not hold initially)"
    return {
        "plan": [s.text for s in steps],
        "valid": verdict.valid,
        "goal_reached": verdict.goal_reached,
        "success": verdict.success,
        "goal_fraction": verdict.goal_fraction,
        "progress_score": verdict.progress_score,
        "first_invalid_step": verdict.first_invalid_step,
        "reason": reason,
    }


def _failed(reason: str, task: StripsTask) -> dict:
    verdict = validate_steps(task, [])  # scores of the initial state: nothing was done
    return {
        "plan": [],
        "valid": False,
        "goal_reached": False,
        "success": False,
        "goal_fraction": verdict.goal_fraction,
        "progress_score": verdict.progress_score,
        "first_invalid_step": None,
        "reason": reason,
    }


def majority(outputs: list[str]) -> int:
    """Index of the answer whose extracted plan most samples agree on (the first such answer on a tie)."""
    plans = []
    for out in outputs:
        final = extract_final(out)
        plans.append(None if final is None else tuple(s.text for s in parse_plan(final)))
    counts = Counter(p for p in plans if p is not None)
    if not counts:
        return 0
    best = max(counts.values())
    return next(i for i, p in enumerate(plans) if p is not None and counts[p] == best)
