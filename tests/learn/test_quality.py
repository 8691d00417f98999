"""domain_quality on candidates that differ from the reference in known ways."""

from __future__ import annotations

import re

from learn_support import bw_problems
from support.paths import BW_ALIGN

from pipeline.learn import domain_quality
from pipeline.pddl import parse_task
from pipeline.planners import solve


def _drop_action(domain: str, name: str) -> str:
    out = re.sub(r"\(:action " + re.escape(name) + r"\b.*?(?=\(:action|\)\s*$)", "", domain, flags=re.DOTALL)
    assert out != domain
    return out


def test_unparseable_candidate_fails_every_problem(bw_reference, bw_test_problems):
    q = domain_quality(
        "(define (domain broken) (:predicates (p)",
        bw_reference,
        bw_test_problems[:3],
        timeout=10,
        reference_mode="bw-optimal",
    )
    assert q["candidate_parsed"] is False and "does not parse" in q["candidate_error"]
    assert q["soundness"] is None and q["completeness"] == 0.0
    assert q["failure_counts"]["unreadable_by_candidate"] == 3
    assert q["failures"][0]["kind"] == "unreadable_by_candidate"


def test_missing_action_is_incomplete_but_sound(bw_reference, bw_test_problems):
    candidate = _drop_action(bw_reference, "put-down")
    problems = bw_test_problems[:8]
    q = domain_quality(candidate, bw_reference, problems, timeout=10, reference_mode="bw-optimal")
    assert q["soundness"] == 1.0
    assert q["completeness"] < 1.0
    incomplete = [f for f in q["failures"] if f["kind"] == "incomplete"]
    assert incomplete and "unknown action 'put-down'" in incomplete[0]["reason"]


def test_given_reference_plans_are_not_solved_again(bw_reference, bw_test_problems):
    problems = bw_test_problems[:3]
    plans = [solve(parse_task(bw_reference, p), "bw-optimal", 10).plan for p in problems]
    q = domain_quality(bw_reference, bw_reference, problems, timeout=10, reference_plans=[plans[0], None, plans[2]])
    assert q["reference_mode"] == "given"
    assert q["reference_solved"] == 2 and q["completeness"] == 1.0
    assert q["candidate_solved"] == 3 and q["soundness"] == 1.0


def test_candidate_vocabulary_differences(bw_reference, bw_test_problems):
    # Another domain name and a predicate fewer: problems are translated, not refused.
    renamed = bw_reference.replace("(domain blocksworld)", "(domain my-blocks)")
    no_arm = re.sub(r"\s*\(not \(arm-empty\)\)|\s*\(arm-empty\)", "", renamed)
    assert "arm-empty" not in no_arm
    q = domain_quality(no_arm, bw_reference, bw_test_problems[:4], timeout=10, reference_mode="bw-optimal")
    assert q["candidate_readable"] == 4 and q["completeness"] == 1.0
    # A goal predicate the candidate lacks makes the problem unreadable for it, with the reason.
    tiny = """(define (domain tiny) (:requirements :strips) (:predicates (clear ?x))
      (:action touch :parameters (?x) :precondition (clear ?x) :effect (clear ?x)))"""
    q = domain_quality(tiny, bw_reference, bw_test_problems[:1], timeout=10, reference_mode="bw-optimal")
    assert q["failure_counts"]["unreadable_by_candidate"] == 1 and q["completeness"] == 0.0
    assert "the candidate has no predicate on" in q["failures"][0]["reason"]


def test_reference_constants_become_objects_for_the_candidate():
    reference = (BW_ALIGN / "domain.pddl").read_text()
    candidate = reference.replace("(:constants north east south west - orientation)", "")
    assert candidate != reference
    problems = bw_problems(2, seed=4, sizes=(2, 3), family="bw_align")
    q = domain_quality(candidate, reference, problems, timeout=10, reference_mode="bw-optimal")
    assert q["candidate_readable"] == 2
    assert q["soundness"] == 1.0 and q["completeness"] == 1.0
