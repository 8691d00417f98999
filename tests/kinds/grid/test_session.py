"""The running grid episode on hand-made layouts and on procedural houses: moves, failures, ends, subgoals."""

from __future__ import annotations

from collections import Counter

import pytest

pytest.importorskip("minigrid")

from pipeline.errors import ConfigError
from pipeline.kinds.grid.oracle import oracle_move
from pipeline.kinds.grid.session import GridSession, run_oracle
from pipeline.kinds.groups import group_config
from pipeline.worlds.board import UNEXPLORED, to_board, to_grid
from pipeline.worlds.semantic_map import object_name

# Legend of the hand-made layouts: '#' wall, '.' floor, '@' the agent, letters the objects below.
THINGS = {
    "b": ("ball", "red", None),
    "x": ("box", "blue", None),
    "k": ("key", "yellow", None),
    "c": ("door", "green", "closed"),
    "l": ("door", "yellow", "locked"),
    "o": ("door", "purple", "open"),
    "T": ("table", "yellow", None),
}


def config(**over):
    """conf/grid with ``over``: the filter's keys (keep, map) and the rules' (max_steps, ...) by their own names."""
    place = {"keep": "board.keep", "map": "board.map", "max_steps": "rules.max_steps"}
    place |= {"max_failures": "rules.max_failures", "history": "rules.history"}
    return group_config("grid", {place.get(k, k): v for k, v in over.items()})


def layout(rows: list[str], subgoals, agent_dir: int = 0) -> dict:
    """An episode spec (world.make_env's house data) drawn as text; positions are MiniGrid's (column, row)."""
    house = {"walls": [], "doors": [], "furniture": [], "objects": []}
    table: list[list[int]] = []
    agent = None
    for r, row in enumerate(rows):
        for c, ch in enumerate(row):
            if ch == "#":
                house["walls"].append([c, r])
            elif ch == "@":
                agent = [c, r]
            elif ch in THINGS:
                type_, color, state = THINGS[ch]
                if type_ == "door":
                    house["doors"].append({"pos": [c, r], "color": color, "state": state})
                elif type_ == "table":
                    table.append([c, r])
                else:
                    house["objects"].append({"type": type_, "color": color, "pos": [c, r]})
    if table:
        house["furniture"].append({"type": "table", "color": "yellow", "cells": table})
    return {
        "source": "house",
        "seed": 0,
        "size": [len(rows[0]), len(rows)],
        "house": house,
        "instruction": "test",
        "subgoals": [list(s) for s in subgoals],
        "agent": {"pos": agent, "dir": agent_dir},
    }


def play_oracle(s: GridSession) -> None:
    while (turn := s.turn()) is not None:
        move = oracle_move(turn)
        assert move is not None, "the oracle found no path"
        assert s.move(move) is None


CORRIDOR = ["#########", "#@..c..b#", "#########"]


def test_closed_door_is_toggled_and_passed():
    s = GridSession(layout(CORRIDOR, [["GOTO", "red ball"]]), config())
    door = to_board((4, 1))
    for cell in [(1, 2), (1, 3), door]:  # board cells: the house inside its outer wall
        assert s.move(cell) is None
    assert s.agent == door and s.grid_env.grid.get(4, 1).is_open
    play_oracle(s)
    assert s.success and s.failures == 0 and s.trajectory[-1] == to_board((6, 1))


def test_locked_door_is_a_failure():
    rows = ["#########", "#@..l..b#", "#.......#", "#########"]
    s = GridSession(layout(rows, [["GOTO", "red ball"]]), config(keep="all"))
    s.move((1, 2))
    s.move((1, 3))
    assert s.move((1, 4)) == "occupied by yellow locked door"
    assert s.agent == (1, 3) and s.failures == 1 and s.failure_reasons["occupied by yellow locked door"] == 1
    assert not s.grid_env.grid.get(4, 1).is_open
    s = GridSession(layout(rows, [["GOTO", "red ball"]]), config())  # keep="relevant": the door is no target
    s.move((1, 2))
    s.move((1, 3))
    assert s.move((1, 4)) == "occupied by obstacle" and s.agent == (1, 3)


ROOM = ["#######", "#.....#", "#..@.T#", "#b...T#", "#######"]


def test_illegal_moves_give_their_reason_and_count():
    s = GridSession(layout(ROOM, [["GOTO", "red ball"]]), config(look_around=False))
    start = s.agent  # [2, 3], facing right: the cell behind (left) is unseen
    assert start == (2, 3) and s.board().code((2, 2)) == UNEXPLORED
    actions = s.actions
    assert s.move((2, 2)) == "unexplored"
    assert s.move((2, 8)) == "off the board"
    assert s.move((3, 1)) == "not a neighbour"
    assert s.move(start) == "not a neighbour"
    assert s.move("[2, 4]") == "unparsable"
    assert s.fail("unparsable") == "unparsable"
    s.move((2, 4))
    assert s.move((2, 5)) == "occupied by obstacle"  # keep="relevant": the table is not the target
    assert dict(s.failure_reasons) == {
        "unexplored": 1,
        "off the board": 1,
        "not a neighbour": 2,
        "unparsable": 2,
        "occupied by obstacle": 1,
    }
    assert s.failures == 7 and s.steps == 8 and s.agent == (2, 4) and s.actions == actions + 1
    s = GridSession(layout(ROOM, [["GOTO", "red ball"]]), config(keep="all", look_around=False))
    s.move((2, 4))
    assert s.move((2, 5)) == "occupied by table"
    assert s.move((2, 6)) == "off the board"  # the outer wall is the board's edge


def test_turns_and_look_around_build_the_map():
    s = GridSession(layout(ROOM, [["GOTO", "red ball"]]), config(look_around=False))
    assert s.board().code((2, 2)) == UNEXPLORED and s.actions == 0
    s.move((3, 3))  # a turn right then forward: the view now looks down
    assert s.actions == 2 and s.board().code((3, 2)) != UNEXPLORED
    s = GridSession(layout(ROOM, [["GOTO", "red ball"]]), config())
    assert s.actions == 4 and s.grid_env.agent_dir == 0  # a full circle in place
    assert (s.board().cells != UNEXPLORED).all()  # the small room is seen whole


def test_failures_end_the_episode():
    s = GridSession(layout(ROOM, [["GOTO", "red ball"]]), config(max_failures=3))
    for _ in range(3):
        assert s.turn() is not None
        s.move((9, 9))
    assert s.done and s.turn() is None and not s.success and s.failures == 3
    with pytest.raises(RuntimeError, match="over"):
        s.move((2, 4))


def test_steps_end_the_episode_and_history_keeps_the_last_moves():
    s = GridSession(layout(ROOM, [["GOTO", "red ball"]]), config(max_steps=7, history=3))
    cells = [(2, 4), (2, 3), (1, 3), (1, 4), (1, 5)]
    for cell in cells:
        assert s.move(cell) is None
    assert s.turn().history == tuple(cells[-3:]) and s.turn().step == 5
    s.move((9, 9))
    s.move((1, 4))
    assert s.done and s.turn() is None and s.steps == 7 and s.moves == 6 and s.failures == 1
    assert s.trajectory == [(2, 3), *cells, (1, 4)]


def test_pickup_then_put_next_to_the_target_with_the_envs_own_actions():
    rows = ["########", "#@.....#", "#......#", "#..b...#", "#.....x#", "########"]
    goals = [["GOTO", "red ball"], ["PICKUP", "red ball"], ["GOTO", "blue box"], ["PUT", "blue box"]]
    s = GridSession(layout(rows, goals), config())
    seen = []
    while (turn := s.turn()) is not None:
        seen.append(turn.subgoal)
        s.move(oracle_move(turn))
        if s.subgoals_done == 2:
            assert object_name(s.grid_env.carrying) == "red ball"
    assert s.success and s.subgoals_done == 4 and s.grid_env.carrying is None
    assert ("PUT", "blue box") in seen
    ball = next((c, r) for c in range(8) for r in range(6) if object_name(s.grid_env.grid.get(c, r)) == "red ball")
    assert abs(ball[0] - 6) + abs(ball[1] - 4) == 1  # BabyAI's "next to": 4-adjacent to the box


def test_open_a_locked_door_with_its_key():
    rows = ["#########", "#@.....k#", "####l####", "#.......#", "#########"]
    goals = [
        ["GOTO", "yellow key"],
        ["PICKUP", "yellow key"],
        ["GOTO", "yellow locked door"],
        ["OPEN", "yellow locked door"],
    ]
    s = GridSession(layout(rows, goals), config())
    subgoals = []
    while (turn := s.turn()) is not None:
        subgoals.append(turn.subgoal)
        s.move(oracle_move(turn))
    door = s.grid_env.grid.get(4, 2)
    assert s.success and door.is_open and not door.is_locked
    assert ("GOTO", "yellow locked door") in subgoals  # the board names the door as it is seen


def test_open_a_closed_door_is_one_toggle():
    rows = ["#######", "#@....#", "###c###", "#.....#", "#######"]
    s = GridSession(layout(rows, [["GOTO", "green closed door"], ["OPEN", "green closed door"]]), config())
    play_oracle(s)
    assert s.success and s.grid_env.grid.get(3, 2).is_open


def test_a_board_out_of_date_is_a_failure_not_a_crash():
    s = GridSession(layout(ROOM, [["GOTO", "red ball"]]), config())
    from minigrid.core.world_object import Ball

    s.grid_env.grid.set(*to_grid((2, 4)), Ball("green"))  # put there after the agent last looked
    assert s.move((2, 4)) == "blocked by green ball" and s.agent == (2, 3) and s.failures == 1


def test_full_map_setting_and_shortest():
    spec = layout(CORRIDOR, [["GOTO", "red ball"]])
    s = GridSession(spec, config(map="full", look_around=False))
    assert (s.board().cells != UNEXPLORED).all()
    assert s.shortest == 5  # [1, 1] -> [1, 6], the ball at [1, 7]
    play_oracle(s)
    assert s.moves == 5
    with pytest.raises(ConfigError, match="grid.board.map=.everything.: expected one of explored, full"):
        config(map="everything")
    with pytest.raises(ConfigError, match="grid.board.keep=.some."):
        config(keep="some")
    with pytest.raises(ValueError, match="subgoals"):
        GridSession({**spec, "subgoals": [["FLY", "red ball"]]}, config())


def test_unsolvable_layout_is_reported_and_ends_at_once():
    rows = ["#########", "#@..#.b.#", "#########"]
    spec = layout(rows, [["GOTO", "red ball"]])
    s = GridSession(spec, config())
    assert s.unsolvable and s.done and s.turn() is None and s.shortest is None
    out = run_oracle(spec, config())
    assert out["unsolvable"] and not out["success"] and out["steps"] == [] and out["moves"] == []


def test_run_oracle_records_every_turn():
    spec = layout(CORRIDOR, [["GOTO", "red ball"]])
    out = run_oracle(spec, config())
    assert out["success"] and not out["unsolvable"] and out["moves"] == [[1, 2], [1, 3], [1, 4], [1, 5], [1, 6]]
    assert [st["move"] for st in out["steps"]] == out["moves"]
    assert out["steps"][0]["turn"]["agent"] == [1, 1] and out["steps"][0]["turn"]["subgoal"] == ["GOTO", "red ball"]
    assert out["shortest"] == 5 and out["trajectory"][0] == [1, 1]


def _houses(size: int, seeds: range):
    from pipeline.worlds.houses import TASK_TYPES, generate_house

    for task_type in TASK_TYPES:
        for seed in seeds:
            try:
                yield generate_house(seed, size, task_type)
            except ValueError:  # a draw without a target for the task (a single room has no door to open)
                continue


@pytest.mark.parametrize("size", [8, 16])
def test_oracle_succeeds_on_every_solvable_house(size):
    specs = list(_houses(size, range(30 if size == 8 else 8)))  # size 8 holds no door: no open task
    assert len(specs) >= (80 if size == 8 else 30)
    for spec in specs:
        out = run_oracle(spec, config())
        assert out["success"], (spec["seed"], spec["subgoals"], out["subgoals_done"])
        assert not out["unsolvable"] and out["shortest"] <= len(out["moves"])


@pytest.mark.slow
def test_oracle_succeeds_on_thirty_houses_of_every_task_at_size_16():
    for spec in _houses(16, range(30)):
        assert run_oracle(spec, config())["success"], (spec["seed"], spec["subgoals"])


def test_walled_off_house_is_unsolvable():
    from pipeline.worlds.houses import generate_house

    spec = generate_house(3, 16, "goto", walled_off=True)
    s = GridSession(spec, config())
    assert s.unsolvable and s.turn() is None


def test_board_positions_match_the_env():
    spec = layout(ROOM, [["GOTO", "red ball"]])
    s = GridSession(spec, config())
    assert s.agent == to_board(spec["agent"]["pos"]) == (2, 3)  # MiniGrid (column 3, row 2), inside the walls
    assert s.board().name((2, 5)) == "obstacle" and s.board_full().name((2, 5)) == "table"
    assert s.board().size == (3, 5)  # the 7x5 grid less its outer wall


def test_toggle_a_box_gives_its_content_and_a_failed_pickup_is_counted():
    rows = ["#######", "#@.x..#", "#..b..#", "#######"]
    s = GridSession(layout(rows, [["GOTO", "blue box"], ["TOGGLE", "blue box"]]), config())
    play_oracle(s)
    assert s.success and s.grid_env.grid.get(3, 1) is None  # an empty box toggled is gone (MiniGrid's Box.toggle)
    goals = [["GOTO", "blue box"], ["PICKUP", "blue box"], ["GOTO", "red ball"], ["PICKUP", "red ball"]]
    s = GridSession(layout(rows, goals), config(max_steps=6))
    play_oracle(s)  # the hands are full: the ball cannot be picked up, the episode runs out of steps
    assert not s.success and s.subgoals_done == 3 and s.steps == 6
    assert s.interaction_failures["PICKUP red ball"] >= 1 and object_name(s.grid_env.carrying) == "blue box"


def test_oracle_succeeds_on_babyai_levels():
    from pipeline.worlds.babyai import LEVELS, generate_level

    done = Counter()
    for level in LEVELS:
        size = 19 if level in ("GoTo", "Open") else 8
        for seed in range(15):
            if done[level] == (2 if size == 19 else 4):
                break
            try:
                spec = generate_level(seed, size, level)
            except ValueError:  # an ambiguous level ("go to a red ball" with two of them): refused by its generator
                continue
            out = run_oracle(spec, config())
            assert out["success"], (level, seed, spec["subgoals"], out["subgoals_done"])
            done[level] += 1
    assert set(done) == set(LEVELS)


def test_a_door_opened_on_the_way_is_still_the_target():
    rows = ["#########", "#@..c...#", "#########"]
    s = GridSession(layout(rows, [["GOTO", "green closed door"], ["OPEN", "green closed door"]]), config())
    s.subgoals_done = 0
    s._complete = lambda: None  # walk through the door first, as exploring would, doing no subgoal
    for cell in [(1, 2), (1, 3), (1, 4), (1, 5), (1, 6)]:
        assert s.move(cell) is None
    assert s.grid_env.grid.get(4, 1).is_open
    del s._complete
    turn = s.turn()
    assert turn.subgoal == ("GOTO", "green open door") and turn.board.cells_of("green open door") == [(1, 4)]
    assert oracle_move(turn) == (1, 5)
    s.move((1, 5))
    assert s.success  # next to the door: GOTO done, and OPEN is done already (toggling would close it)
    assert s.grid_env.grid.get(4, 1).is_open
