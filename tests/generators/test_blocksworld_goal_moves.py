"""generator_args.goal_moves: goals a few moves from the start give many distinct short problems over many blocks."""

from __future__ import annotations

import random
from dataclasses import dataclass, field

from support.paths import REPO

from pipeline.families import load_family
from pipeline.generators.blocksworld import check_args, generate
from pipeline.kinds.pddl import generator_args_problems
from pipeline.planners import solve
from pipeline.sampling.canonical import renaming_key
from pipeline.sampling.draws import _task

DOMAIN = str(REPO / "domains" / "bw_hard" / "domain.pddl")


@dataclass
class _Family:
    name: str = "test"
    generator_args: dict = field(default_factory=dict)


def short_classes(family, task_type: str, sizes: range, draws: int, lengths=range(10)) -> set[str]:
    """Renaming classes of the seeded draws whose optimal length is in ``lengths`` (default: under 10 steps,
    bw_hard's 0-10 bin)."""
    rng, out = random.Random(7), set()
    for i in range(draws):
        task = _task(generate(rng, sizes[i % len(sizes)], task_type, family), DOMAIN)
        result = solve(task, "bw-optimal", timeout=10)
        assert result.status.found
        if len(result.plan) in lengths:
            out.add(renaming_key(task.strips))
    return out


def test_goal_moves_give_distinct_short_stack_and_unstack_problems_where_uniform_states_give_none():
    # Stack and unstack of n blocks have one problem a shape of towers up to renaming: 3 blocks have two. The
    # benchmark's 50 of 0-10 per task type need many blocks, where a uniform goal is almost never short.
    near = _Family(generator_args={"goal_moves": {"share": 1.0, "max": 4}})
    for task_type in ("stack", "unstack"):
        assert len(short_classes(near, task_type, range(12, 25), 120)) >= 50
        assert len(short_classes(_Family(), task_type, range(12, 25), 15)) == 0


def test_bw_classic_goal_moves_give_distinct_ten_step_reorder_problems_at_its_largest_sizes():
    # experiment=paper's BW Classic length-10 bin (its largest quota) ran dry with max 5: at 7-8 blocks five random
    # moves seldom make a 10-step plan, uniform states mostly make longer ones, and stack/unstack have few classes.
    moves = load_family("bw_classic").generator_args["goal_moves"]
    assert moves == {"share": 0.5, "max": 7}
    near = _Family(generator_args={"goal_moves": {**moves, "share": 1.0}})
    five = _Family(generator_args={"goal_moves": {"share": 1.0, "max": 5}})
    ten = range(10, 11)
    assert len(short_classes(near, "reorder", range(7, 9), 300, ten)) >= 10  # seed 7: 16
    assert len(short_classes(five, "reorder", range(7, 9), 300, ten)) <= 4  # seed 7: 2


def test_without_goal_moves_the_draws_are_unchanged():
    a = generate(random.Random(3), 10, "reorder", _Family())
    b = generate(random.Random(3), 10, "reorder", _Family(generator_args={}))
    assert a.problem == b.problem


def test_bad_goal_moves_are_named_with_family_yaml_and_key(tmp_path):
    assert check_args({"goal_moves": {"share": 0.5, "max": 8}}) == []
    assert check_args({"goal_moves": {"share": 2, "max": 8}}) == [
        "generator_args.goal_moves.share=2: expected a number from 0 to 1"
    ]
    assert check_args({"goal_moves": {"share": 0.5}})[0].startswith("generator_args.goal_moves={'share': 0.5}")
    assert check_args({"moves": 1}) == ["generator_args.moves: unknown key; known: goal_moves"]
    family = load_family("bw_hard")
    assert generator_args_problems(family) == []
    bad = family.__class__(**{**family.__dict__, "generator_args": {"goal_moves": {"share": 0.5, "max": 0}}})
    assert generator_args_problems(bad) == [
        f"{family.path / 'family.yaml'}: generator_args.goal_moves.max=0: expected a whole number of moves >= 1"
    ]
