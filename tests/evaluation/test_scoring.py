"""Scoring model answers: every weak-model failure is a record with a reason, never an exception."""

from __future__ import annotations

import pytest
from support.paths import BLOCKSWORLD

from pipeline.evaluation.scoring import majority, score
from pipeline.evaluation.summary import summarize
from pipeline.pddl import load_task
from pipeline.planners import solve


@pytest.fixture(scope="module")
def case():
    task = load_task(BLOCKSWORLD / "domain.pddl", BLOCKSWORLD / "problems" / "p01.pddl")
    return task.strips, solve(task, "optimal", 30).plan


def test_a_right_answer_succeeds(case):
    task, plan = case
    out = score(task, "Let me think... <FINAL>\n" + "\n".join(plan) + "\n</FINAL>")
    assert out["success"] and out["valid"] and out["plan"] == plan and out["first_invalid_step"] is None


@pytest.mark.parametrize(
    ("answer", "reason"),
    [
        ("I cannot solve this.", "no <FINAL> block"),
        ("<FINAL>\n</FINAL>", "empty plan"),
        ("<FINAL>\n(fly-to mars)\n</FINAL>", "unknown action"),
        ("<FINAL>\n(pick-up)\n</FINAL>", "argument"),
        ("<FINAL>\n(pick-up zz)\n</FINAL>", "zz"),
    ],
)
def test_failures_are_records_with_reasons(case, answer, reason):
    task, _ = case
    out = score(task, answer)
    assert not out["success"] and reason in out["reason"]
    assert 0.0 <= out["progress_score"] <= 1.0


def test_the_last_final_block_counts_and_a_cut_off_one_too(case):
    task, plan = case
    two = "<FINAL>(fly a)</FINAL> on second thought <FINAL>\n" + "\n".join(plan) + "\n</FINAL>"
    assert score(task, two)["success"]
    cut = "<FINAL>\n" + "\n".join(plan)  # generation stopped before </FINAL>
    assert score(task, cut)["success"]
    half = score(task, "<FINAL>\n" + "\n".join(plan[:-1]) + "\n</FINAL>")
    assert half["valid"] and not half["success"] and half["reason"].startswith("goal not reached")


def test_majority_vote_picks_the_most_common_plan():
    a, b = "<FINAL>(x a)</FINAL>", "<FINAL>(y b)</FINAL>"
    assert majority([a, b, "no answer", b]) == 1
    assert majority(["none", "none"]) == 0
    assert majority([a, b]) == 0  # a tie goes to the first


def test_pass_at_k_counts_a_problem_once_with_its_best_sample():
    recs = [
        {
            "problem_id": "p",
            "family": "f",
            "family_split": "seen",
            "length_bin": "0-10",
            "model": "m",
            "success": s,
            "progress_score": ps,
            "goal_fraction": ps,
            "valid": True,
            "tokens": t,
        }
        for s, ps, t in ((False, 0.2, 10), (True, 1.0, 30))
    ]
    out = summarize(
        recs,
        [{"name": "m", "kind": "llm", "baseline": "pass_k", "source": "x"}],
        {"f": "seen"},
        ["0-10"],
    )
    o = out["models"]["m"]["overall"]
    assert o["n"] == 1 and o["success_rate"] == 1.0 and o["progress_score"] == 1.0 and o["mean_tokens"] == 20.0


def test_a_complete_final_block_wins_over_a_later_stray_tag(case):
    task, plan = case
    answer = "<FINAL>\n" + "\n".join(plan) + "\n</FINAL>\nThe plan above is inside <FINAL> tags."
    assert score(task, answer)["success"]
