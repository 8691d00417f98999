"""The closed-loop grid episode: answers read and played, failures counted with their reasons, the score and its
metrics."""

from __future__ import annotations

import random
from dataclasses import replace

from pipeline.kinds.grid.cotd import move_line, read_move
from pipeline.kinds.grid.episode import GridEpisode
from pipeline.kinds.grid.oracle import oracle_move
from pipeline.kinds.groups import group_config
from pipeline.worlds.board import decode
from pipeline.worlds.houses import generate_house

GRID = group_config("grid", {"rules.max_steps": 30, "rules.max_failures": 3, "subgoals": "truth"})
SETTINGS = {"format": "compact", "style": "template", "grid": GRID}


def _spec(seed: int = 3, task: str = "pickup") -> dict:
    return generate_house(seed, 8, task, None)


def _play(ep: GridEpisode, answer) -> None:
    while ep.messages() is not None:
        ep.feed(answer(ep))


def test_the_oracle_through_the_prompts_succeeds_with_spl_one():
    ep = GridEpisode(_spec(), SETTINGS)
    first = ep.messages()
    assert first[0]["content"] == "Move." and "at " in first[1]["content"]  # the compact R2C prompt
    _play(ep, lambda e: move_line(oracle_move(e.turn()), "compact"))
    s = ep.score()
    assert s.success and s.progress_score == 1.0 and s.valid and s.first_invalid_step is None
    m = s.metrics
    assert m["spl"] == 1.0 and m["steps"] == m["shortest"] == len(s.plan) and m["failed_moves"] == 0
    assert m["calls"] == len(s.plan) and m["subgoals_done"] == m["subgoals"] == 2
    assert m["trajectory"][0] == m["start"] and len(m["trajectory"]) == len(s.plan) + 1
    assert decode(m["full_board"]).size == (
        6,
        6,
    )  # the 8x8 room inside its walls and m["targets"] == _spec()["target_classes"]


def test_unparsable_and_illegal_answers_are_counted_failures_that_end_the_episode():
    answers = iter(["I would go left", "next 1,1", "next 99,99"])  # unparsable, a wall, off the board
    ep = GridEpisode(_spec(), SETTINGS)
    _play(ep, lambda e: next(answers))
    s = ep.score()
    assert not s.success and not s.valid and s.first_invalid_step == 0
    m = s.metrics
    assert m["failed_moves"] == 3 and m["calls"] == 3 and m["spl"] == 0.0 and m["steps"] == 3
    assert m["failure_reasons"]["unparsable"] == 1 and sum(m["failure_reasons"].values()) == 3
    assert s.plan == ["?", "[1, 1]", "[99, 99]"] and "failed moves (F=3)" in s.reason


def test_an_episode_out_of_steps_says_so():
    ep = GridEpisode(_spec(), {**SETTINGS, "grid": replace(GRID, rules=replace(GRID.rules, max_steps=2))})
    here = ep.turn().agent
    moves = iter([])

    def back_and_forth(e):  # legal moves that get nowhere
        nonlocal moves
        cells = [c for _, c in e.turn().board.neighbours(here) if e.turn().board.passable(c)]
        return move_line(cells[0] if e.turn().agent == here else here, "compact")

    _play(ep, back_and_forth)
    s = ep.score()
    assert not s.success and s.metrics["steps"] == 2 and "out of steps (T=2)" in s.reason and s.valid


def test_the_reference_rows_answer_themselves_and_make_no_llm_calls():
    ep = GridEpisode(_spec(), SETTINGS)
    rng = random.Random(0)
    while ep.messages() is not None:
        answer = ep.reference_answer("random", rng)
        assert answer.reason is None and read_move(answer.output, "compact") is not None
        ep.feed(answer.output)
    s = ep.score()
    assert s.metrics["calls"] == 0 and s.metrics["failed_moves"] == 0  # a random legal move never fails
    assert 0.0 <= s.metrics["spl"] <= 1.0


def test_with_model_subgoals_a_right_decomposition_is_played_and_a_wrong_one_ends_the_episode():
    from pipeline.kinds.grid.decompose import td_answer

    spec = _spec()
    settings = {**SETTINGS, "grid": replace(GRID, subgoals="model")}
    ep = GridEpisode(spec, settings)
    assert ep.messages()[0]["content"] == "Decompose." and spec["instruction"] in ep.messages()[1]["content"]
    ep.feed(td_answer([tuple(s) for s in spec["subgoals"]], "compact"))
    _play(ep, lambda e: move_line(oracle_move(e.turn()), "compact"))
    s = ep.score()
    assert s.success and s.metrics["decomposition"] == "ok" and s.metrics["calls"] == s.metrics["steps"] + 1

    ep = GridEpisode(spec, settings)
    ep.feed("GOTO nothing")
    assert ep.messages() is None
    s = ep.score()
    assert not s.success and s.reason.startswith("decomposition: ") and s.metrics["decomposition"] != "ok"
    assert s.metrics["steps"] == 0 and s.metrics["calls"] == 1


def test_spl_counts_the_moves_executed_not_the_failed_ones():
    ep = GridEpisode(_spec(), SETTINGS)
    ep.feed("next 1,1")  # into the wall: a failed move that goes nowhere
    _play(ep, lambda e: move_line(oracle_move(e.turn()), "compact"))
    s = ep.score()
    m = s.metrics
    assert s.success and m["failed_moves"] == 1 and m["steps"] == m["moves"] + 1
    assert m["moves"] == m["shortest"] and m["spl"] == 1.0  # the path is the oracle's: failures add none


def _house(task: str, size: int = 12):
    """The first house of the task type the generator accepts (seeds in turn)."""
    for seed in range(60):
        try:
            return generate_house(seed, size, task, None)
        except ValueError:
            continue
    raise AssertionError(f"no {task} house in 60 seeds")


def test_gc_reads_the_end_state_so_a_put_half_done_scores_half():
    spec = _house("put")
    ep = GridEpisode(spec, SETTINGS)
    start = ep.score()
    assert start.goal_fraction == 0.0 and [c for _, c in start.metrics["goal_conditions"]] == [False, False]
    while ep.session.subgoals_done < 2:  # the oracle until the object is picked up, not put down
        ep.feed(move_line(oracle_move(ep.turn()), "compact"))
    half = ep.score()
    assert not half.success and half.goal_fraction == 0.5 and half.metrics["goal_condition"] == 0.5
    assert [c for _, c in half.metrics["goal_conditions"]] == [True, False]  # moved, not yet next to the target
    _play(ep, lambda e: move_line(oracle_move(e.turn()), "compact"))
    assert ep.score().success and ep.score().goal_fraction == 1.0


def test_every_task_type_the_oracle_finishes_meets_all_its_goal_conditions_and_none_at_the_start():
    for task in ("goto", "pickup", "put", "open"):
        spec = _house(task)
        ep = GridEpisode(spec, SETTINGS)
        assert not any(c for _, c in ep.score().metrics["goal_conditions"]), task
        _play(ep, lambda e: move_line(oracle_move(e.turn()), "compact"))
        s = ep.score()
        assert s.success and s.goal_fraction == 1.0 and s.metrics["goal_conditions"], task


def test_a_right_decomposition_unlike_the_reference_is_played_and_scored_on_the_task():
    spec = _spec()  # pick up: [GOTO x, PICKUP x]
    (_, obj), _ = spec["subgoals"]
    ep = GridEpisode(spec, {**SETTINGS, "grid": replace(GRID, subgoals="model")})
    ep.feed(f"PICKUP {obj}")  # the GOTO left out: walked to anyway
    assert ep.decomposition == "ok" and ep.session.subgoals == (("PICKUP", obj),)
    _play(ep, lambda e: move_line(oracle_move(e.turn()), "compact"))
    s = ep.score()
    assert s.success and s.goal_fraction == 1.0
    assert s.metrics["goal_conditions"] == [[f"the agent holds the {obj}", True]]
    assert s.metrics["shortest"] == GridEpisode(spec, SETTINGS).session.shortest  # the task's reference length


def test_each_model_answer_is_judged_against_the_oracles_answer_for_the_same_turn():
    from pipeline.kinds.grid.cotd import cotd_answer

    ep = GridEpisode(_spec(), SETTINGS)
    ep.feed("next 1,1")  # a bare move: the oracle's answer starts with the selection analysis
    _play(ep, lambda e: cotd_answer(e.turn(), oracle_move(e.turn()), "compact", parts=e.parts))
    s = ep.score()
    wrong = s.metrics["first_wrong"]
    assert wrong["right"] == len(s.plan) - 1 and sum(wrong.values()) == len(s.plan) and len(wrong) == 2
    ref = GridEpisode(_spec(), SETTINGS)
    _play(ref, lambda e: e.reference_answer("planner", random.Random(0)).output)
    assert "first_wrong" not in ref.score().metrics  # the reference rows are not judged
