"""The grounded task against unified-planning's simulator: same applicable actions, same successors."""

from __future__ import annotations

import random
from pathlib import Path

import pytest
import unified_planning
from support.paths import BLOCKSWORLD, fixture_pair
from unified_planning.engines.sequential_simulator import UPSequentialSimulator

from pipeline.pddl import load_task

UP_PDDL = Path(unified_planning.__file__).parent / "test" / "pddl"

CASES = [
    (BLOCKSWORLD / "domain.pddl", BLOCKSWORLD / "problems" / "p03.pddl"),
    fixture_pair("logistics_typed"),
    fixture_pair("gripper_upper"),
    fixture_pair("keys_neg"),
    (UP_PDDL / "depot" / "domain.pddl", UP_PDDL / "depot" / "problem.pddl"),
]


def _up_state_atoms(problem, up_state) -> set[str]:
    return {
        "(" + " ".join([f.fluent().name] + [str(a) for a in f.args]) + ")"
        for f in problem.initial_values
        if up_state.get_value(f).is_true()
    }


@pytest.mark.parametrize("domain, problem", CASES, ids=lambda p: Path(p).parent.name)
def test_applicable_actions_and_successors_match_unified_planning(domain, problem):
    task = load_task(domain, problem)
    strips = task.strips
    sim = UPSequentialSimulator(task.problem)
    rng = random.Random(7)
    state, up_state = strips.init, sim.get_initial_state()
    for _ in range(25):
        ours = {a.text for a in strips.applicable(state)}
        theirs = {
            "(" + " ".join([a.name] + [str(p) for p in params]) + ")"
            for a, params in sim.get_applicable_actions(up_state)
        }
        assert ours == theirs
        assert set(strips.state_strings(state)) == _up_state_atoms(task.problem, up_state)
        if not ours:
            break
        action = rng.choice(sorted(strips.applicable(state), key=lambda a: a.text))
        state = action.apply(state)
        up_state = sim.apply(up_state, task.problem.action(action.name), [task.problem.object(o) for o in action.args])


def test_random_walk_stays_applicable():
    strips = load_task(BLOCKSWORLD / "domain.pddl", BLOCKSWORLD / "problems" / "p03.pddl").strips
    actions, states = strips.random_walk(strips.init, 30, random.Random(3))
    assert len(states) == len(actions) + 1 == 31
    for a, before, after in zip(actions, states, states[1:], strict=False):
        assert a.applicable(before) and a.apply(before) == after


def test_static_predicates_prune_grounding():
    strips = load_task(*fixture_pair("logistics_typed")).strips
    drives = [a for a in strips.ground_actions() if a.name == "drive-truck"]
    # Only pairs of places in the same city: 2 trucks x 2 cities x 2 x 2 places.
    assert len(drives) == 16
    for a in drives:
        assert ("in-city", (a.args[1], a.args[3])) in strips.init_atoms
        assert ("in-city", (a.args[2], a.args[3])) in strips.init_atoms
