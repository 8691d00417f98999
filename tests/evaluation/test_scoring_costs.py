"""A solved answer's record carries its length and its :action-costs total, as VAL sums it."""

from __future__ import annotations

from support.paths import FIXTURES
from support.val_detail import val_details

from pipeline.evaluation.scoring import score
from pipeline.pddl import load_task

ELEVATORS = FIXTURES / "adl" / "elevators"


def test_a_solved_answer_in_a_cost_domain_records_vals_cost():
    plan = [line for line in (ELEVATORS / "plan.txt").read_text().splitlines() if line.strip()]
    (val,) = val_details(ELEVATORS / "domain.pddl", ELEVATORS / "problem.pddl", [plan])
    assert val.goal_reached and val.cost != len(plan)  # the fixture's costs are not its length
    task = load_task(ELEVATORS / "domain.pddl", ELEVATORS / "problem.pddl").strips
    out = score(task, "<FINAL>\n" + "\n".join(plan) + "\n</FINAL>")
    assert out["success"] and out["metrics"]["length"] == len(plan) and out["metrics"]["cost"] == val.cost
    broken = score(task, "<FINAL>\n" + "\n".join(plan[1:]) + "\n</FINAL>")
    assert not broken["success"] and "cost" not in broken["metrics"]
