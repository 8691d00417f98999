"""make_cot's grid records: one checked CoT-D row a step, the decomposition row, the ablations, the pairs."""

from __future__ import annotations

import random
from dataclasses import replace

import pytest

from pipeline.kinds import kind
from pipeline.kinds.grid.cotd import check_cotd, read_move
from pipeline.kinds.grid.state import Turn
from pipeline.kinds.groups import group_config
from pipeline.records import CotRecord, Problem
from pipeline.worlds.houses import generate_house

GRID = group_config("grid", {"rules.max_steps": 40, "rules.max_failures": 5})


def _problem(seed=5, task="pickup") -> Problem:
    spec = generate_house(seed, 8, task, None)
    return Problem(
        id=f"p{seed}",
        family="grid_room",
        family_split="seen",
        split="train",
        task_kind="grid",
        task_type=task,
        size=8,
        reference_length=0,
        optimal_length=None,
        optimal=False,
        length_bin="1-3",
        labeler="oracle",
        reference_plan=[],
        key="",
        data=spec,
    )


def _solution(problem):
    out = kind("grid").solve(problem, None, {"grid": GRID})
    assert out.records, out.rejections
    return out.records[0]


@pytest.mark.parametrize("fmt", ["compact", "paper"])
def test_every_step_is_a_checked_record_and_the_decomposition_comes_first(fmt):
    p = _problem()
    sol = _solution(p)
    made = kind("grid").cot_turns(p, None, sol, "template", {"format": fmt, "grid": GRID}, random.Random(0))
    assert made.rejections == []
    td, steps = made.turns[0], made.turns[1:]
    assert td.step is None and p.data["instruction"] in td.question[-1]["content"] and "PICKUP" in td.answer
    assert [t.step for t in steps] == list(range(len(sol.plan)))
    for t, step in zip(steps, sol.data["steps"], strict=False):
        assert check_cotd(t.answer, Turn.from_data(step["turn"]), fmt) == {}
        assert read_move(t.answer, fmt) == tuple(step["move"])
        assert t.question[-1]["role"] == "user"


def test_plan_style_answers_the_coordinates_alone():
    p = _problem()
    sol = _solution(p)
    made = kind("grid").cot_turns(
        p, None, sol, "plan", {"format": "compact", "grid": replace(GRID, decomposition=False)}, random.Random(0)
    )
    assert all(t.answer.count("\n") == 0 and t.answer.startswith("next ") for t in made.turns)


def test_a_step_whose_move_is_not_shortest_is_rejected_not_kept():
    p = _problem()
    sol = _solution(p)
    steps = [dict(s) for s in sol.data["steps"]]
    turn = Turn.from_data(steps[0]["turn"])
    worse = next(c for _, c in turn.board.neighbours(turn.agent) if c != tuple(steps[0]["move"]))
    steps[0] = {**steps[0], "move": list(worse)}
    bad = sol.replace(data={"steps": steps})
    made = kind("grid").cot_turns(p, None, bad, "template", {"format": "compact", "grid": GRID}, random.Random(0))
    rejected = made.rejections
    assert [r.info["turn"] for r in rejected] == [0] and str(rejected[0].reason) == "claims_contradict"
    assert 0 not in [t.step for t in made.turns]


def test_other_styles_are_refused_with_the_ones_that_work():
    p = _problem()
    with pytest.raises(Exception, match="template or plan"):
        kind("grid").cot_turns(p, None, _solution(p), "llm", {"grid": GRID}, random.Random(0))


def test_preference_pairs_reject_an_illegal_or_longer_move():
    p = _problem()
    sol = _solution(p)
    settings = {"format": "compact", "grid": GRID}
    turns = kind("grid").cot_turns(p, None, sol, "template", settings, random.Random(0)).turns
    records = [
        CotRecord(
            problem_id=p.id,
            family=p.family,
            split=p.split,
            length_bin=p.length_bin,
            style="template",
            plan_kind="oracle",
            reference_length=0,
            plan=sol.plan,
            length=len(sol.plan),
            verified=True,
            messages=[*t.question, {"role": "assistant", "content": t.answer}],
            turn=t.step,
        )
        for t in turns
    ]
    made = kind("grid").preference_pairs(
        p, None, records, {**settings, "pairs_per_problem": 1, "seed": 0, "style": "template"}
    )
    pairs, rejected = made.pairs, made.rejections
    assert rejected == [] and len(pairs) == len(sol.plan)
    for pair in pairs:
        turn = Turn.from_data(sol.data["steps"][pair.detail["turn"]]["turn"])
        assert pair.rejected_kind in ("illegal", "longer") and pair.chosen[0]["content"] != pair.rejected[0]["content"]
        assert check_cotd(pair.rejected[0]["content"], turn, "compact") != {}  # checked worse
        assert check_cotd(pair.chosen[0]["content"], turn, "compact") == {}
