"""Frontier exploration's choices (OrionNav §IV-C3, after m-explore): frontiers, their scores, the blacklist.

A frontier is a group of UNKNOWN cells 4-adjacent to FREE cells ("unexplored grid cells that are
adjacent to explored cells"), grouped 8-connected (scipy.ndimage.label), with its centroid, the
Euclidean distance ``d`` from the agent to that centroid and its size ``n`` in cells.

The paper weighs a frontier ``α·d + n`` with α = 50 "to prioritize closer frontiers" and takes the
highest weight. As printed that favours FAR frontiers, the opposite of what the text says α does, so
the score is a rule (``SCORES``):

- ``intent`` (the default): ``n - α·d``, highest wins: the text's evident meaning (close first, size
  breaks near-ties);
- ``printed``: ``α·d + n``, highest wins, exactly as printed;
- ``mexplore``: m-explore's own cost ``3·d - n`` (its potential_scale 3, gain_scale 1), lowest wins.

A frontier the planner finds no path to is blacklisted (:class:`Blacklist`); when no frontier is left,
the paper's change to m-explore is a random goal in the explored free space (:func:`random_free_goal`)
instead of stopping.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass

import numpy as np

from pipeline.kinds.scene.mapping import FREE, UNKNOWN

Cell = tuple[int, int]  # MiniGrid's (col, row)
SCORES = ("intent", "printed", "mexplore")


@dataclass(frozen=True)
class Frontier:
    cells: frozenset[Cell]
    centroid: tuple[float, float]  # (col, row)
    distance: float  # Euclidean, agent cell -> centroid
    size: int  # cells in the group


def find_frontiers(occ: np.ndarray, agent: Cell) -> list[Frontier]:
    """Every frontier of an occupancy grid (``[row, col]``, codes UNKNOWN/FREE/OCCUPIED), nearest first."""
    from scipy import ndimage

    occ = np.asarray(occ)
    if occ.ndim != 2:
        raise ValueError(f"an occupancy grid is a 2-D [row, col] array, got shape {occ.shape}")
    free = occ == FREE
    near_free = np.zeros_like(free)
    near_free[1:, :] |= free[:-1, :]
    near_free[:-1, :] |= free[1:, :]
    near_free[:, 1:] |= free[:, :-1]
    near_free[:, :-1] |= free[:, 1:]
    edge = (occ == UNKNOWN) & near_free
    labels, count = ndimage.label(edge, structure=np.ones((3, 3), dtype=bool))
    ax, ay = float(agent[0]), float(agent[1])
    out = []
    for k in range(1, count + 1):
        rows, cols = np.nonzero(labels == k)
        centroid = (round(float(cols.mean()), 3), round(float(rows.mean()), 3))
        cells = frozenset((int(c), int(r)) for r, c in zip(rows, cols, strict=False))
        out.append(Frontier(cells, centroid, math.hypot(centroid[0] - ax, centroid[1] - ay), len(cells)))
    return sorted(out, key=lambda f: (f.distance, f.centroid[1], f.centroid[0]))


def score(frontier: Frontier, rule: str, alpha: float) -> float:
    """The frontier's score under a rule, oriented so that the HIGHEST always wins (mexplore's cost is negated)."""
    d, n = frontier.distance, frontier.size
    if rule == "intent":
        return n - alpha * d
    if rule == "printed":
        return alpha * d + n
    if rule == "mexplore":
        return -(3.0 * d - n)
    raise ValueError(f"frontier score rule {rule!r}: expected one of {', '.join(SCORES)}")


class Blacklist:
    """Cells of frontiers the planner found no path to; a frontier half or more of whose cells are here is skipped.

    Frontiers are recomputed from the map every time, so a blacklisted one comes back as a new object
    (often a little smaller or larger): matching by cells, not by identity, keeps it out."""

    def __init__(self) -> None:
        self.cells: set[Cell] = set()
        self.count = 0  # frontiers added

    def add(self, frontier: Frontier) -> None:
        self.cells.update(frontier.cells)
        self.count += 1

    def excludes(self, frontier: Frontier) -> bool:
        return 2 * len(frontier.cells & self.cells) >= len(frontier.cells)

    def __len__(self) -> int:
        return self.count


def choose(
    frontiers: list[Frontier], rule: str = "intent", alpha: float = 50.0, blacklist: Blacklist | None = None
) -> Frontier | None:
    """The frontier to go to next under a rule (ties: the nearest, then the first in reading order); None when
    every frontier is blacklisted or there is none."""
    if rule not in SCORES:
        raise ValueError(f"frontier score rule {rule!r}: expected one of {', '.join(SCORES)}")
    left = [f for f in frontiers if blacklist is None or not blacklist.excludes(f)]
    if not left:
        return None
    return max(left, key=lambda f: (score(f, rule, alpha), -f.distance, -f.centroid[1], -f.centroid[0]))


def random_free_goal(
    occ: np.ndarray, reachable: set[Cell] | None, rng: random.Random, exclude: set[Cell] | None = None
) -> Cell | None:
    """A random FREE cell of the explored map, among ``reachable`` cells when given, none of ``exclude`` (the
    agent's own cell); None when there is none. The paper's change to m-explore, which stops instead."""
    rows, cols = np.nonzero(np.asarray(occ) == FREE)
    cells = [(int(c), int(r)) for r, c in zip(rows, cols, strict=False)]
    cells = [c for c in cells if (reachable is None or c in reachable) and (not exclude or c not in exclude)]
    return rng.choice(cells) if cells else None
