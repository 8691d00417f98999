"""Legal PDDL that unified-planning refuses (IPC's zenotravel, storage, logistics00, floortile, tidybot) is read,
the same as VAL reads it, and errors on rewritten text keep the user's line and column."""

from __future__ import annotations

import logging

import pytest
from support.val_oracle import val_verdicts

from pipeline.errors import PDDLError
from pipeline.pddl import parse_task, validate_actions
from pipeline.pddl.normalise import common_ancestor, normalise, type_parents

# Shapes taken from the IPC domains named: a variable glued to a predicate's name (zenotravel), `either` in a
# declaration and a type declared twice (storage), a parameter name repeated in a declaration (logistics00),
# an action named like a predicate (floortile's "up") and an object named like a type (tidybot's "cart").
DOMAIN = """(define (domain shelf)
(:requirements :strips :typing)
(:types crate area place - object
        depot - place
        store - area
        area crate - surface)
(:constants cart - surface)
(:predicates (in ?x - (either store crate) ?p - place)
             (link ?a ?a - area)
             (up ?c - crate) (clear ?s - store))
(:action up
 :parameters (?c - crate ?s - store ?p - place)
 :precondition (and (in?c ?p) (clear ?s) (in ?s ?p))
 :effect (and (up ?c) (not (in ?c ?p))))
(:action down
 :parameters (?c - crate ?s - store ?p - place)
 :precondition (and (up ?c) (clear ?s) (in ?s ?p))
 :effect (and (not (up ?c)) (in ?c ?p) (not (clear ?s)))))
"""
PROBLEM = """(define (problem p1) (:domain shelf)
(:objects c1 c2 - crate s1 s2 - store d1 - depot surface - area)
(:init (in c1 d1) (in c2 d1) (in s1 d1) (in s2 d1) (clear s1) (clear s2) (link s1 s2))
(:goal (and (up c2) (in c1 d1))))
"""


def test_the_ipc_shapes_are_read(caplog):
    with caplog.at_level(logging.WARNING, logger="pipeline.pddl"):
        task = parse_task(DOMAIN, PROBLEM, "shelf.pddl", "p1.pddl")
    strips = task.strips
    assert {a.name for a in task.problem.actions} == {"up", "down"}
    assert {f.name: f.arity for f in task.problem.fluents} == {"in": 2, "link": 2, "up": 1, "clear": 1}
    assert strips.objects["cart"] == "surface" and strips.objects["surface"] == "area"  # an object named as a type
    assert strips.is_of_type("s1", "surface")  # store - area, and area - surface (its second declaration)
    warnings = [r.getMessage() for r in caplog.records]
    assert any("shelf.pddl:9:" in w and "?a twice" in w for w in warnings), warnings
    assert any("type area is declared twice" in w for w in warnings), warnings


def test_the_ipc_shapes_validate_as_val_reads_them(tmp_path):
    task = parse_task(DOMAIN, PROBLEM, "shelf.pddl", "p1.pddl").strips
    plans = [
        ["(up c2 s1 d1)"],  # valid
        ["(up c1 s1 d1)"],  # every step applies, the goal does not hold
        ["(down c2 s1 d1)"],  # inapplicable: c2 is not up
        ["(up c2 s1 d1)", "(down c2 s2 d1)", "(up c2 s1 d1)"],  # valid, longer
    ]
    (tmp_path / "d.pddl").write_text(DOMAIN)
    (tmp_path / "p.pddl").write_text(PROBLEM)
    ours = []
    for plan in plans:
        v = validate_actions(task, plan)
        ours.append("valid" if v.success else ("inapplicable" if v.first_invalid_step is not None else "goal"))
    assert ours == ["valid", "goal", "inapplicable", "valid"]
    assert val_verdicts(tmp_path / "d.pddl", tmp_path / "p.pddl", plans) == ours


def test_error_positions_are_the_users_after_a_rewrite():
    # The glued "in?c" on line 13 gains a space in the text unified-planning reads; an unknown predicate later on
    # that line must still be reported at its column in the file.
    broken = DOMAIN.replace(
        "(clear ?s) (in ?s ?p))\n :effect (and (up ?c)", "(clear ?s) (nope ?s ?p))\n :effect (and (up ?c)"
    )
    with pytest.raises(PDDLError) as err:
        parse_task(broken, PROBLEM, "shelf.pddl", "p1.pddl")
    line = broken.splitlines()[12]
    assert str(err.value).startswith(f"shelf.pddl:13:{line.index('(nope') + 1}: cannot read (nope ?s ?p)")


def test_a_syntax_error_after_inserted_spaces_keeps_its_column():
    text = (
        "(define (domain z) (:requirements :strips)\n(:predicates (at?x ?y) (on?x))\n"
        "(:action a :parameters (?x) :precondition (at ?x ?x) :effect )))"
    )
    rewritten = normalise(text, "z.pddl")
    assert "(at ?x ?y) (on ?x)" in rewritten.text
    bad = rewritten.text.index(":effect )") + len(":effect ")
    line = rewritten.text.count("\n", 0, bad) + 1
    col = bad - rewritten.text.rfind("\n", 0, bad)
    assert rewritten.original(line, col) == (3, text.splitlines()[2].index(":effect )") + len(":effect ") + 1)
    # On the line with the two insertions, the second name is two columns further right in the rewritten text.
    on = rewritten.text.splitlines()[1].index("(on") + 1
    assert rewritten.original(2, on) == (2, text.splitlines()[1].index("(on") + 1)


def test_either_in_an_action_parameter_is_refused_where_it_is():
    text = DOMAIN.replace(
        ":parameters (?c - crate ?s - store ?p - place)\n :precondition (and (up",
        ":parameters (?c - (either crate store) ?s - store ?p - place)\n :precondition (and (up",
    )
    with pytest.raises(PDDLError) as err:
        parse_task(text, PROBLEM, "shelf.pddl", "p1.pddl")
    assert str(err.value).startswith("shelf.pddl:16:20:")
    assert "either" in str(err.value) and "one action per type" in str(err.value)


def test_two_parents_for_one_type_is_an_error_at_the_second():
    text = DOMAIN.replace("area crate - surface", "area crate - surface\n        area - depot")
    with pytest.raises(PDDLError) as err:
        parse_task(text, PROBLEM, "shelf.pddl", "p1.pddl")
    assert "type area is declared under depot and surface" in str(err.value)
    assert str(err.value).startswith("shelf.pddl:6:")


def test_one_name_twice_in_one_namespace_is_still_an_error_naming_it():
    text = DOMAIN.replace("(up ?c - crate) (clear", "(up ?c - crate) (in ?z) (clear")
    with pytest.raises(PDDLError) as err:
        parse_task(text, PROBLEM, "shelf.pddl", "p1.pddl")
    message = str(err.value)
    assert message.startswith("shelf.pddl:10:31:") and "in is declared twice in :predicates" in message
    assert "error_used_name" not in message


def test_common_ancestor():
    parents = type_parents("(define (domain x) (:types a b - t c - u t u - v v))")
    assert common_ancestor(["a", "b"], parents) == "t"
    assert common_ancestor(["a", "c"], parents) == "v"
    assert common_ancestor(["a", "zzz"], parents) == "object"


def test_a_type_alone_under_object_then_declared_again_is_read():
    # "area - object" loses its only name, so its "- object" goes too (else a dangling "-" would not parse).
    text = DOMAIN.replace(
        "(:types crate area place - object\n        depot - place",
        "(:types crate place - object\n        area - object\n        depot - place",
    )
    task = parse_task(text, PROBLEM, "shelf.pddl", "p1.pddl").strips
    assert task.is_of_type("s1", "surface") and task.is_of_type("s1", "area")


def test_an_action_declared_twice_is_an_error_at_the_second():
    text = DOMAIN.replace("(:action down", "(:action up")
    with pytest.raises(PDDLError) as err:
        parse_task(text, PROBLEM, "shelf.pddl", "p1.pddl")
    assert str(err.value) == "shelf.pddl:15:1: action up is declared twice"


def test_a_type_cycle_is_named_not_nested_too_deeply():
    text = DOMAIN.replace("depot - place", "depot - place\n        place - depot")
    with pytest.raises(PDDLError) as err:
        parse_task(text, PROBLEM, "shelf.pddl", "p1.pddl")
    assert "is its own ancestor" in str(err.value) and "types form a tree" in str(err.value)
    assert "nested too deeply" not in str(err.value)
