"""Rooms from the map (OrionNav §IV-A3), two ways, and their score against the house's true rooms.

:func:`object_regions` is the paper's method: DBSCAN on the coordinates of the map's objects, one
region a cluster. It knows nothing of walls, so objects either side of a wall within ``eps`` share
a region. :func:`connectivity_regions` is the second option the issue asks for: the known free
floor split at the doors into 4-connected pieces, each object in the piece it stands by. Both are
scored by :func:`ari`, the adjusted Rand index (scikit-learn) between the regions the map's
objects fall in and the true rooms they stand in (1.0: the same partition).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

import numpy as np

from pipeline.kinds.scene.mapping import FREE, Cell, Instance

_STEPS = ((1, 0), (-1, 0), (0, 1), (0, -1))


@dataclass(frozen=True)
class Region:
    """A room candidate: its cells, the ids of the instances in it, and its centre ``(col, row)``."""

    cells: frozenset[Cell]
    members: tuple[str, ...]
    center: tuple[float, float]


def _mean(points) -> tuple[float, float]:
    arr = np.asarray(list(points), dtype=float).reshape(-1, 2)
    return float(arr[:, 0].mean()), float(arr[:, 1].mean())


def _ordered(regions: list[Region]) -> list[Region]:
    return sorted(regions, key=lambda g: (g.center[1], g.center[0], sorted(g.cells)))


def object_regions(instances: list[Instance], eps: float = 3.0, min_samples: int = 1) -> list[Region]:
    """DBSCAN (``eps`` cells, ``min_samples``) on the instances' locations: a region per cluster, its cells
    its members' cells, its centre the mean of their locations; ordered by centre (row, col). Instances
    DBSCAN calls noise (``min_samples`` > 1) are in no region (the scene graph puts them under the floor)."""
    from sklearn.cluster import DBSCAN

    if isinstance(eps, bool) or not isinstance(eps, (int, float)) or not eps > 0:
        raise ValueError(f"scene.rooms.eps: expected a positive radius in cells, got {eps!r}")
    if isinstance(min_samples, bool) or not isinstance(min_samples, int) or min_samples < 1:
        raise ValueError(f"scene.rooms.min_samples: expected an integer >= 1, got {min_samples!r}")
    instances = [i for i in instances if i.cells]
    if not instances:
        return []
    locations = [i.location for i in instances]
    # kd_tree, not "auto": auto may pick brute force, whose OpenMP pool hangs a worker forked after it ran
    labels = DBSCAN(eps=float(eps), min_samples=min_samples, algorithm="kd_tree").fit(np.asarray(locations)).labels_
    groups: dict[int, list[int]] = {}
    for k, label in enumerate(labels.tolist()):
        if label >= 0:
            groups.setdefault(label, []).append(k)
    regions = []
    for ks in groups.values():
        members = [instances[k] for k in ks]
        cells = frozenset(c for m in members for c in m.cells)
        regions.append(Region(cells, tuple(sorted(m.id for m in members)), _mean(locations[k] for k in ks)))
    return _ordered(regions)


def _component_of(inst: Instance, labels: np.ndarray, near_r: np.ndarray, near_c: np.ndarray) -> int | None:
    """The component (label) an instance goes to: the one its cells are most often 4-adjacent to (lowest label on a
    tie), else the component of the free cell nearest its cells (``near_r``, ``near_c``: every cell's nearest free
    cell); None when none of its cells is on the grid."""
    height, width = labels.shape
    adjacent = Counter()
    for c, r in inst.cells:
        for dc, dr in _STEPS:
            n_c, n_r = c + dc, r + dr
            if 0 <= n_c < width and 0 <= n_r < height and labels[n_r, n_c]:
                adjacent[int(labels[n_r, n_c])] += 1
    if adjacent:
        return min(adjacent, key=lambda k: (-adjacent[k], k))
    best = None
    for c, r in sorted(inst.cells):
        if not (0 <= c < width and 0 <= r < height):
            continue
        fr, fc = int(near_r[r, c]), int(near_c[r, c])
        d = (fr - r) ** 2 + (fc - c) ** 2
        if best is None or d < best[0]:
            best = (d, int(labels[fr, fc]))
    return None if best is None else best[1]


def connectivity_regions(
    occ: np.ndarray, doors: np.ndarray, instances: list[Instance], min_cells: int = 1
) -> list[Region]:
    """The 4-connected components (scipy.ndimage.label) of the known FREE cells with the door cells removed:
    a region each, its centre the mean of its cells, ordered by centre (row, col).

    Each instance goes to the component its cells are 4-adjacent to (the one with most adjacent cells; an
    object never touches a door, so one), else to the component of the free cell nearest its cells. Regions
    without members are kept (an empty room is still a room), except pieces smaller than ``min_cells``
    (slivers of a room seen through a doorway: scene.rooms.min_cells) that hold no instance."""
    from scipy import ndimage

    occ, doors = np.asarray(occ), np.asarray(doors, dtype=bool)
    if occ.ndim != 2 or doors.shape != occ.shape:
        raise ValueError(f"occupancy and door mask must be 2-D arrays of one shape, got {occ.shape} and {doors.shape}")
    if isinstance(min_cells, bool) or not isinstance(min_cells, int) or min_cells < 1:
        raise ValueError(f"scene.rooms.min_cells: expected an integer >= 1, got {min_cells!r}")
    free = (occ == FREE) & ~doors
    labels, count = ndimage.label(free)  # default structure: 4-connectivity
    members: dict[int, list[str]] = {k: [] for k in range(1, count + 1)}
    if count:
        # For the fallback: every cell's nearest free cell (Euclidean), from the distance transform.
        _, (near_r, near_c) = ndimage.distance_transform_edt(~free, return_indices=True)
    for inst in instances:
        if not inst.cells or not count:
            continue
        label = _component_of(inst, labels, near_r, near_c)
        if label is not None:
            members[label].append(inst.id)
    regions = []
    for k in range(1, count + 1):
        rows, cols = np.nonzero(labels == k)
        if len(rows) < min_cells and not members[k]:
            continue
        cells = frozenset((int(c), int(r)) for r, c in zip(rows, cols, strict=False))
        regions.append(Region(cells, tuple(sorted(members[k])), _mean(zip(cols, rows, strict=False))))
    return _ordered(regions)


# ---- the truth -----------------------------------------------------------------------------------------
def true_room(spec: dict, cell) -> int | None:
    """The index in ``spec["rooms"]`` of the room whose interior holds ``cell``; None on a wall or door."""
    c, r = int(cell[0]), int(cell[1])
    for k, room in enumerate(spec["rooms"]):
        c0, r0, c1, r1 = room["box"]
        if c0 < c < c1 and r0 < r < r1:
            return k
    return None


def instance_room(spec: dict, inst: Instance) -> int | None:
    """The true room most of an instance's cells are in (lowest index on a tie); None if none is."""
    rooms = Counter(k for k in (true_room(spec, c) for c in inst.cells) if k is not None)
    if not rooms:
        return None
    return min(rooms, key=lambda k: (-rooms[k], k))


def ari(regions: list[Region], instances: list[Instance], spec: dict) -> float | None:
    """The adjusted Rand index over the instances between the region each is in and its true room.

    An instance in no region counts as a region of its own; instances in no true room are left out. None
    when no instance can be scored."""
    from sklearn.metrics import adjusted_rand_score

    where = {m: k for k, region in enumerate(regions) for m in region.members}
    predicted, truth = [], []
    for inst in instances:
        room = instance_room(spec, inst) if inst.cells else None
        if room is None:
            continue
        predicted.append(where.get(inst.id, -1 - len(predicted)))  # unassigned: a singleton of its own
        truth.append(room)
    if not truth:
        return None
    return float(adjusted_rand_score(truth, predicted))
