"""The blocksworld optimal solver against Fast Downward's A* with LM-cut."""

from __future__ import annotations

import random

import pytest
from support.paths import REPO

from pipeline.generators.blocksworld import generate_align, make_draft, sample_task
from pipeline.pddl import parse_task, validate_actions
from pipeline.planners import SolveStatus, solve

BW = (REPO / "domains" / "bw_hard" / "domain.pddl").read_text()
ALIGN = (REPO / "domains" / "bw_align" / "domain.pddl").read_text()


class _Family:
    name = "test"


@pytest.mark.parametrize("task_type", ["stack", "unstack", "reorder"])
def test_lengths_match_fast_downward_optimal(task_type):
    rng = random.Random(task_type)
    for _ in range(12):
        n = rng.randint(2, 7)
        init, goal = sample_task(rng, n, task_type)
        task = parse_task(BW, make_draft("p", task_type, init, goal).problem)
        ours = solve(task, "bw-optimal", timeout=10)
        ref = solve(task, "optimal", timeout=60)
        assert ref.status is SolveStatus.SOLVED
        assert ours.status is SolveStatus.SOLVED and ours.length == ref.length, (init, goal)
        assert ours.optimal and validate_actions(task.strips, ours.plan).success


# slow (about 16 s on 2 cores): the fast suite keeps the classic-blocksworld cross-checks of this file
@pytest.mark.slow
def test_align_lengths_match_fast_downward_optimal():
    rng = random.Random(11)
    for _ in range(25):
        draft = generate_align(rng, rng.randint(2, 5), rng.choice(["stack", "unstack", "reorder"]), _Family)
        task = parse_task(ALIGN, draft.problem)
        ours = solve(task, "bw-optimal", timeout=10)
        ref = solve(task, "optimal", timeout=60)
        assert ours.length == ref.length, draft.problem
        assert validate_actions(task.strips, ours.plan).success


def test_large_problems_are_fast_and_valid():
    rng = random.Random(5)
    init, goal = sample_task(rng, 30, "reorder")
    task = parse_task(BW, make_draft("p", "reorder", init, goal).problem)
    r = solve(task, "bw-optimal", timeout=20)
    assert r.status is SolveStatus.SOLVED and r.seconds < 5
    assert validate_actions(task.strips, r.plan).success
    ff = solve(task, "ff", timeout=30)
    assert r.length <= ff.length


def test_stack_and_unstack_lengths_have_closed_forms():
    rng = random.Random(2)
    for n in (5, 12, 20):
        init, goal = sample_task(rng, n, "unstack")
        task = parse_task(BW, make_draft("p", "unstack", init, goal).problem)
        # Every block not at the bottom of a tower moves once to the table.
        assert solve(task, "bw-optimal", timeout=10).length == 2 * (n - len(init))
        init, goal = sample_task(rng, n, "stack")
        task = parse_task(BW, make_draft("p", "stack", init, goal).problem)
        assert solve(task, "bw-optimal", timeout=10).length == 2 * (n - len(goal))


def test_refuses_tasks_it_cannot_handle():
    partial = (
        "(define (problem p) (:domain blocksworld) (:objects a b) "
        "(:init (on-table a) (on-table b) (clear a) (clear b) (arm-empty)) (:goal (on a b)))"
    )
    r = solve(parse_task(BW, partial), "bw-optimal", timeout=5)
    assert r.status is SolveStatus.ERROR and "every block its support" in r.message
