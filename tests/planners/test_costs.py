"""Action costs reach the plans: a planner's result and a Solution carry the plan's cost as VAL sums it, the optimal
mode minimises cost, and solve.unit_costs (``PlanningTask.without_costs``) makes every step cost 1."""

from __future__ import annotations

from support.paths import FIXTURES
from support.val_detail import val_details

from pipeline.pddl import load_task, parse_task
from pipeline.pddl.parse import unit_cost_text
from pipeline.planners import plan_cost, solve

ELEVATORS = FIXTURES / "adl" / "elevators"


def test_the_optimal_mode_minimises_cost_and_the_result_carries_vals_cost():
    task = load_task(ELEVATORS / "domain.pddl", ELEVATORS / "problem.pddl")
    optimal = solve(task, mode="optimal", timeout=60)
    assert optimal.status.found and optimal.optimal
    (val,) = val_details(ELEVATORS / "domain.pddl", ELEVATORS / "problem.pddl", [optimal.plan])
    assert val.goal_reached and optimal.cost == val.cost
    assert optimal.to_dict(with_states=False)["cost"] == val.cost
    satisficing = solve(task, mode="lama-first", timeout=60)
    assert satisficing.status.found and satisficing.cost >= optimal.cost


def test_unit_costs_minimise_length_instead():
    task = load_task(ELEVATORS / "domain.pddl", ELEVATORS / "problem.pddl")
    by_cost = solve(task, mode="optimal", timeout=60)
    unit = task.without_costs()
    assert not unit.strips.has_costs and task.strips.has_costs
    by_length = solve(unit, mode="optimal", timeout=60)
    assert by_length.status.found and by_length.cost == len(by_length.plan)
    assert len(by_length.plan) <= len(by_cost.plan)
    # A length-optimal plan costs at least the cost-optimal one under the domain's own costs.
    assert plan_cost(task.strips, by_length.plan) >= by_cost.cost


def test_unit_cost_text_keeps_an_action_whose_only_effect_was_its_cost():
    domain = """(define (domain c) (:requirements :strips :action-costs)
    (:predicates (p)) (:functions (total-cost) - number)
    (:action tick :parameters () :precondition (p) :effect (increase (total-cost) 3))
    (:action go :parameters () :precondition () :effect (and (p) (increase (total-cost) 1))))"""
    problem = "(define (problem q) (:domain c) (:init (= (total-cost) 0)) (:goal (p)) (:metric minimize (total-cost)))"
    assert parse_task(domain, problem).strips.has_costs
    plain = parse_task(unit_cost_text(domain), unit_cost_text(problem))
    assert not plain.strips.has_costs
    assert {a.name for a in plain.problem.actions} == {"tick", "go"}
    assert len(unit_cost_text(domain)) == len(domain)  # blanked in place: positions in errors stay right


def test_pyperplan_says_it_reads_strips_only():
    task = load_task(ELEVATORS / "domain.pddl", ELEVATORS / "problem.pddl")
    result = solve(task, mode="pyperplan", timeout=10)
    assert result.status.value == "error"
    assert "pyperplan reads STRIPS only; this task uses action costs" in result.message


def test_costs_without_a_total_cost_init_are_costs(tmp_path):
    # agricola's problems set no (= (total-cost) 0): unified-planning then reads the metric as a final-state
    # expression, not action costs; Fast Downward and VAL read the same costs either way.
    domain = """(define (domain c) (:requirements :strips :typing :action-costs)
    (:types w) (:predicates (p ?x - w) (done))
    (:functions (total-cost) - number (wc ?x - w) - number)
    (:action a :parameters (?x - w) :precondition (p ?x) :effect (and (done) (increase (total-cost) (wc ?x))))
    (:action b :parameters () :precondition () :effect (and (increase (total-cost) 1))))"""
    problem = """(define (problem q) (:domain c) (:objects w1 w2 - w) (:init (p w1) (p w2) (= (wc w1) 5) (= (wc w2) 3))
    (:goal (done)) (:metric minimize (total-cost)))"""
    (tmp_path / "d.pddl").write_text(domain)
    (tmp_path / "p.pddl").write_text(problem)
    task = load_task(tmp_path / "d.pddl", tmp_path / "p.pddl")
    assert task.strips.has_costs
    best = solve(task, mode="optimal", timeout=30)
    assert best.plan == ["(a w2)"] and best.cost == 3
    plans = [["(b)", "(a w1)"], ["(a w2)"]]
    vals = val_details(tmp_path / "d.pddl", tmp_path / "p.pddl", plans)
    assert [plan_cost(task.strips, p) for p in plans] == [v.cost for v in vals] == [6, 3]


def test_an_action_without_a_cost_effect_costs_nothing_in_a_cost_domain(tmp_path):
    # settlers' saw-wood and build-house have no (increase (total-cost) ...): VAL counts them 0, not 1.
    domain = """(define (domain c) (:requirements :strips :action-costs)
    (:predicates (p) (q)) (:functions (total-cost) - number)
    (:action paid :parameters () :precondition () :effect (and (p) (increase (total-cost) 4)))
    (:action free :parameters () :precondition (p) :effect (q)))"""
    for init in ("(= (total-cost) 0)", ""):  # the metric as action costs, and as a final-state expression
        problem = f"(define (problem q) (:domain c) (:init {init}) (:goal (q)) (:metric minimize (total-cost)))"
        (tmp_path / "d.pddl").write_text(domain)
        (tmp_path / "p.pddl").write_text(problem)
        task = load_task(tmp_path / "d.pddl", tmp_path / "p.pddl")
        (val,) = val_details(tmp_path / "d.pddl", tmp_path / "p.pddl", [["(paid)", "(free)"]])
        assert plan_cost(task.strips, ["(paid)", "(free)"]) == val.cost == 4
