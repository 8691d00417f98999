"""The oracle and random policies on hand-made boards (the session's episodes are in test_session.py)."""

from __future__ import annotations

import random

import numpy as np

from pipeline.kinds.grid.oracle import (
    candidates,
    oracle_move,
    plan,
    put_cells,
    random_legal_move,
    same_object,
    target_cells,
)
from pipeline.kinds.grid.state import Turn
from pipeline.worlds.board import decode


def _turn(rows: list[str], classes: str, agent, subgoal=("GOTO", "mug")) -> Turn:
    return Turn(board=decode([classes, *rows]), agent=agent, subgoal=subgoal)


ROOM = ["#######", "#.....#", "#.###.#", "#...#A#", "#######"]


def test_shortest_path_to_a_seen_target():
    turn = _turn(ROOM, "mug", (4, 2))  # the mug at [4, 6]; its only approach cell is [3, 6]
    kind, goals, _ = plan(turn)
    assert kind == "target" and goals == {(3, 6)}
    path = [turn.agent]
    for _ in range(20):
        nxt = oracle_move(turn)
        if turn.agent in goals:
            break
        path.append(nxt)
        turn = Turn(board=turn.board, agent=nxt, subgoal=turn.subgoal)
    # up the left column, along the top row, down the right: 7 moves, never through the walls
    assert path == [(4, 2), (3, 2), (2, 2), (2, 3), (2, 4), (2, 5), (2, 6), (3, 6)]


def test_ties_follow_moves_order():
    rows = ["#####", "#...#", "#...#", "#...#", "#####"]
    turn = _turn(rows, "mug", (3, 3))  # no mug anywhere, no unexplored cell: nothing to go to
    assert oracle_move(turn) is None
    rows = ["##?##", "#...#", "?...?", "#...#", "##?##"]  # unexplored in all four directions, 1 move each
    assert oracle_move(_turn(rows, "mug", (3, 3))) == (2, 3)  # "up" first


def test_frontier_when_target_unseen_and_when_unreachable():
    rows = ["######", "#...?#", "#.#A##", "######"]
    turn = _turn(rows, "mug", (2, 2))
    kind, goals, _ = plan(turn)
    assert kind == "target" and goals == {(2, 4)}
    # the same mug walled off: explore instead
    rows = ["######", "#..#?#", "#.##A#", "######"]
    turn = _turn(rows, "mug", (2, 2))
    kind, goals, _ = plan(turn)
    assert kind == "frontier"
    assert oracle_move(turn) is None  # the frontier [2, 5] is not reachable either: reported, not looped on
    rows = ["######", "#...?#", "#.####", "######"]
    turn = _turn(rows, "mug", (3, 2))
    assert plan(turn)[0] == "frontier" and oracle_move(turn) == (2, 2)


def test_candidates_describe_every_neighbour():
    rows = ["#####", "#.A.#", "#.B?#", "#...#", "#####"]
    turn = _turn(rows, "mug|red closed door", (3, 2))
    cands = candidates(turn)
    assert [c["move"] for c in cands] == ["up", "down", "left", "right"]
    by = {c["move"]: c for c in cands}
    assert by["up"] == {
        "move": "up",
        "cell": [2, 2],
        "occupant": None,
        "legal": True,
        "reason": None,
        "distance": 0,
        "goal": "target",
    }
    assert by["left"]["occupant"] == "obstacle" and not by["left"]["legal"] and by["left"]["distance"] is None
    assert by["right"]["occupant"] == "red closed door" and by["right"]["legal"]  # a closed door is passable
    assert by["right"]["distance"] == 0  # the door [3, 3] is itself next to the mug [2, 3]
    assert by["down"]["distance"] == 2
    assert oracle_move(turn) == (2, 2)  # up and right tie at 0: up comes first


def test_candidates_off_the_board_and_unexplored():
    rows = ["?.", ".."]
    turn = _turn(rows, "mug", (1, 2))
    by = {c["move"]: c for c in candidates(turn)}
    assert by["up"]["occupant"] == "off the board" and by["up"]["reason"] == "off the board"
    assert by["left"]["occupant"] == "unexplored" and by["left"]["reason"] == "unexplored"
    assert by["down"]["legal"] and by["down"]["goal"] == "frontier" and by["down"]["distance"] == 1


def test_door_targets_match_in_any_state():
    assert same_object("red open door", "red locked door") and same_object("red closed door", "red door")
    assert not same_object("blue open door", "red door") and not same_object("red ball", "red door")
    board = decode(["red open door|red ball", "#A#", ".B."])
    assert target_cells(board, "red locked door") == [(1, 2)]
    assert target_cells(board, "red ball") == [(2, 2)]


def test_put_goes_where_a_free_cell_next_to_the_target_is_ahead():
    rows = ["#####", "#...#", "#.A.#", "#...#", "#####"]
    board = decode(["box", *rows])
    # drop cells: the four free neighbours of the box; stand next to one of them: the diagonal corners
    assert put_cells(board, [(3, 3)]) == {(2, 2), (2, 4), (4, 2), (4, 4)}
    turn = Turn(board=board, agent=(4, 2), subgoal=("PUT", "box"))
    assert plan(turn)[0] == "target" and (4, 2) in plan(turn)[1]
    # a box in a corner with its only free neighbour walled in: nowhere to drop next to it
    rows = ["#####", "#A#.#", "###.#", "#...#", "#####"]
    turn = Turn(board=decode(["box", *rows]), agent=(4, 2), subgoal=("PUT", "box"))
    assert plan(turn)[0] == "frontier" and oracle_move(turn) is None


def test_random_legal_move_is_uniform_over_legal_neighbours():
    rows = ["#####", "#...#", "#.#.#", "#...#", "#####"]
    turn = _turn(rows, "mug", (2, 3))  # up: wall, down: wall; left and right legal
    seen = {random_legal_move(turn, random.Random(i)) for i in range(40)}
    assert seen == {(2, 2), (2, 4)}
    rng = np.random.default_rng(0)
    draws = [random_legal_move(turn, rng) for _ in range(400)]
    assert 150 < draws.count((2, 2)) < 250
    assert random_legal_move(_turn(["###", "#.#", "###"], "mug", (2, 2)), random.Random(0)) is None
