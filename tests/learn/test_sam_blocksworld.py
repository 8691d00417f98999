"""SAM on blocksworld: the learned domain parses, is sound and complete, and stays safe with few demos."""

from __future__ import annotations

import pytest
from learn_support import bw_problems, check_safe

from pipeline.learn import Signature, domain_quality, learn_from_demos, learn_model
from pipeline.pddl import domain_task, parse_task


@pytest.fixture(scope="module")
def learned(bw_reference, bw_demos) -> str:
    return learn_from_demos(Signature.from_domain(bw_reference), bw_demos)


def test_demos_cover_every_action(bw_demos):
    assert len(bw_demos) == 40
    seen = {name for d in bw_demos for name, _ in d.actions}
    assert seen == {"pick-up", "put-down", "stack", "unstack"}


def test_learned_domain_parses_and_recovers_the_model(learned, bw_reference, bw_test_problems):
    parse_task(learned, bw_test_problems[0])  # our parser (unified-planning) reads it
    got, want = domain_task(learned).schemas, domain_task(bw_reference).schemas
    assert set(got) == set(want)
    for name, s in want.items():
        g = got[name]
        assert set(g.pre_pos) == set(s.pre_pos), name
        assert set(g.add) == set(s.add), name
        # Deletes may include atoms that are false whenever the action applies, e.g. (on ?x ?x).
        assert set(g.delete) >= set(s.delete), name
        assert not g.pre_neg and g.param_types == s.param_types


# slow (about 20-35 s on 2 cores): the fast suite keeps test_sam_typed's soundness and completeness checks
@pytest.mark.slow
def test_learned_blocksworld_is_sound_and_complete(learned, bw_reference, bw_test_problems):
    n = len(bw_test_problems)  # 100 problems of 3-7 blocks
    q = domain_quality(learned, bw_reference, bw_test_problems, timeout=10, reference_mode="bw-optimal")
    assert q["problems"] == n
    assert q["candidate_solved"] == n and q["reference_solved"] == n, q["failures"]
    assert q["soundness"] == 1.0, q["failures"]
    assert q["completeness"] == 1.0, q["failures"]


@pytest.mark.parametrize("k", [1, 2, 3])
def test_few_demos_are_still_safe_on_every_reachable_state(bw_reference, bw_demos, k):
    learned = learn_from_demos(Signature.from_domain(bw_reference), bw_demos[:k])
    for problem in bw_problems(4, seed=k, sizes=(3, 4)):
        assert check_safe(learned, bw_reference, problem) == []


def test_few_demos_sound_by_planning(bw_reference, bw_demos, bw_test_problems):
    model = learn_model(Signature.from_domain(bw_reference), bw_demos[:2])
    q = domain_quality(model.to_pddl(), bw_reference, bw_test_problems[:25], timeout=10, reference_mode="bw-optimal")
    assert q["candidate_solved"] > 0
    assert q["soundness"] == 1.0, q["failures"]
    assert q["completeness"] <= 1.0


def test_broken_domain_is_unsound(bw_reference, bw_test_problems):
    broken = bw_reference.replace("(and (clear ?y) (holding ?x))", "(holding ?x)")
    assert broken != bw_reference
    q = domain_quality(broken, bw_reference, bw_test_problems[:15], timeout=10, reference_mode="bw-optimal")
    assert q["soundness"] < 1.0
    assert q["failure_counts"]["unsound"] > 0
    unsound = [f for f in q["failures"] if f["kind"] == "unsound"]
    assert "unmet precondition(s) (clear" in unsound[0]["reason"]
    assert q["completeness"] == 1.0  # a weaker precondition still accepts every reference plan
    assert check_safe(broken, bw_reference, bw_problems(1, seed=5, sizes=(3, 3))[0])
