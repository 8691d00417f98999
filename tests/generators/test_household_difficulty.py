"""The household families' interactions, full target states, bounds and plans by construction
(pipeline.generators.household: trivial_bound, handled_twice, lower_bound, constructive_plan)."""

from __future__ import annotations

import random

import pytest
from support.val_oracle import val_verdicts

from pipeline.families import load_family
from pipeline.generators import household as hh
from pipeline.pddl import parse_task
from pipeline.pddl.ground import format_atom
from pipeline.pddl.validate import simulate
from pipeline.planners import solve
from pipeline.problems import cached_domain

FAMILIES = ["prepare_experiment", "reorganize_room", "machine_parts_assembly"]
# Sizes whose plans reach the paper's 20-30 and 30+ bins.
LONG = {"prepare_experiment": (16, 24), "reorganize_room": (14, 24), "machine_parts_assembly": (14, 22)}


def _draft(name: str, seed: int, size: int, i: int = 0):
    fam = load_family(name)
    return fam, getattr(hh, name)(random.Random(seed), size, fam.task_types[i % len(fam.task_types)], fam)


def _final_on_target_predicates(task, plan: list[str], target: list) -> set[str]:
    last = task.strips.state_atoms(simulate(task.strips, plan)[-1])
    preds = {p for p, _ in target}
    return {format_atom(a) for a in last if a[0] in preds}


def test_a_piece_on_the_one_it_must_end_on_is_handled_twice():
    """Pile [y, x] in storage, goal y on the platform and x on y: x must go aside first (6 steps, not 4)."""
    init = [("hand-empty", ()), ("on-furniture", ("y", "shelf")), ("on", ("x", "y")), ("clear", ("x",))]
    goal = [("on-furniture", ("y", "platform")), ("on", ("x", "y"))]
    assert hh.trivial_bound(init, goal) == 4
    assert hh.handled_twice(init, goal) == {"x"}
    assert hh.lower_bound(init, goal) == 6
    plan = hh.constructive_plan(init, goal)
    assert plan is not None and len(plan) == 6 and plan[-1] == "(stack x y)"
    # The other order is direct: the top piece x goes to the platform first, then y on x.
    flipped = [("on-furniture", ("x", "platform")), ("on", ("y", "x"))]
    assert hh.handled_twice(init, flipped) == set() and hh.lower_bound(init, flipped) == 4
    assert len(hh.constructive_plan(init, flipped)) == 4


def test_an_item_on_the_lid_of_the_container_it_goes_into_is_handled_twice():
    init = [
        ("hand-empty", ()),
        ("on-furniture", ("box", "desk")),
        ("on", ("cup", "box")),
        ("clear", ("cup",)),
        ("closed", ("box",)),
    ]
    goal = [("in", ("cup", "box")), ("on-furniture", ("box", "desk")), ("closed", ("box",))]
    assert hh.trivial_bound(init, goal) == 4  # take + pack, open, close
    assert hh.lower_bound(init, goal) == 6  # and the cup goes aside while the lid opens
    assert len(hh.constructive_plan(init, goal)) == 6


@pytest.mark.parametrize("name", FAMILIES)
def test_small_problems_optimal_length_is_at_least_the_lower_bound_and_certificates_are_right(name):
    """Fast Downward's A* with LM-cut on small problems: never below the lower bound, and equal to the
    generator's ``optimal_length`` wherever the generator certifies one."""
    checked = 0
    for i in range(5):
        fam, d = _draft(name, i, 2 + i, i)
        task = parse_task(fam.domain_file.read_text(), d.problem)
        result = solve(task, mode="optimal", timeout=20)
        assert result.status.found and result.optimal, (name, i, result.status)
        assert d.meta["trivial_bound"] <= d.meta["lower_bound"] <= result.length
        if d.meta["optimal_length"] is not None:
            assert d.meta["optimal_length"] == result.length, (name, i)
            checked += 1
    assert checked >= 4


@pytest.mark.parametrize("name", FAMILIES)
def test_target_is_full_and_holds_at_the_end_of_every_plan(name):
    """The target is non-empty and, on its predicates, is exactly what the planner's plan and the
    generator's plan end in (so both score 1.0 on success and progress)."""
    for i, size in enumerate([1, 3, 6, 9]):
        fam, d = _draft(name, 10 + i, size, i)
        assert d.target, (name, size)
        task = parse_task(fam.domain_file.read_text(), d.problem)
        plan = solve(task, mode="ff", timeout=20).plan
        want = {format_atom(a) for a in d.target}
        assert _final_on_target_predicates(task, plan, d.target) == want, (name, size)
        if d.meta["certified_plan"]:
            assert _final_on_target_predicates(task, d.meta["certified_plan"], d.target) == want


def test_targets_name_every_objects_place():
    _, d = _draft("prepare_experiment", 1, 8)
    assert sorted(d.target) == sorted(d.goal_pos)
    assert {a[1][0] for a in d.target} == set(d.objects) - {o for o, t in d.objects.items() if t == "furniture"}
    _, d = _draft("reorganize_room", 1, 8)
    containers = {o for o, t in d.objects.items() if t == "container"}
    assert {("closed", (c,)) for c in containers} <= set(d.target)
    assert {a[1][0] for a in d.target if a[0] != "closed"} == {o for o, t in d.objects.items() if t != "furniture"}
    _, d = _draft("machine_parts_assembly", 1, 8)
    parts = {o for o, t in d.objects.items() if t == "part"}
    assert {a[1][0] for a in d.target if a[0] == "mounted"} == parts
    assert {a[1][0] for a in d.target if a[0] == "assembled"} == parts


@pytest.mark.parametrize("name", FAMILIES)
def test_long_problems_are_mostly_not_trivial(name):
    """At sizes whose plans are 30-60 steps, most problems need a put-aside or a second handling.

    The generator certifies the optimal length of almost all of them (a plan it built, valid, as long as a
    lower bound), so the share at the trivial bound is measured, not guessed. The generator before the
    interactions were added had every item move once here (100% at the bound)."""
    fam = load_family(name)
    lo, hi = LONG[name]
    domain = fam.domain_file.read_text()
    drafts = [_draft(name, 100 + i, lo + i % (hi - lo + 1), i)[1] for i in range(30)]
    certified = [d for d in drafts if d.meta["optimal_length"] is not None]
    assert len(certified) >= 0.8 * len(drafts)
    for d in certified[:5]:  # the certificates are real plans that reach the goal
        s = parse_task(domain, d.problem).strips
        assert s.is_goal(simulate(s, d.meta["certified_plan"])[-1])
    trivial = sum(d.meta["optimal_length"] == d.meta["trivial_bound"] for d in certified) / len(certified)
    assert trivial < 0.5, f"{name}: {trivial:.0%} of long problems at the trivial bound"
    assert max(d.meta["optimal_length"] for d in certified) >= 40


@pytest.mark.parametrize("name", FAMILIES)
def test_val_agrees_the_generators_plans_reach_the_goal(name, tmp_path):
    fam = load_family(name)
    problems = []
    for i in range(3):
        _, d = _draft(name, 200 + i, 5 + 3 * i, i)
        if d.meta["certified_plan"]:
            path = tmp_path / f"p{i}.pddl"
            path.write_text(d.problem)
            problems.append((path, d.meta["certified_plan"]))
    assert problems
    for path, plan in problems:
        assert val_verdicts(fam.domain_file, path, [plan, plan[:-1]]) == ["valid", "goal"]


@pytest.mark.slow
@pytest.mark.parametrize("name", FAMILIES)
def test_largest_problems_are_solved_by_the_planner(name):
    fam = load_family(name)
    domain = fam.domain_file.read_text()
    for i in range(3):
        d = getattr(hh, name)(random.Random(300 + i), fam.sizes["max"], fam.task_types[i % len(fam.task_types)], fam)
        task = parse_task(domain, d.problem)
        result = solve(task, mode="ff", timeout=60)
        assert result.status.found, (name, i, result.status)
        assert len(result.plan) >= d.meta["lower_bound"]
        assert _final_on_target_predicates(task, result.plan, d.target) == {format_atom(a) for a in d.target}


@pytest.mark.parametrize("name", FAMILIES)
def test_every_size_gives_solvable_problems_with_consistent_goals(name):
    """At every size and task type, the generator's own plan reaches the goal (so the problem is solvable)
    and no two objects are to end on the same one (a bottom piece that kept another could not take a third)."""
    fam = load_family(name)
    dom = cached_domain(str(fam.domain_file))[1]
    types = [*fam.task_types, ""]
    for size in range(fam.sizes["min"], fam.sizes["max"] + 1):
        for i in range(2):
            d = getattr(hh, name)(random.Random(1000 + 2 * size + i), size, types[(size + i) % len(types)], fam)
            supports = [a[1][1] for a in d.goal_pos if a[0] == "on"]
            assert len(supports) == len(set(supports)), (name, size, i)
            plan = hh.constructive_plan(d.init, d.goal_pos)
            s = dom.instance(d.objects, d.init, d.goal_pos, [])
            assert plan is not None and s.is_goal(simulate(s, plan)[-1]), (name, size, i)
