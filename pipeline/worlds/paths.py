"""Shortest paths on a board: what the oracle follows and what every CoT-D distance claim is checked against.

Distances are breadth-first over the cells the agent may move onto (:meth:`Board.passable`),
from a set of goal cells: the passable cells next to the target when the agent has seen it,
else the frontier (passable cells next to an unexplored one), as frontier exploration does.
Unexplored cells are never walked through: a path is one the agent knows to be there.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from pipeline.worlds.board import CLASS0, FREE, UNEXPLORED, Board, Cell, passable_name

UNREACHABLE = -1


def approach_cells(board: Board, targets: list[Cell]) -> set[Cell]:
    """Passable cells next to (4-neighbour) any target cell: where the agent stands to face and use it."""
    out = set()
    for t in targets:
        for _, n in board.neighbours(t):
            if board.passable(n):
                out.add(n)
    return out


def passable_mask(board: Board) -> np.ndarray:
    """(rows, cols) bool: :meth:`Board.passable` for every cell at once."""
    codes = [FREE] + [CLASS0 + i for i, name in enumerate(board.classes) if passable_name(name)]
    return np.isin(board.cells, np.array(codes, dtype=np.int16))


def frontier_cells(board: Board) -> set[Cell]:
    """Passable cells with an unexplored 4-neighbour: where exploring goes next."""
    unexplored = board.cells == UNEXPLORED
    near = np.zeros_like(unexplored)
    near[1:] |= unexplored[:-1]
    near[:-1] |= unexplored[1:]
    near[:, 1:] |= unexplored[:, :-1]
    near[:, :-1] |= unexplored[:, 1:]
    rows, cols = np.nonzero(near & passable_mask(board))
    return {(int(r) + 1, int(c) + 1) for r, c in zip(rows, cols, strict=False)}


def distance_map(board: Board, goals: set[Cell]) -> np.ndarray:
    """(rows, cols) int32: steps from each cell to the nearest goal over passable cells; UNREACHABLE where none."""
    rows, cols = board.size
    free = passable_mask(board).tolist()  # plain lists: the breadth-first loop indexes them cell by cell
    dist = [[UNREACHABLE] * cols for _ in range(rows)]
    queue: deque[tuple[int, int]] = deque()
    for x, y in goals:
        if 1 <= x <= rows and 1 <= y <= cols and free[x - 1][y - 1]:
            dist[x - 1][y - 1] = 0
            queue.append((x - 1, y - 1))
    while queue:
        r, c = queue.popleft()
        d = dist[r][c] + 1
        for rr, cc in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)):
            if 0 <= rr < rows and 0 <= cc < cols and free[rr][cc] and dist[rr][cc] == UNREACHABLE:
                dist[rr][cc] = d
                queue.append((rr, cc))
    return np.array(dist, dtype=np.int32).reshape(rows, cols)


def distance(dist: np.ndarray, cell: Cell) -> int | None:
    """A cell's distance in a distance map; None off the board or unreachable."""
    x, y = cell
    if not (1 <= x <= dist.shape[0] and 1 <= y <= dist.shape[1]):
        return None
    d = int(dist[x - 1, y - 1])
    return None if d == UNREACHABLE else d
