"""A chessboard move as MiniGrid actions (R2C §3.1.3: "TurnLeft and MoveForward to move to the left adjacent grid").

A board cell is one MiniGrid cell, so a move to a 4-neighbour is: turn to face it the
fewest times (left, right, or two rights for a half turn), toggle a closed door that is in
the way, then step forward. MiniGrid's heading ``agent_dir`` is 0 = +column (the board's
"right"), 1 = +row ("down"), 2 = "left", 3 = "up"; ``Actions.left`` turns it by -1,
``Actions.right`` by +1. Board cells are ``[x, y]`` (x the row): only the differences of two
cells are used here, so no conversion to MiniGrid positions is needed.
"""

from __future__ import annotations

from pipeline.worlds.board import UNEXPLORED, Board, Cell

# A board step (dx rows, dy columns) -> the MiniGrid heading that faces it.
HEADING: dict[Cell, int] = {(0, 1): 0, (1, 0): 1, (0, -1): 2, (-1, 0): 3}


def _actions():
    from minigrid.core.actions import Actions  # lazily: the pipeline's other kinds never import minigrid

    return Actions


def heading(frm: Cell, to: Cell) -> int:
    """The MiniGrid heading from a cell to a 4-neighbour; ValueError for any other pair."""
    step = (to[0] - frm[0], to[1] - frm[1])
    if step not in HEADING:
        raise ValueError(f"board cell {list(to)} is not a 4-neighbour of {list(frm)}")
    return HEADING[step]


def turns(agent_dir: int, want: int) -> list:
    """The fewest turns from one heading to another: none, one left, one right, or two rights."""
    a = _actions()
    return {0: [], 1: [a.right], 2: [a.right, a.right], 3: [a.left]}[(want - agent_dir) % 4]


def face(agent_dir: int, frm: Cell, to: Cell) -> list:
    """The turns that face a 4-neighbour (for an interaction: pickup, toggle, drop act on the cell ahead)."""
    return turns(agent_dir, heading(frm, to))


def actions_to(agent_dir: int, frm: Cell, to: Cell, closed_door: bool = False) -> list:
    """The actions that move the agent from ``frm`` onto the 4-neighbour ``to``: face it, toggle it first when it is
    a closed (unlocked) door, then forward."""
    a = _actions()
    return [*face(agent_dir, frm, to), *([a.toggle] if closed_door else []), a.forward]


def illegal_reason(board: Board, agent: Cell, cell: Cell) -> str | None:
    """Why a move from ``agent`` to ``cell`` breaks the game's rules on this board (R2C: one of the four neighbours,
    on the board, not occupied), or None when it is legal. The reasons are the session's failure reasons."""
    if not board.inside(cell):
        return "off the board"
    if abs(cell[0] - agent[0]) + abs(cell[1] - agent[1]) != 1:
        return "not a neighbour"
    if board.code(cell) == UNEXPLORED:
        return "unexplored"
    if not board.passable(cell):
        return f"occupied by {board.name(cell)}"
    return None
