"""Greedy action elimination: valid, never longer, and strictly shorter where steps are redundant."""

from __future__ import annotations

import random

import pytest
from support.paths import BLOCKSWORLD
from support.val_oracle import val_verdicts

from pipeline.generators.blocksworld import random_problem
from pipeline.pddl import load_task, parse_task, validate_actions
from pipeline.pddl.write import problem_text
from pipeline.planners import Session, SolveResult, SolveStatus, solve
from pipeline.planners.eliminate import eliminate

BW_DOMAIN = (BLOCKSWORLD / "domain.pddl").read_text()

# p03's optimal plan (12 steps, checked below against the optimal planner's length).
P03_OPTIMAL = [
    "(unstack d c)",
    "(put-down d)",
    "(unstack c b)",
    "(put-down c)",
    "(unstack f e)",
    "(stack f c)",
    "(unstack b a)",
    "(stack b e)",
    "(pick-up d)",
    "(stack d b)",
    "(pick-up a)",
    "(stack a f)",
]


@pytest.fixture(scope="module")
def p03():
    return load_task(BLOCKSWORLD / "domain.pddl", BLOCKSWORLD / "problems" / "p03.pddl")


def _is_subsequence(short: list[str], long: list[str]) -> bool:
    it = iter(long)
    return all(step in it for step in short)


def test_the_reference_plan_is_optimal_and_valid(p03):
    assert validate_actions(p03.strips, P03_OPTIMAL).success
    assert solve(p03, "optimal", timeout=30).length == len(P03_OPTIMAL)


def test_pick_up_put_down_pairs_go(p03):
    # After step 4 the arm is empty and d is on the table: picking it up and putting it back is a detour.
    detours = ["(pick-up d)", "(put-down d)", "(pick-up c)", "(put-down c)"]
    padded = P03_OPTIMAL[:4] + detours + P03_OPTIMAL[4:]
    assert validate_actions(p03.strips, padded).success
    assert eliminate(p03.strips, padded) == P03_OPTIMAL


def test_a_step_goes_with_the_steps_that_depend_on_it(p03):
    """Unstacking f and stacking it back: removing the unstack makes the stack inapplicable, so both go."""
    padded = ["(unstack f e)", "(stack f e)", *P03_OPTIMAL]
    assert eliminate(p03.strips, padded) == P03_OPTIMAL


def test_an_optimal_plan_is_left_alone(p03):
    assert eliminate(p03.strips, P03_OPTIMAL) == P03_OPTIMAL


def test_a_plan_that_is_not_a_plan_is_refused(p03):
    with pytest.raises(ValueError, match="unmet precondition"):
        eliminate(p03.strips, ["(stack a b)", *P03_OPTIMAL])
    with pytest.raises(ValueError, match="does not reach the goal"):
        eliminate(p03.strips, P03_OPTIMAL[:-1])


def _random_walk_task(seed: int, blocks: int = 5, steps: int = 60):
    """A random walk from a random state, and a problem whose goal is where the walk ends (so the walk is a plan)."""
    start = parse_task(BW_DOMAIN, random_problem(blocks, seed))
    strips = start.strips
    walk, states = strips.random_walk(strips.init, steps, random.Random(seed))
    goal = [a for a in strips.state_atoms(states[-1]) if a[0] in ("on", "on-table")]
    objects = dict.fromkeys(strips.objects, "object")
    text = problem_text(f"walk{seed}", "blocksworld", objects, sorted(strips.init_atoms), goal, typed=False)
    return text, [a.text for a in walk]


@pytest.mark.parametrize("seed", range(4))
def test_random_walks_shrink_to_valid_plans_without_a_removable_step(seed, tmp_path):
    text, walk = _random_walk_task(seed)
    task = parse_task(BW_DOMAIN, text)
    assert validate_actions(task.strips, walk).success
    short = eliminate(task.strips, walk)
    assert len(short) < len(walk) and _is_subsequence(short, walk)
    assert validate_actions(task.strips, short).success
    # The fixpoint: no single step can go on its own either (checked by the validator, not the pass).
    for i in range(len(short)):
        assert not validate_actions(task.strips, short[:i] + short[i + 1 :]).success, (seed, i)
    # And VAL, the validator of record, agrees on both plans.
    (tmp_path / "domain.pddl").write_text(BW_DOMAIN)
    (tmp_path / "problem.pddl").write_text(text)
    assert val_verdicts(tmp_path / "domain.pddl", tmp_path / "problem.pddl", [walk, short]) == ["valid", "valid"]


def test_session_shortens_the_plan_keeps_its_raw_length_and_traces_the_short_one(p03, monkeypatch):
    """A planner that returns a padded plan: with eliminate the result is the short plan and its own trace."""
    from pipeline.planners import fast_downward

    padded = ["(unstack f e)", "(stack f e)", *P03_OPTIMAL]

    def fake_solve(self, mode, timeout):
        return SolveResult(SolveStatus.SOLVED, mode, "fake", plan=list(padded), seconds=0.5)

    monkeypatch.setattr(fast_downward.FastDownwardSession, "solve", fake_solve)
    with Session(p03) as s:
        raw = s.solve("ff", 10)
        short = s.solve("ff", 10, eliminate=True)
    assert raw.plan == padded and raw.length_raw is None and len(raw.states) == len(padded) + 1
    assert short.plan == P03_OPTIMAL and short.length == 12 and short.length_raw == 14
    assert short.states == [p03.strips.state_strings(s) for s in _simulate(p03, P03_OPTIMAL)]
    assert short.seconds >= 0.5 and "eliminate_seconds" in short.stats
    assert short.to_dict()["length_raw"] == 14


def _simulate(task, plan):
    from pipeline.pddl import simulate

    return simulate(task.strips, plan)


def test_real_planner_plans_stay_valid_and_never_grow():
    for seed in range(2):
        task = parse_task(BW_DOMAIN, random_problem(8, seed))
        r = solve(task, "ff", timeout=30, eliminate=True)
        assert r.status is SolveStatus.SOLVED, r.message
        assert r.length <= r.length_raw and validate_actions(task.strips, r.plan).success


def test_the_command_line_eliminates_and_reports_the_raw_length(capsys):
    import json

    from pipeline.solve import main

    domain, problem = BLOCKSWORLD / "domain.pddl", BLOCKSWORLD / "problems" / "p03.pddl"
    assert main([str(domain), str(problem), "--eliminate", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["status"] == "solved" and out["length"] <= out["length_raw"]
    assert main([str(domain), str(problem), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["length_raw"] is None
