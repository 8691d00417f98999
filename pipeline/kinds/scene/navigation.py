"""Global path planning on the occupancy grid (OrionNav §IV-C1: "a cost-aware A* search ... on a grid").

The grid is the agent's own map: FREE cells are nodes, 4-neighbours edges of cost 1 (a MiniGrid
move), UNKNOWN and OCCUPIED cells are not walked through (the safe choice: an unknown cell may be a
wall). A* is networkx's ``astar_path`` with the Manhattan distance to the nearest goal as heuristic
(admissible on a 4-connected unit grid); several goals (every cell next to an object, every free cell
of a room) are one search through a virtual goal node joined to each goal at cost 0. The paper's
obstacle inflation is for a robot's body; a MiniGrid agent fills one cell, so there is none.
"""

from __future__ import annotations

import numpy as np

from pipeline.kinds.scene.mapping import FREE

Cell = tuple[int, int]  # MiniGrid's (col, row)
_GOAL = "goal"  # the virtual node every goal joins
_STEPS = ((1, 0), (-1, 0), (0, 1), (0, -1))


def free_graph(occ: np.ndarray, start: Cell | None = None):
    """The networkx graph of an occupancy grid's FREE cells, 4-connected; ``start`` is a node even when the map
    says otherwise (the agent stands there)."""
    import networkx as nx

    occ = np.asarray(occ)
    if occ.ndim != 2:
        raise ValueError(f"an occupancy grid is a 2-D [row, col] array, got shape {occ.shape}")
    free = occ == FREE
    if start is not None and _inside(occ, start):
        free = free.copy()
        free[start[1], start[0]] = True
    g = nx.Graph()
    rows, cols = np.nonzero(free)
    g.add_nodes_from((int(c), int(r)) for r, c in zip(rows, cols, strict=False))
    # Edges to the right and down neighbours cover every pair once.
    right = free[:, :-1] & free[:, 1:]
    r, c = np.nonzero(right)
    g.add_edges_from(((int(cc), int(rr)), (int(cc) + 1, int(rr))) for rr, cc in zip(r, c, strict=False))
    down = free[:-1, :] & free[1:, :]
    r, c = np.nonzero(down)
    g.add_edges_from(((int(cc), int(rr)), (int(cc), int(rr) + 1)) for rr, cc in zip(r, c, strict=False))
    return g


def _inside(occ: np.ndarray, cell: Cell) -> bool:
    return 0 <= cell[0] < occ.shape[1] and 0 <= cell[1] < occ.shape[0]


def astar(occ: np.ndarray, start: Cell, goals: set[Cell]) -> list[Cell] | None:
    """The shortest 4-connected path over FREE cells from ``start`` to any of ``goals`` (both ends included), or
    None when no goal can be reached. Goals that are not FREE are dropped; ``start`` in ``goals`` gives ``[start]``."""
    import networkx as nx

    start = (int(start[0]), int(start[1]))
    goals = {(int(c), int(r)) for c, r in goals}
    if start in goals:
        return [start]
    g = free_graph(occ, start)
    targets = [c for c in goals if c in g]
    if not targets or start not in g:
        return None
    for c in targets:
        g.add_edge(c, _GOAL, weight=0)

    def heuristic(u, _v) -> float:
        if u == _GOAL:
            return 0
        return min(abs(u[0] - c) + abs(u[1] - r) for c, r in targets)

    try:
        path = nx.astar_path(g, start, _GOAL, heuristic=heuristic, weight=lambda u, v, d: d.get("weight", 1))
    except nx.NetworkXNoPath:
        return None
    return path[:-1]


def approach_cells(occ: np.ndarray, cells) -> set[Cell]:
    """FREE cells 4-adjacent to an object's cells (where the agent stands to reach it), the cells themselves not."""
    occ = np.asarray(occ)
    own = {(int(c), int(r)) for c, r in cells}
    out = set()
    for c, r in own:
        for dc, dr in _STEPS:
            n = (c + dc, r + dr)
            if n not in own and _inside(occ, n) and occ[n[1], n[0]] == FREE:
                out.add(n)
    return out
