"""The oracle and random-legal-move policies, on the agent's own board (what a model sees, never the full state).

The oracle (issue 15, solve): the shortest path to the cells from which the current subgoal can be
done once its target has been seen (:func:`paths.approach_cells`: next to it; for PUT, next to a
free cell next to it, where the carried object is dropped), frontier exploration
(:func:`paths.frontier_cells`) while it has not been seen or cannot yet be reached. It moves to the
neighbour nearest that goal set, ties broken in ``board.MOVES`` order; None when no goal is
reachable (the session reports that, it is never looped on).

:func:`candidates` is the same computation written out for the CoT-D's selection analysis
(every neighbour: direction, occupant, legality, distance, which goal set) and for its checker:
a pure function of the :class:`Turn`, so a record is checked against exactly what the oracle used.
"""

from __future__ import annotations

import numpy as np

from pipeline.kinds.grid.state import Turn
from pipeline.worlds.board import FREE, Board, Cell
from pipeline.worlds.moves import illegal_reason
from pipeline.worlds.paths import approach_cells, distance, distance_map, frontier_cells

DOOR_STATES = ("open", "closed", "locked")


def _door_key(name: str) -> str:
    """A door's class without its state ("red closed door" -> "red door"): a door stays the same object when opened."""
    words = name.split()
    if len(words) >= 2 and words[-1] == "door":
        return " ".join(w for w in words if w not in DOOR_STATES)
    return name


def same_object(name: str, target: str) -> bool:
    """Whether a board class is the subgoal's object: the same name, or the same door in any state."""
    return name == target or (target.endswith("door") and _door_key(name) == _door_key(target))


def target_cells(board: Board, target: str) -> list[Cell]:
    """Every board cell of the subgoal's object (a door in whatever state the board shows it)."""
    return [cell for name in board.classes if same_object(name, target) for cell in board.cells_of(name)]


def put_cells(board: Board, targets: list[Cell]) -> set[Cell]:
    """Passable cells with a free 4-neighbour that is 4-adjacent to a target cell: where the agent stands to drop
    what it carries next to the target (BabyAI's "next to" is 4-adjacency, and a drop lands on the cell ahead)."""
    targets_set = set(targets)
    drops = {
        n
        for t in targets
        for _, n in board.neighbours(t)
        if board.inside(n) and n not in targets_set and board.code(n) == FREE
    }
    return {n for d in drops for _, n in board.neighbours(d) if board.passable(n)}


def subgoal_cells(turn: Turn) -> set[Cell]:
    """Where the current subgoal can be done from, on the turn's board (empty while its object is unseen)."""
    targets = target_cells(turn.board, turn.target)
    if not targets:
        return set()
    return put_cells(turn.board, targets) if turn.subgoal[0] == "PUT" else approach_cells(turn.board, targets)


def _reachable(board: Board, agent: Cell, goals: set[Cell], dist: np.ndarray) -> bool:
    return agent in goals or any(distance(dist, n) is not None for _, n in board.neighbours(agent) if board.passable(n))


def plan(turn: Turn) -> tuple[str, set[Cell], np.ndarray]:
    """``(goal kind, goal cells, distance map)``: "target" when a cell the subgoal can be done from is known and
    reachable, else "frontier" (the nearest unexplored edge; its cells may be empty or unreachable too)."""
    goals = subgoal_cells(turn)
    if goals:
        dist = distance_map(turn.board, goals)
        if _reachable(turn.board, turn.agent, goals, dist):
            return "target", goals, dist
    goals = frontier_cells(turn.board)
    return "frontier", goals, distance_map(turn.board, goals)


def candidates(turn: Turn) -> list[dict]:
    """The four neighbours in ``board.MOVES`` order, as the selection analysis discusses them: ``move`` (up, down,
    left, right), ``cell`` [x, y], ``occupant`` (a class name, "obstacle", "unexplored", None for free floor,
    "off the board"), ``legal``, ``reason`` (why not, the session's failure reason), ``distance`` (moves from
    that cell to the goal set, None when illegal or unreachable) and ``goal`` ("target" or "frontier")."""
    kind, _, dist = plan(turn)
    out = []
    for move, cell in turn.board.neighbours(turn.agent):
        reason = illegal_reason(turn.board, turn.agent, cell)
        out.append(
            {
                "move": move,
                "cell": list(cell),
                "occupant": turn.board.name(cell) if turn.board.inside(cell) else "off the board",
                "legal": reason is None,
                "reason": reason,
                "distance": distance(dist, cell) if reason is None else None,
                "goal": kind,
            }
        )
    return out


def oracle_move(turn: Turn) -> Cell | None:
    """The legal neighbour nearest the goal set (first in MOVES order among the nearest); None when none reaches it."""
    best = None
    for c in candidates(turn):
        if c["distance"] is not None and (best is None or c["distance"] < best["distance"]):
            best = c
    return tuple(best["cell"]) if best else None


def random_legal_move(turn: Turn, rng) -> Cell | None:
    """A legal neighbour drawn uniformly (``rng``: random.Random or a numpy Generator); None when there is none."""
    legal = [
        cell for _, cell in turn.board.neighbours(turn.agent) if illegal_reason(turn.board, turn.agent, cell) is None
    ]
    if not legal:
        return None
    return legal[int(rng.integers(len(legal))) if hasattr(rng, "integers") else rng.randrange(len(legal))]
