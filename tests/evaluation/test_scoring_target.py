"""The scorer's two references (target state and goal) and its two <FINAL> readers."""

from __future__ import annotations

import pytest
from support.paths import REPO

from pipeline.evaluation.scoring import majority, score
from pipeline.generators.blocksworld import make_draft
from pipeline.pddl import parse_task
from pipeline.pddl.ground import format_atom
from pipeline.records.evaluation import Score

ALIGN = (REPO / "domains" / "bw_align" / "domain.pddl").read_text()
DRAFT = make_draft(
    "t",
    "stack",
    [["b1"], ["b2"], ["b3"]],
    [["b1", "b2", "b3"]],
    "bw-align",
    {"b1": "north", "b2": "north", "b3": "west"},
    {"b3": "north"},
)
PLAN = "(pick-up b2)\n(stack b2 b1)\n(pick-up b3)\n(rotate b3 west north)\n(stack b3 b2)\n"


@pytest.fixture(scope="module")
def task():
    return parse_task(ALIGN, DRAFT.problem).strips


@pytest.fixture(scope="module")
def target():
    return [format_atom(a) for a in DRAFT.target]


def test_a_right_answer_scores_one_against_the_target_the_goal_score_below(task, target):
    out = score(task, f"<FINAL>\n{PLAN}</FINAL>", target)
    assert out["success"] and out["progress_score"] == 1.0 and out["scored_against"] == "target"
    # Goal: on-table b1, on b2 b1, on b3 b2, facing b3 north; the state adds two facings the goal leaves open.
    assert out["goal_reached"] and out["goal_progress_score"] == pytest.approx(4 / 6)
    steps = len([line for line in PLAN.splitlines() if line.strip()])
    assert out["metrics"] == {"extract": "lenient", "skipped": [], "length": steps, "cost": steps}  # no costs
    assert Score(**out).goal_progress_score == out["goal_progress_score"]  # the record takes every field


def test_without_a_target_progress_is_the_goal_score(task):
    out = score(task, f"<FINAL>\n{PLAN}</FINAL>", [])
    assert out["scored_against"] == "goal" and out["progress_score"] == out["goal_progress_score"] < 1
    assert out["success"]


def test_no_answer_is_scored_on_the_initial_state(task, target):
    out = score(task, "I give up.", target)
    assert not out["success"] and out["plan"] == [] and "no <FINAL>" in out["reason"]
    # Initial: on-table b1 b2 b3, clear b1 b2 b3, arm-empty, 3 facings (10); target: on-table b1, on b2 b1,
    # on b3 b2, clear b3, arm-empty, 3 facings (8). Shared: on-table b1, clear b3, arm-empty, facing b1 and
    # b2 (5); union 10 + 8 - 5.
    assert out["progress_score"] == pytest.approx(5 / 13)


def test_strict_extraction_drops_a_cut_off_answer_lenient_reads_it(task, target):
    cut = f"Reasoning... <FINAL>\n{PLAN}"  # the generation ran out of tokens before </FINAL>
    lenient = score(task, cut, target, "lenient")
    strict = score(task, cut, target, "strict")
    assert lenient["success"] and lenient["metrics"]["extract"] == "lenient"
    assert not strict["success"] and strict["plan"] == [] and strict["metrics"]["extract"] == "strict"
    assert "no complete <FINAL>...</FINAL> block" in strict["reason"]
    assert score(task, cut + "</FINAL>", target, "strict")["success"]


def test_majority_reads_with_the_same_extractor():
    cut = "<FINAL>(y b)"
    assert majority(["<FINAL>(x a)</FINAL>", cut, cut], "lenient") == 1
    assert majority(["<FINAL>(x a)</FINAL>", cut, cut], "strict") == 0
