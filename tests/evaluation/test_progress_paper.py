"""eval.progress: eq. 10 on the target's predicates (target) or on full states, statics included (paper)."""

from __future__ import annotations

import pytest
from support.paths import REPO

from pipeline.errors import ConfigError
from pipeline.evaluation.scoring import score
from pipeline.generators.blocksworld import make_draft
from pipeline.pddl import parse_task
from pipeline.pddl.ground import format_atom

ALIGN = (REPO / "domains" / "bw_align" / "domain.pddl").read_text()
# Two blocks on the table facing north; the goal: b2 on b1 facing east. bw_align's 8 quarter-turn atoms are
# static: in every full state, in no target-reading set.
DRAFT = make_draft(
    "t", "stack", [["b1"], ["b2"]], [["b1", "b2"]], "bw-align", {"b1": "north", "b2": "north"}, {"b2": "east"}
)
PLAN = ["(pick-up b2)", "(rotate b2 north east)", "(stack b2 b1)"]
DETOUR = ["(pick-up b1)", "(rotate b1 north east)", "(put-down b1)", *PLAN]


def answer(plan: list[str]) -> str:
    return "<FINAL>\n" + "\n".join(plan) + "\n</FINAL>"


@pytest.fixture(scope="module")
def task():
    return parse_task(ALIGN, DRAFT.problem).strips


def both(task, output: str) -> tuple[float, float]:
    target = [format_atom(a) for a in DRAFT.target]
    return tuple(
        score(task, output, target, "strict", reading, PLAN)["progress_score"] for reading in ("target", "paper")
    )


def test_no_answer_scores_the_initial_state_and_the_paper_reading_counts_the_statics(task):
    # Full init: on-table b1 b2, clear b1 b2, arm-empty, facing b1/b2 north, 8 quarter-turn = 15 atoms; the full
    # target (PLAN's end): on-table b1, on b2 b1, clear b2, arm-empty, facing b1 north, facing b2 east, 8 = 14;
    # shared: on-table b1, clear b2, arm-empty, facing b1 north and the 8 statics = 12, union 17.
    # Target reading: 7 state atoms on the target's predicates, 6 target atoms, 4 shared, union 9.
    assert both(task, "I cannot plan this.") == (pytest.approx(4 / 9), pytest.approx(12 / 17))


def test_a_valid_prefix_holding_a_block_counts_the_held_block_only_in_the_paper_reading(task):
    # After (pick-up b2): holding b2, on-table b1, clear b1, facing b1/b2 north + 8 statics = 13 atoms;
    # shared with the full target: on-table b1, facing b1 north, 8 statics = 10; union 17. (holding b2) is in
    # no target-reading set: 2 of 8 there.
    out = answer(["(pick-up b2)", "(stack b2 b2)"])
    assert both(task, out) == (pytest.approx(2 / 8), pytest.approx(10 / 17))


def test_a_detour_missing_the_target_and_the_exact_plan_score_as_full_states_say(task):
    # DETOUR ends with b1 facing east: 13 of the 15 atoms in the union; the target reading 5 of 7.
    assert both(task, answer(DETOUR)) == (pytest.approx(5 / 7), pytest.approx(13 / 15))
    assert both(task, answer(PLAN)) == (1.0, 1.0)
    s = score(task, answer(PLAN), [format_atom(a) for a in DRAFT.target], "strict", "paper", PLAN)
    assert s["success"] and s["metrics"] == {"extract": "strict", "progress": "paper", "length": 3, "cost": 3}


# A predicate the target leaves open (here `lit`, as machine_parts_assembly leaves its stock's places open):
# the reference plan's end fills it in for a plan that misses the target; a plan reaching the target is a goal
# state whatever it leaves there, so it scores 1 (eq. 9's equality).
ROOM = """(define (domain room) (:requirements :strips)
  (:predicates (at ?x) (lit) (road ?x ?y))
  (:action go :parameters (?x ?y) :precondition (and (at ?x) (road ?x ?y)) :effect (and (at ?y) (not (at ?x))))
  (:action switch :parameters () :precondition (and) :effect (lit)))"""
ROOM_PROBLEM = """(define (problem p) (:domain room) (:objects a b c)
  (:init (at a) (road a b) (road b c)) (:goal (at c)))"""


def test_a_predicate_the_target_leaves_open_comes_from_the_reference_end_and_success_scores_one():
    task = parse_task(ROOM, ROOM_PROBLEM).strips
    reference = ["(switch)", "(go a b)", "(go b c)"]  # ends lit
    target = ["(at c)"]
    # Nothing done: {at a, road a b, road b c} against {at c, lit, road a b, road b c}: 2 of 5.
    assert score(task, "", target, "strict", "paper", reference)["progress_score"] == pytest.approx(2 / 5)
    assert score(task, "", target, "strict", "target", reference)["progress_score"] == 0.0
    dark = score(task, answer(["(go a b)", "(go b c)"]), target, "strict", "paper", reference)
    assert dark["success"] and dark["progress_score"] == 1.0


def test_a_bad_reading_or_reference_plan_is_refused(task):
    target = [format_atom(a) for a in DRAFT.target]
    with pytest.raises(ValueError, match="eval.progress: expected one of target, paper, got 'full'"):
        score(task, "", target, "strict", "full", PLAN)
    with pytest.raises(ValueError, match="unmet precondition"):
        score(task, "", target, "strict", "paper", ["(stack b2 b1)"])
    from pipeline.kinds.pddl.episode import PddlEpisode

    with pytest.raises(ConfigError, match="eval.progress"):
        PddlEpisode(None, REPO, "strict", "paper", "full")
