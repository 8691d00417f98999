"""ADL, action costs and derived predicates in the grounded task and validator, checked against VAL."""

from __future__ import annotations

import functools
import random
from pathlib import Path

import pytest
import unified_planning
from support.val_detail import fuzzed, val_details

from pipeline.errors import SchemaError, UnsupportedRequirementError
from pipeline.pddl import load_task, parse_domain, parse_task, validate_actions, validate_plan_text
from pipeline.pddl.derived import axioms_as_actions, strata
from pipeline.pddl.ground import AdlGroundAction, GroundAction, StripsTask

ADL = Path(__file__).resolve().parents[1] / "fixtures" / "adl"
FIXTURES = Path(__file__).resolve().parents[1] / "fixtures"
UNSUPPORTED = FIXTURES / "unsupported"
UP_PDDL = Path(unified_planning.__file__).parent / "test" / "pddl"
BW = Path(__file__).resolve().parents[2] / "domains" / "blocksworld"


@functools.cache
def _parsed(name: str):
    return load_task(ADL / name / "domain.pddl", ADL / name / "problem.pddl")


def _load(name: str, **kw):
    task = _parsed(name)
    if kw:
        return StripsTask.from_up(task.problem, task.constants, **kw)
    return task.strips


def _plan(name: str) -> list[str]:
    return [line.strip() for line in (ADL / name / "plan.txt").read_text().splitlines() if line.strip()]


@pytest.mark.parametrize(
    "name",
    ["mix", "micfull", "elevators", pytest.param("optical", marks=pytest.mark.slow)],  # optical: ~3 s
)
def test_verdicts_match_val_on_plans_and_broken_variants(name):
    """Valid or not, the first bad step and the cost, on a planner's plan and fuzzed variants of it."""
    task = _load(name)
    plan = _plan(name)
    by_type = {t: task.objects_of_type(t) for t in set(task.objects.values())}
    plans = [
        plan,
        *fuzzed(plan, by_type, task.objects, random.Random(0)),
        *fuzzed(plan, by_type, task.objects, random.Random(1)),
    ]
    theirs = val_details(ADL / name / "domain.pddl", ADL / name / "problem.pddl", plans)
    assert theirs[0].goal_reached  # the fixture's plan is a solution
    assert any(not v.valid for v in theirs[1:])  # and the fuzz broke some
    for p, val in zip(plans, theirs, strict=True):
        ours = validate_actions(task, p)
        assert (ours.valid, ours.goal_reached, ours.first_invalid_step) == (
            val.valid,
            val.goal_reached,
            val.first_invalid_step,
        ), p
        if val.goal_reached:
            assert ours.cost == val.cost, p


def test_costs_come_from_the_metric_and_unit_costs_ignores_them():
    plan = _plan("elevators")
    assert validate_actions(_load("elevators"), plan).cost == 66  # VAL's "Value: 66"
    unit = _load("elevators", unit_costs=True)
    assert unit.adl_features() == []
    assert validate_actions(unit, plan).cost == len(plan)


def test_a_cost_that_reads_an_undefined_function_value_is_a_bad_step():
    # (dist b a) is not in the :init; VAL stops there too ("undefined expression").
    v = validate_actions(_load("mix"), ["(move a b)", "(move b a)"])
    assert (v.valid, v.first_invalid_step, v.cost) == (False, 1, 3)
    assert "(move b a)" in v.reason and ":init" in v.reason


def test_a_failed_formula_is_named_with_the_steps_arguments():
    v = validate_actions(_load("mix"), ["(light a)"])
    assert v.first_invalid_step == 0
    assert v.unmet_preconditions == ["(forall (?b - ball) (imply (at ?b a) (toggle)))"]


def test_a_goal_formula_counts_as_one_goal_literal():
    v = validate_actions(_load("mix"), ["(move a b)", "(move b home)"])
    assert v.valid and not v.goal_reached
    assert v.unsatisfied_goals == ["(or (clean c) (toggle))"]
    assert v.goal_fraction == 0.5


def test_conditional_effects_read_the_state_before_the_step():
    task = _load("mix")
    flip = task.instantiate("flip", ())
    assert isinstance(flip, AdlGroundAction)
    toggle = task.mask([("toggle", ())])
    once = flip.apply(task.init)
    assert once & toggle
    # Both conditions read the old state: a second flip turns it off (it would stay on if the first
    # effect's delete were seen by the second's condition).
    assert not flip.apply(once) & toggle


def test_add_and_delete_of_one_atom_leave_it_true():
    task = _load("mix")
    lit = task.mask([("lit", ("a",))])
    light = task.instantiate("light", ("a",))
    state = light.apply(task.init)
    assert state & lit and light.apply(state) & lit  # the second light deletes and adds (lit a): adds win


def test_derived_atoms_follow_every_step():
    task = _load("mix")
    s0 = task.init
    assert task.holds(s0, ("reachable", ("home",))) and task.holds(s0, ("isolated", ("c",)))
    s1 = task.instantiate("move", ("a", "b")).apply(s0)
    assert task.holds(s1, ("reachable", ("a",)))  # via b -> home -> a
    assert strata(task.axioms) == {"reachable": 0, "isolated": 1}


def test_a_domain_that_negates_its_own_derived_predicate_is_refused():
    domain = (FIXTURES / "derived.pddl").read_text().replace("(:derived (q) (p))", "(:derived (q) (not (q)))")
    task = parse_task(domain, "(define (problem x) (:domain der) (:init) (:goal (p)))")
    with pytest.raises(SchemaError, match="not stratifiable"):
        _ = task.strips.init


def test_derived_rewrite_keeps_line_numbers():
    text = (ADL / "optical" / "domain.pddl").read_text()
    assert axioms_as_actions(text).count("\n") == text.count("\n")


def test_strips_tasks_stay_on_the_fast_path():
    task = load_task(BW / "domain.pddl", BW / "problems" / "p03.pddl").strips
    assert task.adl_features() == []
    assert {type(a) for a in task.ground_actions()} == {GroundAction}


def test_ground_actions_and_random_walks_work_on_adl_tasks():
    task = _load("micfull")
    walk, states = task.random_walk(task.init, 20, random.Random(0))
    assert walk and all(isinstance(a, AdlGroundAction) for a in walk)
    assert validate_actions(task, [a.text for a in walk]).valid


@pytest.mark.parametrize("domain", ["citycar", "safe_road", "miconic"])
def test_unified_planning_adl_benchmarks_are_read(domain):
    problem = parse_domain((UP_PDDL / domain / "domain.pddl").read_text(), domain)
    assert problem.actions


def test_a_cost_domain_read_alone_keeps_its_costs():
    from pipeline.pddl import domain_task

    task = domain_task((ADL / "elevators" / "domain.pddl").read_text())
    assert task.schemas["move-up-slow"].cost == ("fn", "travel-slow", (1, 2))
    assert task.schemas["board"].cost is None


@pytest.mark.parametrize(
    "file, requirement", [("numeric.pddl", ":numeric-fluents"), ("durative.pddl", ":durative-actions")]
)
def test_numbers_beyond_total_cost_and_time_stay_refused(file, requirement):
    with pytest.raises(UnsupportedRequirementError) as err:
        parse_domain((UNSUPPORTED / file).read_text(), file)
    assert err.value.requirement == requirement


def test_validate_plan_text_reports_cost_for_strips_as_length():
    task = load_task(BW / "domain.pddl", BW / "problems" / "p03.pddl").strips
    walk, _ = task.random_walk(task.init, 5, random.Random(0))
    v = validate_plan_text(task, "\n".join(a.text for a in walk))
    assert v.cost == len(walk) == v.steps_applied
