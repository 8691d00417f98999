"""SAM on typed domains: logistics (a type hierarchy, static predicates; a domain we did not write)
and bw_align (typed, with constants bound to parameters)."""

from __future__ import annotations

import pytest
from learn_support import bw_problems, check_safe, logistics_problems
from support.paths import BW_ALIGN, LOGISTICS

from pipeline.learn import Signature, demos_from_problems, domain_quality, learn_model, make_demos
from pipeline.pddl import domain_task, parse_task, simulate


@pytest.fixture(scope="module")
def logistics_reference() -> str:
    return (LOGISTICS / "domain.pddl").read_text()


@pytest.fixture(scope="module")
def logistics_model(logistics_reference):
    demos = demos_from_problems(logistics_reference, logistics_problems(20, seed=1), mode="ff", timeout=10)
    assert len(demos) == 20
    return learn_model(Signature.from_domain(logistics_reference), demos)


@pytest.fixture(scope="module")
def align_reference() -> str:
    return (BW_ALIGN / "domain.pddl").read_text()


@pytest.fixture(scope="module")
def align_model(align_reference):
    demos = make_demos("bw_align", 30, seed=0, sizes=(3, 5), mode="bw-optimal")
    return learn_model(Signature.from_domain(align_reference), demos)


def test_logistics_signature_keeps_the_type_hierarchy(logistics_reference):
    sig = Signature.from_domain(logistics_reference)
    assert sig.ancestors("truck") == ("truck", "vehicle", "physobj", "object")
    assert sig.predicates["at"] == (("obj", "physobj"), ("loc", "place"))
    assert sig.actions["fly-airplane"] == (("airplane", "airplane"), ("loc-from", "airport"), ("loc-to", "airport"))
    assert not sig.negative_preconditions and not sig.equality
    # Without unified-planning's predicate types, they are inferred from their uses.
    inferred = Signature.from_strips(parse_task(logistics_reference, logistics_problems(1, 0)[0]).strips)
    assert [t for _, t in inferred.predicates["at"]] == ["physobj", "place"]
    assert [t for _, t in inferred.predicates["in"]] == ["package", "vehicle"]
    assert Signature.from_dict(sig.to_dict()) == sig


def test_logistics_learned_model_is_exact(logistics_model, logistics_reference):
    got, want = domain_task(logistics_model.to_pddl()).schemas, domain_task(logistics_reference).schemas
    assert set(got) == set(want)
    for name, s in want.items():
        assert set(got[name].pre_pos) == set(s.pre_pos), name
        assert set(got[name].add) == set(s.add), name
        assert set(got[name].delete) == set(s.delete), name
    assert "in-city" in logistics_model.static


@pytest.mark.parametrize("n", [30, pytest.param(100, marks=pytest.mark.slow)])
def test_logistics_sound_and_complete(logistics_model, logistics_reference, n):
    problems = logistics_problems(n, seed=2)
    q = domain_quality(logistics_model.to_pddl(), logistics_reference, problems, timeout=10)
    assert q["reference_solved"] == n and q["candidate_solved"] == n, q["failures"]
    assert q["soundness"] == 1.0, q["failures"]
    assert q["completeness"] == 1.0, q["failures"]


def test_logistics_safe_on_reachable_states(logistics_model, logistics_reference):
    for problem in logistics_problems(2, seed=3):
        assert check_safe(logistics_model.to_pddl(), logistics_reference, problem, max_states=3000) == []


def test_align_learns_rotate_with_constants(align_model, align_reference):
    text = align_model.to_pddl()
    assert "(:constants east north south west - orientation)" in text
    rotate = domain_task(text).schemas["rotate"]
    true = domain_task(align_reference).schemas["rotate"]
    assert set(true.pre_pos) <= set(rotate.pre_pos)
    assert set(rotate.add) == set(true.add)
    # quarter-turn never changes: rotate must not delete the turn it uses.
    assert not [d for d in rotate.delete if d.predicate == "quarter-turn" and d.args in ((1, 2), (2, 1))]
    assert "quarter-turn" in align_model.static


@pytest.mark.parametrize("n", [30, pytest.param(100, marks=pytest.mark.slow)])
def test_align_sound_and_complete(align_model, align_reference, n):
    problems = bw_problems(n, seed=321, sizes=(3, 6), family="bw_align")
    q = domain_quality(align_model.to_pddl(), align_reference, problems, timeout=10, reference_mode="bw-optimal")
    assert q["reference_solved"] == n and q["candidate_solved"] == n, q["failures"]
    assert q["soundness"] == 1.0, q["failures"]
    assert q["completeness"] == 1.0, q["failures"]


def test_align_safe_on_reachable_states(align_model, align_reference):
    problem = bw_problems(1, seed=9, sizes=(2, 2), family="bw_align")[0]
    assert check_safe(align_model.to_pddl(), align_reference, problem, max_states=3000) == []


def test_make_demos_for_a_folder_without_generator(logistics_reference):
    # The fixture folder has only a domain, a description and one example: random-walk goals.
    demos = make_demos(str(LOGISTICS), 3, seed=0, timeout=10)
    assert len(demos) == 3
    example = parse_task(logistics_reference, (LOGISTICS / "problems").glob("*.pddl").__next__().read_text())
    for d in demos:
        assert d.actions and len(d.states) == len(d.actions) + 1
        # The generic sampler starts from a state reached from the example's; replay from there.
        objects = {o: t for o, t in example.strips.objects.items() if o not in example.strips.constants}
        strips = example.strips.instance(objects, sorted(d.states[0]), [])
        states = simulate(strips, [f"({n} {' '.join(a)})" for n, a in d.actions])
        assert [frozenset(strips.state_atoms(s)) for s in states] == d.states
