"""Breadth-first distances on the known map: passable cells only, never through unexplored ones; the frontier."""

from __future__ import annotations

import numpy as np

from pipeline.worlds.board import Board
from pipeline.worlds.paths import approach_cells, distance, distance_map, frontier_cells, passable_mask

# '#' obstacle, '.' free, '?' unexplored, 'A' a mug, 'B' a closed door (passable), 'C' a locked door (not)
ROWS = ["#######", "#..#..#", "#.A#.?#", "#..B..#", "#..C..#", "#######"]
CODES = {"#": 1, ".": 0, "?": -1, "A": 2, "B": 3, "C": 4}
BOARD = Board(
    np.array([[CODES[c] for c in row] for row in ROWS], dtype=np.int16), ("mug", "red closed door", "blue locked door")
)


def test_distances_go_through_a_closed_door_not_a_locked_one_nor_the_unexplored():
    goals = approach_cells(BOARD, BOARD.cells_of("mug"))
    assert goals == {(2, 3), (4, 3), (3, 2)}
    dist = distance_map(BOARD, goals)
    assert distance(dist, (3, 2)) == 0 and distance(dist, (2, 2)) == 1
    assert distance(dist, (4, 4)) == 1  # the closed door, next to a goal
    assert distance(dist, (4, 5)) == 2 and distance(dist, (2, 5)) == 4  # around the wall, through the door
    assert distance(dist, (5, 4)) is None  # the locked door
    assert distance(dist, (3, 6)) is None and distance(dist, (0, 0)) is None  # unexplored, off the board


def test_the_frontier_is_the_passable_cells_next_to_the_unexplored():
    assert frontier_cells(BOARD) == {(2, 6), (3, 5), (4, 6)}
    mask = passable_mask(BOARD)
    assert all(mask[x - 1, y - 1] == BOARD.passable((x, y)) for x in range(1, 7) for y in range(1, 8))
