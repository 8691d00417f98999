"""Shortest paths on a board: what the oracle follows and what every CoT-D distance claim is checked against.

Distances are breadth-first over the cells the agent may move onto (:meth:`Board.passable`),
from a set of goal cells: the passable cells next to the target when the agent has seen it,
else the frontier (passable cells next to an unexplored one), as frontier exploration does.
Unexplored cells are never walked through: a path is one the agent knows to be there.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from pipeline.kinds.grid.board import UNEXPLORED, Board, Cell

UNREACHABLE = -1


def approach_cells(board: Board, targets: list[Cell]) -> set[Cell]:
    """Passable cells next to (4-neighbour) any target cell: where the agent stands to face and use it."""
    out = set()
    for t in targets:
        for _, n in board.neighbours(t):
            if board.passable(n):
                out.add(n)
    return out


def frontier_cells(board: Board) -> set[Cell]:
    """Passable cells with an unexplored 4-neighbour: where exploring goes next."""
    out = set()
    unexplored = board.cells == UNEXPLORED
    for r, c in zip(*np.nonzero(unexplored)):
        for _, n in board.neighbours((int(r) + 1, int(c) + 1)):
            if board.passable(n):
                out.add(n)
    return out


def distance_map(board: Board, goals: set[Cell]) -> np.ndarray:
    """(rows, cols) int32: steps from each cell to the nearest goal over passable cells; UNREACHABLE where none."""
    rows, cols = board.size
    dist = np.full((rows, cols), UNREACHABLE, dtype=np.int32)
    queue: deque[Cell] = deque()
    for g in goals:
        if board.passable(g):
            dist[g[0] - 1, g[1] - 1] = 0
            queue.append(g)
    while queue:
        cell = queue.popleft()
        d = dist[cell[0] - 1, cell[1] - 1] + 1
        for _, n in board.neighbours(cell):
            if board.passable(n) and dist[n[0] - 1, n[1] - 1] == UNREACHABLE:
                dist[n[0] - 1, n[1] - 1] = d
                queue.append(n)
    return dist


def distance(dist: np.ndarray, cell: Cell) -> int | None:
    """A cell's distance in a distance map; None off the board or unreachable."""
    x, y = cell
    if not (1 <= x <= dist.shape[0] and 1 <= y <= dist.shape[1]):
        return None
    d = int(dist[x - 1, y - 1])
    return None if d == UNREACHABLE else d
