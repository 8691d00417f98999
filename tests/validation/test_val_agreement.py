"""The pipeline's validator agrees with VAL, the validator of record, plan by plan.

Every bundled family's example problems and the test fixtures, with plans that succeed (the planner's),
that stop short of the goal (a prefix) and that have an inapplicable step (one step swapped for an action
whose preconditions do not hold there), plus random walks; our verdict (success / valid but short of the
goal / first step invalid) must be VAL's for every plan.
"""

from __future__ import annotations

import random
from pathlib import Path

import pytest
from support.val_oracle import val_verdicts

from pipeline.families import DOMAINS_DIR
from pipeline.pddl import load_task
from pipeline.pddl.validate import simulate, validate_actions
from pipeline.planners import solve

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures"
CASES = [(d / "domain.pddl", p) for d in sorted(DOMAINS_DIR.iterdir()) for p in sorted((d / "problems").glob("*.pddl"))]
CASES += [(FIXTURES / n / "domain.pddl", FIXTURES / n / "problem.pddl") for n in ("gripper_upper", "keys_neg")]
CASES += [
    (FIXTURES / "logistics_typed" / "domain.pddl", p)
    for p in sorted((FIXTURES / "logistics_typed" / "problems").glob("*.pddl"))
]


def _ours(task, plan: list[str]) -> str:
    verdict = validate_actions(task, plan)
    return "valid" if verdict.success else ("goal" if verdict.valid else "inapplicable")


def _plans(task, plan: list[str], rng: random.Random) -> list[list[str]]:
    """The planner's plan, prefixes of it, one-step corruptions of it, and random walks."""
    states = simulate(task, plan)
    out = [plan] + [plan[:k] for k in sorted({0, len(plan) // 2, len(plan) - 1}) if 0 <= k < len(plan)]
    for _ in range(4):
        k = rng.randrange(len(plan)) if plan else 0
        bad = [a.text for a in task.ground_actions() if not a.applicable(states[k])]
        if bad:
            out.append(plan[:k] + [rng.choice(bad)] + plan[k + 1 :])
    for n in (3, 8):
        out.append([a.text for a in task.random_walk(task.init, n, rng)[0]])
    return out


@pytest.mark.parametrize("domain,problem", CASES, ids=[f"{d.parent.name}/{p.stem}" for d, p in CASES])
def test_our_verdicts_are_vals(domain, problem):
    task = load_task(domain, problem).strips
    result = solve(load_task(domain, problem), "ff", 30, 2048)
    assert result.status.found, result.message
    plans = _plans(task, result.plan, random.Random(str(problem)))
    theirs = val_verdicts(domain, problem, plans)
    ours = [_ours(task, p) for p in plans]
    assert ours == theirs
    assert "valid" in ours and len(set(ours)) >= 2  # the case set exercises more than one verdict
