from __future__ import annotations

import pytest
from support.paths import BLOCKSWORLD

from pipeline.domaingen.prune import prune
from pipeline.domaingen.suite import Suite
from pipeline.pddl import domain_task, load_task
from pipeline.planners import solve

BW = (BLOCKSWORLD / "domain.pddl").read_text()
PROBLEMS = [(p.name, p.read_text()) for p in sorted((BLOCKSWORLD / "problems").glob("*.pddl"))]


def _demo():
    task = load_task(BLOCKSWORLD / "domain.pddl", BLOCKSWORLD / "problems" / "p02.pddl")
    r = solve(task, "optimal", timeout=20)
    return {"objects": {o: "object" for o in task.strips.objects}, "states": r.states, "actions": r.plan}


def test_reference_passes():
    assert Suite(PROBLEMS, [_demo()]).run(BW) is None


def test_parse_error_is_reported():
    f = Suite(PROBLEMS).run(BW.replace("(:action stack", "(:action stack (("))
    assert f.check == "parse" and "domain.pddl:" in f.error


def test_undeclared_predicate_in_problem():
    f = Suite(PROBLEMS).run(BW.replace("(on-table ?x)", "(ontable ?x)"))
    assert f.check in ("parse", "problem")


def test_unsolvable_problem_names_it():
    broken = BW.replace(
        "(:action stack\n    :parameters (?x ?y)\n    :precondition (and (clear ?y) (holding ?x))",
        "(:action stack\n    :parameters (?x ?y)\n    :precondition (and (clear ?y) (holding ?x) (holding ?y))",
    )
    f = Suite(PROBLEMS).run(broken)
    assert f.check == "problem" and "no plan found" in f.error and "(define (problem" in f.problem


def test_demo_step_with_unmet_precondition():
    # pick-up now also needs (holding ?x): every pick-up in the demonstration fails.
    broken = BW.replace(
        "(and (clear ?x) (on-table ?x) (arm-empty))", "(and (clear ?x) (on-table ?x) (arm-empty) (holding ?x))"
    )
    f = Suite([], [_demo()]).run(broken)
    assert f.check == "demo" and "unmet precondition" in f.error and "(holding" in f.error


def test_demo_state_mismatch():
    # put-down forgets to make the arm empty again.
    broken = BW.replace(
        "(and (clear ?x) (arm-empty) (on-table ?x) (not (holding ?x)))",
        "(and (clear ?x) (on-table ?x) (not (holding ?x)))",
    )
    demo = _demo()
    if "(put-down" not in " ".join(demo["actions"]):
        return
    f = Suite([], [demo]).run(broken)
    assert f.check == "demo" and "missing (arm-empty)" in f.error


# slow (about 25-30 s on 2 cores): the fast suite prunes through tests/stages/test_gen_domains.py's LLM loop
@pytest.mark.slow
def test_prune_drops_what_is_unused_and_keeps_what_matters():
    padded = (
        BW.replace("(:predicates", "(:predicates (shiny ?x)")
        .replace(
            ":precondition (and (clear ?y) (holding ?x))",
            ":precondition (and (clear ?y) (holding ?x) (not (shiny ?x)))",
        )
        .replace("(:requirements :strips)", "(:requirements :strips :negative-preconditions)")
    )
    suite = Suite(PROBLEMS[:2], [_demo()], trusted_domain=BW)
    assert suite.run(padded) is None
    pruned, removed = prune(padded, "bw", lambda t: suite.run(t) is None, max_checks=120)
    task = domain_task(pruned)
    assert "shiny" not in task.predicates
    assert any("shiny" in r for r in removed)
    # the real preconditions survive: dropping (clear ?y) from stack would let plans cheat
    stack = task.schemas["stack"]
    assert {a.predicate for a in stack.pre_pos} == {"clear", "holding"}
    assert set(task.schemas) == {"pick-up", "put-down", "stack", "unstack"}
