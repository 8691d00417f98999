"""SAM on small hand-made cases: repeated arguments, negative preconditions, bad demonstrations, I/O."""

from __future__ import annotations

import json

import pytest
from learn_support import check_safe
from support.paths import KEYS

from pipeline.errors import InputFileError
from pipeline.learn import Demo, Signature, learn_from_demos, learn_model, read_demos, walk_demos, write_demos
from pipeline.learn.sam import InconsistentDemosError
from pipeline.pddl import domain_task, parse_task
from pipeline.pddl.ground import LiftedAtom

MOVER = """(define (domain mover) (:requirements :strips)
  (:predicates (at ?x) (link ?x ?y))
  (:action move :parameters (?from ?to)
    :precondition (and (at ?from) (link ?from ?to))
    :effect (and (not (at ?from)) (at ?to))))"""

MOVER_PROBLEM = """(define (problem two) (:domain mover) (:objects a b c)
  (:init (at a) (at b) (link a a) (link b b) (link a b) (link b a) (link b c))
  (:goal (and (at c))))"""

LINKS = ["(link a b)", "(link b c)", "(link c c)", "(link c a)"]


def demo(states: list[list[str]], actions: list[str]) -> dict:
    return {
        "problem_file": None,
        "objects": {"a": "object", "b": "object", "c": "object"},
        "states": [s + LINKS for s in states],
        "actions": actions,
    }


def test_repeated_arguments_are_used_soundly():
    sig = Signature.from_domain(MOVER)
    demos = [
        demo(
            [["(at a)"], ["(at b)"], ["(at c)"], ["(at c)"], ["(at a)"]],
            ["(move a b)", "(move b c)", "(move c c)", "(move c a)"],
        )
    ]
    move = domain_task(learn_from_demos(sig, demos)).schemas["move"]
    # (move c c) grounds (at ?from) and (at ?to) to one atom: that observation still teaches nothing false.
    assert set(move.pre_pos) == {LiftedAtom("at", (0,)), LiftedAtom("link", (0, 1))}
    assert set(move.add) == {LiftedAtom("at", (1,))}
    assert LiftedAtom("at", (0,)) in move.delete
    assert LiftedAtom("at", (1,)) not in move.delete and LiftedAtom("link", (0, 1)) not in move.delete
    # (link ?to ?from) was false after every use except (move c c), where (link ?from ?to) grounds to
    # the same atom and could have re-added it: so it stays a (harmless) delete, as safety asks.
    assert set(move.delete) == {LiftedAtom("at", (0,)), LiftedAtom("link", (1, 0))}


def test_only_repeated_arguments_stays_safe():
    # Every observation is (move c c): nothing changes, and (at ?from) / (at ?to) are indistinguishable.
    sig = Signature.from_domain(MOVER)
    learned = learn_from_demos(sig, [demo([["(at c)"], ["(at c)"], ["(at c)"]], ["(move c c)", "(move c c)"])])
    move = domain_task(learned).schemas["move"]
    assert not move.add  # no certain add effect
    assert {LiftedAtom("at", (0,)), LiftedAtom("at", (1,))} <= set(move.delete)  # either may be deleted
    assert check_safe(learned, MOVER, MOVER_PROBLEM) == []


def test_exact_regime_skips_unclean_bindings_and_forbids_them():
    sig = Signature.from_domain(MOVER)
    demos = [demo([["(at a)"], ["(at b)"], ["(at c)"], ["(at c)"]], ["(move a b)", "(move b c)", "(move c c)"])]
    model = learn_model(sig, demos, exact=True)
    assert model.exact and model.skipped == {"move": 1} and model.observed == {"move": 3}
    move = domain_task(model.to_pddl()).schemas["move"]
    assert move.not_equal == ((0, 1),)
    assert LiftedAtom("at", (1,)) in move.pre_neg
    assert check_safe(model.to_pddl(), MOVER, MOVER_PROBLEM, exact=True) == []


def test_negative_preconditions_domain_learns_exactly_and_safely():
    domain, problem = (KEYS / "domain.pddl").read_text(), (KEYS / "problem.pddl").read_text()
    sig = Signature.from_domain(domain)
    assert sig.negative_preconditions and sig.equality
    model = learn_model(sig, walk_demos(domain, [problem], 30, steps=(5, 20), seed=0))
    assert model.exact
    text = model.to_pddl()
    assert ":negative-preconditions" in text and ":equality" in text
    got, want = domain_task(text).schemas, domain_task(domain).schemas
    for name, s in want.items():
        assert set(s.pre_pos) <= set(got[name].pre_pos), name
        assert set(s.pre_neg) <= set(got[name].pre_neg), name
        assert set(got[name].add) == set(s.add) and set(got[name].delete) == set(s.delete), name
    assert check_safe(text, domain, problem, exact=True) == []
    parse_task(text, problem)


def test_unobserved_actions_are_left_out(bw_reference):
    states = [
        ["(arm-empty)", "(clear a)", "(on-table a)"],
        ["(holding a)"],
        ["(arm-empty)", "(clear a)", "(on-table a)"],
    ]
    d = {"objects": {"a": "object"}, "states": states, "actions": ["(pick-up a)", "(put-down a)"]}
    model = learn_model(Signature.from_domain(bw_reference), [d])
    assert set(model.actions) == {"pick-up", "put-down"}
    assert set(domain_task(model.to_pddl()).schemas) == {"pick-up", "put-down"}


def test_no_demos_gives_a_domain_without_actions(bw_reference):
    text = learn_from_demos(Signature.from_domain(bw_reference), [])
    assert domain_task(text).schemas == {}


def test_inconsistent_demos_are_refused():
    sig = Signature.from_domain(MOVER)
    # (move a b) makes (at b) true once, and leaves it false another time.
    bad = [demo([["(at a)"], ["(at b)"]], ["(move a b)"]), demo([["(at a)"], []], ["(move a b)"])]
    with pytest.raises(InconsistentDemosError):
        learn_model(sig, bad)
    with pytest.raises(InconsistentDemosError):
        learn_model(sig, bad, exact=True)
    with pytest.raises(InconsistentDemosError, match="not an action"):
        learn_model(sig, [demo([["(at a)"], ["(at b)"]], ["(jump a b)"])])


def test_demos_round_trip(tmp_path, bw_demos):
    path = tmp_path / "demos.jsonl"
    write_demos(path, bw_demos[:3])
    lines = path.read_text().splitlines()
    assert len(lines) == 3
    first = json.loads(lines[0])
    assert set(first) >= {"problem_file", "objects", "states", "actions"}
    assert len(first["states"]) == len(first["actions"]) + 1
    assert first["actions"][0].startswith("(")
    back = read_demos(path)
    assert [(d.states, d.actions, d.objects) for d in back] == [(d.states, d.actions, d.objects) for d in bw_demos[:3]]


def test_malformed_demos_name_file_and_line(tmp_path):
    path = tmp_path / "demos.jsonl"
    good = json.dumps({"objects": {}, "states": [["(p)"]], "actions": []})
    path.write_text(good + "\n{not json\n")
    with pytest.raises(InputFileError, match=r"demos.jsonl:2: expected one JSON object"):
        read_demos(path)
    path.write_text(good + "\n" + json.dumps({"objects": {}, "states": [["(p)"]], "actions": ["(a)"]}) + "\n")
    with pytest.raises(InputFileError, match=r"demos.jsonl:2: .*len\(states\) == len\(actions\) \+ 1"):
        read_demos(path)
    path.write_text(json.dumps({"objects": {}, "actions": []}) + "\n")
    with pytest.raises(InputFileError, match=r":1: missing key\(s\) states"):
        read_demos(path)
    with pytest.raises(InputFileError, match="no such file"):
        read_demos(tmp_path / "absent.jsonl")
    assert Demo.from_json(json.loads(good)).states == [frozenset({("p", ())})]
