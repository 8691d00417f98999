"""Moves as MiniGrid actions, checked by stepping a real MiniGrid env; the legality of a move on a board."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.worlds.board import CLASS0, FREE, MOVES, OBSTACLE, UNEXPLORED, Board, to_board, to_grid
from pipeline.worlds.moves import actions_to, face, heading, illegal_reason

pytest.importorskip("minigrid")


def _env(agent_dir: int, size: int = 7):
    from minigrid.envs import EmptyEnv

    env = EmptyEnv(size=size, agent_start_pos=(3, 3), agent_start_dir=agent_dir)
    env.reset(seed=0)
    return env


@pytest.mark.parametrize("agent_dir", range(4))
@pytest.mark.parametrize("move", list(MOVES))
def test_every_heading_and_direction_reaches_the_neighbour(agent_dir, move):
    env = _env(agent_dir)
    frm = to_board(env.agent_pos)
    to = (frm[0] + MOVES[move][0], frm[1] + MOVES[move][1])
    actions = actions_to(env.agent_dir, frm, to)
    for a in actions:
        env.step(a)
    assert to_board(env.agent_pos) == to
    assert env.agent_dir == heading(frm, to)
    # the fewest turns: a half turn is two, a quarter one, none when already facing it
    assert len(actions) - 1 == {0: 0, 1: 1, 2: 2, 3: 1}[(heading(frm, to) - agent_dir) % 4]


def test_board_directions_are_minigrid_headings():
    # board "right" is +column (MiniGrid dir 0), "down" +row (dir 1), "left" dir 2, "up" dir 3
    assert [heading((4, 4), (4 + dx, 4 + dy)) for dx, dy in MOVES.values()] == [3, 1, 2, 0]
    assert to_grid((2, 5)) == (5, 2)  # the board starts inside the outer wall: [x, y] is row x, column y


def test_face_turns_only():
    from minigrid.core.actions import Actions

    assert face(0, (4, 4), (4, 5)) == []
    assert face(0, (4, 4), (3, 4)) == [Actions.left]
    assert face(0, (4, 4), (5, 4)) == [Actions.right]
    assert Actions.forward not in face(1, (4, 4), (3, 4))


def test_not_a_neighbour_raises():
    with pytest.raises(ValueError, match="not a 4-neighbour"):
        actions_to(0, (4, 4), (5, 5))
    with pytest.raises(ValueError, match="not a 4-neighbour"):
        face(0, (4, 4), (4, 4))


def test_closed_door_is_toggled_then_passed():
    from minigrid.core.world_object import Door

    env = _env(2)  # facing left, then a door below the agent
    env.grid.set(3, 4, Door("red", is_open=False))
    frm = to_board(env.agent_pos)
    to = to_board((3, 4))
    assert to == (frm[0] + 1, frm[1])
    for a in actions_to(env.agent_dir, frm, to, closed_door=True):
        env.step(a)
    assert to_board(env.agent_pos) == to and env.grid.get(3, 4).is_open
    # without the toggle a closed door stops the agent
    env = _env(1)
    env.grid.set(3, 4, Door("red", is_open=False))
    for a in actions_to(env.agent_dir, frm, to, closed_door=False):
        env.step(a)
    assert to_board(env.agent_pos) == frm


def test_locked_door_is_not_passed_by_a_toggle():
    from minigrid.core.world_object import Door

    env = _env(1)
    env.grid.set(3, 4, Door("red", is_open=False, is_locked=True))
    frm = to_board(env.agent_pos)
    for a in actions_to(env.agent_dir, frm, to_board((3, 4)), closed_door=True):
        env.step(a)
    assert to_board(env.agent_pos) == frm


def test_illegal_reasons():
    cells = np.full((4, 4), FREE, dtype=np.int16)
    cells[0, 1] = OBSTACLE
    cells[1, 0] = UNEXPLORED
    cells[2, 1] = CLASS0  # a table
    cells[1, 2] = CLASS0 + 1  # a closed door: passable
    cells[3, 3] = CLASS0 + 2  # a locked door: not
    board = Board(cells, ("table", "red closed door", "blue locked door"))
    agent = (2, 2)
    assert illegal_reason(board, agent, (0, 2)) == "off the board"
    assert illegal_reason(board, agent, (4, 4)) == "not a neighbour"
    assert illegal_reason(board, agent, (2, 2)) == "not a neighbour"
    assert illegal_reason(board, agent, (1, 2)) == "occupied by obstacle"
    assert illegal_reason(board, agent, (2, 1)) == "unexplored"
    assert illegal_reason(board, agent, (3, 2)) == "occupied by table"
    assert illegal_reason(board, agent, (2, 3)) is None
    assert illegal_reason(board, (4, 3), (4, 4)) == "occupied by blue locked door"
    assert illegal_reason(board, (1, 1), (1, 0)) == "off the board"
