"""A* on hand-made occupancy grids: shortest paths, none when walled off, many goals, approach cells."""

from itertools import pairwise

import networkx as nx
import numpy as np

from pipeline.kinds.scene.mapping import FREE, OCCUPIED, UNKNOWN
from pipeline.kinds.scene.navigation import approach_cells, astar, free_graph

CODES = {"?": UNKNOWN, ".": FREE, "#": OCCUPIED}


def grid(*rows: str) -> np.ndarray:
    return np.array([[CODES[ch] for ch in row] for row in rows], dtype=np.int8)


ROOM = grid(
    "#########",
    "#.......#",
    "#.#####.#",
    "#.#...#.#",
    "#...#...#",
    "#########",
)


def steps_ok(path):
    return all(abs(a[0] - b[0]) + abs(a[1] - b[1]) == 1 for a, b in pairwise(path))


def test_astar_is_a_shortest_4_connected_path_over_free_cells():
    path = astar(ROOM, (1, 1), {(5, 3)})
    assert path[0] == (1, 1) and path[-1] == (5, 3) and steps_ok(path)
    assert all(ROOM[r, c] == FREE for c, r in path)
    reference = nx.shortest_path_length(free_graph(ROOM), (1, 1), (5, 3))
    assert len(path) - 1 == reference == 8  # down the left side and round the wall stub: not through walls


def test_astar_none_when_walled_off_or_behind_unknown_cells():
    walled = grid(
        "#######",
        "#..#..#",
        "#..#..#",
        "#######",
    )
    assert astar(walled, (1, 1), {(5, 2)}) is None
    unknown = grid(
        "#######",
        "#..?..#",
        "#######",
    )
    assert astar(unknown, (1, 1), {(5, 1)}) is None  # an unknown cell may be a wall: not walked through
    assert astar(ROOM, (1, 1), {(2, 2)}) is None  # the only goal is a wall: dropped, nothing left


def test_astar_many_goals_reaches_the_nearest():
    goals = {(7, 4), (3, 3), (7, 1)}
    path = astar(ROOM, (1, 1), goals)
    lengths = {g: nx.shortest_path_length(free_graph(ROOM), (1, 1), g) for g in goals}
    assert path[-1] in goals and len(path) - 1 == min(lengths.values())
    assert path[-1] == (7, 1)  # 6 moves, against 7 to (3, 3)
    assert astar(ROOM, (1, 1), {(1, 1), (7, 4)}) == [(1, 1)]  # already there


def test_astar_from_a_cell_the_map_calls_occupied():
    occ = ROOM.copy()
    occ[1, 1] = OCCUPIED  # the agent's own cell, mis-mapped: it still starts there
    assert astar(occ, (1, 1), {(3, 1)}) == [(1, 1), (2, 1), (3, 1)]


def test_approach_cells_are_free_neighbours_of_the_object():
    table = {(3, 3), (4, 3)}
    occ = ROOM.copy()
    occ[3, 3] = occ[3, 4] = OCCUPIED
    # right of it (5, 3) and below its left cell (3, 4); (2, 3) is a wall, (4, 4) the wall stub, row 2 wall
    assert approach_cells(occ, table) == {(5, 3), (3, 4)}
    assert approach_cells(ROOM, {(1, 1)}) == {(2, 1), (1, 2)}
