"""Eqs. 9-10 against the problem's full target state; the goal-atom scores beside them."""

from __future__ import annotations

import re

import pytest
from support.paths import REPO

from pipeline.errors import AtomError
from pipeline.generators.blocksworld import make_draft
from pipeline.pddl import parse_task, validate_actions
from pipeline.pddl.ground import format_atom
from pipeline.pddl.validate import target_atoms, target_conflicts

ALIGN = (REPO / "domains" / "bw_align" / "domain.pddl").read_text()

# Two blocks on the table, both facing north; the goal: b2 on b1, b2 facing east (b1's facing is left open).
DRAFT = make_draft(
    "t", "stack", [["b1"], ["b2"]], [["b1", "b2"]], "bw-align", {"b1": "north", "b2": "north"}, {"b2": "east"}
)
PLAN = ["(pick-up b2)", "(rotate b2 north east)", "(stack b2 b1)"]
# Reaches the goal too, but turns b1, which the goal does not ask for: the target (b1 keeps facing north) is missed.
DETOUR = ["(pick-up b1)", "(rotate b1 north east)", "(put-down b1)", *PLAN]


@pytest.fixture(scope="module")
def task():
    return parse_task(ALIGN, DRAFT.problem).strips


@pytest.fixture(scope="module")
def target():
    return [format_atom(a) for a in DRAFT.target]


def test_the_plan_reaching_the_target_scores_one_on_both_and_the_goal_score_stays_below(task, target):
    v = validate_actions(task, PLAN, target)
    assert v.scored_against == "target" and v.success and v.progress_score == 1.0 and not v.target_differences
    # The goal's predicates are on, on-table and facing; the goal names one facing, the state holds two:
    # goal set {on-table b1, on b2 b1, facing b2 east}, state set adds (facing b1 north): 3/4.
    assert v.goal_reached and v.goal_fraction == 1.0 and v.goal_progress_score == pytest.approx(3 / 4)


def test_a_detour_that_turns_an_unasked_block_reaches_the_goal_not_the_target(task, target):
    v = validate_actions(task, DETOUR, target)
    assert v.valid and v.goal_reached and not v.success
    assert v.target_differences == ["+(facing b1 north)", "-(facing b1 east)"]
    assert v.reason.startswith("goal reached but not the target state") and "(facing b1 north)" in v.reason
    # Target {arm-empty, on-table b1, on b2 b1, clear b2, facing b1 north, facing b2 east}: 5 of 7 in the union.
    assert v.progress_score == pytest.approx(5 / 7)


def test_progress_is_the_jaccard_of_the_state_after_the_valid_prefix(task, target):
    v = validate_actions(task, ["(pick-up b2)", "(stack b2 b2)", "(rotate b2 north east)"], target)
    assert v.first_invalid_step == 1 and not v.success
    # After (pick-up b2): holding b2, b1 on the table and clear, both facing north; holding is not a target
    # predicate. State set {on-table b1, clear b1, facing b1 north, facing b2 north}; target as above.
    assert v.progress_score == pytest.approx(2 / 8)


def test_without_a_target_the_goal_is_the_reference(task):
    for target in (None, []):
        v = validate_actions(task, PLAN, target)
        assert v.scored_against == "goal" and v.success == v.goal_reached
        assert v.progress_score == v.goal_progress_score == pytest.approx(3 / 4)
        assert validate_actions(task, DETOUR, target).success  # the goal does not care how b1 faces


def test_a_target_atom_the_domain_cannot_hold_is_an_error(task):
    for bad, why in [
        ("(under b1 b2)", "no predicate 'under'"),
        ("(on b1)", "takes 2"),
        ("(on b1 b9)", "unknown object(s) b9"),
        ("(not (on b1 b2))", "not negations"),
        ("(facing b1 b2)", "'b2' is of type 'block'"),
    ]:
        with pytest.raises(AtomError, match=re.escape(why)):
            target_atoms(task, [bad])


def test_a_target_contradicting_the_goal_is_found(task, target):
    assert target_conflicts(task, target_atoms(task, target)) == []
    wrong = [a for a in target if a != "(facing b2 east)"] + ["(facing b2 west)"]
    assert target_conflicts(task, target_atoms(task, wrong)) == ["(facing b2 east)"]
