"""Semantic object mapping (OrionNav §IV-A2): detections from egocentric views, DBSCAN instance association.

A MiniGrid view has no masks or depth: every visible cell holding an object is one detection
(the paper's projected mask centre), so a 2×2 table seen whole is four detections of class
``table``. :class:`ObjectMap` associates a frame's detections with the map's instances as the
paper does: DBSCAN (scikit-learn, ``min_samples=1``) over the map objects' and the frame
objects' positions of one class, with a radius by size class (the paper's 2 m / 0.5 m / 1 m,
one cell ≈ one metre); each cluster keeps ONE map instance, the lowest id, and a cluster
without one becomes a new instance with the next id of its class (``table-1``, ``table-2``).
Unlike the paper's map, ours also forgets: a cell seen again without its object is dropped, and
an instance left with no cells is removed (an object picked up or moved: scenario prebuilt).

:func:`occupancy` and :func:`door_mask` read the agent's
:class:`~pipeline.worlds.semantic_map.SemanticMap` into the scene kind's occupancy codes.
Cells are MiniGrid's ``(col, row)``; arrays are ``[row, col]``.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from pipeline.errors import ConfigError
from pipeline.worlds import vocabulary as vocab
from pipeline.worlds.board import OBSTACLE_NAME
from pipeline.worlds.houses import full_objects
from pipeline.worlds.semantic_map import name_of, view_positions

Cell = tuple[int, int]

UNKNOWN, FREE, OCCUPIED = -1, 0, 1  # occupancy codes (np.int8)
SIZE_CLASSES = ("large", "small", "other")
FLOOR_TYPES = (1, 3)  # MiniGrid's OBJECT_TO_IDX "empty" and "floor"
# The paper's radii (2 m large, 0.5 m small, 1 m other) in cells: scene.mapping.eps.
DEFAULT_EPS = {"large": 2.0, "small": 0.5, "other": 1.0}
_PASSABLE_DOORS = (" open door", " closed door")  # the executor toggles a closed door on its way
_DOOR_SUFFIXES = (*_PASSABLE_DOORS, " locked door")


def _is_door(cls: str) -> bool:
    return cls.endswith(_DOOR_SUFFIXES)


# ---- detections ----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Detection:
    """One object cell seen in one frame: its class (as :func:`~pipeline.worlds.semantic_map.class_name` names it)
    and MiniGrid cell."""

    cls: str
    cell: Cell


def _view_world(image: np.ndarray, agent_pos, agent_dir: int, view_size: int | None):
    """(image, world cols, world rows, visible) of an egocentric view, all indexed ``[view col, view row]``.

    The same transform as ``SemanticMap.update`` (:func:`~pipeline.worlds.semantic_map.view_positions`); visible
    means MiniGrid did not mark it 'unseen' (type index 0)."""
    image = np.asarray(image)
    view = int(view_size or image.shape[0])
    if image.ndim != 3 or image.shape[:2] != (view, view) or image.shape[2] != 3:
        raise ValueError(f"an observation image is (view, view, 3) with view {view}, got shape {image.shape}")
    if int(agent_dir) not in range(4):
        raise ValueError(f"agent_dir is MiniGrid's 0 right, 1 down, 2 left, 3 up; got {agent_dir!r}")
    cols, rows = view_positions(agent_pos, agent_dir, view)
    visible = (image[:, :, 0] != 0) & (cols >= 0) & (rows >= 0)
    return image, cols, rows, visible


def detections(image, agent_pos, agent_dir: int, view_size: int | None = None) -> list[Detection]:
    """Every visible object cell of a MiniGrid egocentric ``obs["image"]``, in view order.

    Objects are what :func:`~pipeline.worlds.semantic_map.class_name` names other than walls and
    doors (furniture, small objects, keys, balls, boxes); floor, walls and doors are not detections. The
    agent's own cell is skipped: MiniGrid draws what the agent carries there."""
    image, cols, rows, visible = _view_world(image, agent_pos, agent_dir, view_size)
    view = image.shape[0]
    visible[view // 2, view - 1] = False
    out = []
    names: dict[tuple[int, int, int], str | None] = {}
    for vx, vy in zip(*np.nonzero(visible), strict=False):
        code = tuple(int(v) for v in image[vx, vy])
        if code not in names:
            names[code] = name_of(code)
        cls = names[code]
        if cls is None or cls == OBSTACLE_NAME or _is_door(cls):
            continue
        out.append(Detection(cls, (int(cols[vx, vy]), int(rows[vx, vy]))))
    return out


def view_cells(
    image, agent_pos, agent_dir: int, view_size: int | None = None, size: tuple[int, int] | None = None
) -> set[Cell]:
    """The cells a frame saw (what :meth:`ObjectMap.observe` takes as ``seen``), the agent's own cell included
    (nothing stands where the agent stands). ``size`` (width, height) drops MiniGrid's off-grid padding."""
    _, cols, rows, visible = _view_world(image, agent_pos, agent_dir, view_size)
    if size is not None:
        visible &= (cols < int(size[0])) & (rows < int(size[1]))
    cells = {(int(c), int(r)) for c, r in zip(cols[visible], rows[visible], strict=False)}
    cells.add((int(agent_pos[0]), int(agent_pos[1])))
    return cells


def free_view_cells(image, agent_pos, agent_dir: int, view_size: int | None = None) -> set[Cell]:
    """The empty floor cells a frame saw (where a noisy detector can report an object that is not there), the agent's
    own cell left out."""
    image, cols, rows, visible = _view_world(image, agent_pos, agent_dir, view_size)
    view = image.shape[0]
    visible[view // 2, view - 1] = False
    free = visible & np.isin(image[:, :, 0], FLOOR_TYPES)
    return {(int(c), int(r)) for c, r in zip(cols[free], rows[free], strict=False)}


def size_class(cls: str) -> str:
    """``large`` for furniture, ``small`` for small objects, ``other`` for the rest (keys, balls, boxes and
    names outside the vocabulary): which DBSCAN radius associates the class's detections."""
    if cls in vocab.FURNITURE:
        return "large"
    if cls in vocab.SMALL_OBJECTS:
        return "small"
    return "other"


# ---- instances -------------------------------------------------------------------------------------------
@dataclass
class Instance:
    """One object of the map: ``id`` ``<class>-<n>``, its cells, and the steps it was first and last seen."""

    id: str
    cls: str
    cells: set[Cell] = field(default_factory=set)
    first_seen: int = 0
    last_seen: int = 0

    @property
    def location(self) -> tuple[float, float]:
        """The mean of its cells, ``(col, row)``."""
        if not self.cells:
            raise ValueError(f"instance {self.id} has no cells: it has no location")
        arr = np.array(sorted(self.cells), dtype=float)
        return float(arr[:, 0].mean()), float(arr[:, 1].mean())

    @property
    def number(self) -> int:
        return int(self.id.rsplit("-", 1)[1])


def resolve_eps(eps: dict | None) -> dict[str, float]:
    """The radius of each size class: the paper's defaults, overridden by ``eps`` (scene.mapping.eps)."""
    out = dict(DEFAULT_EPS)
    if eps is None:
        return out
    if not isinstance(eps, Mapping):
        raise ConfigError([f"scene.mapping.eps: expected a mapping of {', '.join(SIZE_CLASSES)} to radii, got {eps!r}"])
    problems = []
    for key, value in dict(eps).items():
        if key not in SIZE_CLASSES:
            problems.append(f"scene.mapping.eps.{key}: unknown size class, expected one of {', '.join(SIZE_CLASSES)}")
        elif isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
            problems.append(f"scene.mapping.eps.{key}: expected a positive radius in cells, got {value!r}")
        else:
            out[key] = float(value)
    if problems:
        raise ConfigError(problems)
    return out


class ObjectMap:
    """The semantic object map: instances of each class, associated frame by frame with DBSCAN."""

    def __init__(self, eps: dict | None = None, *, shortcut: bool = True, forget_after: int = 1):
        self.eps = resolve_eps(eps)
        # A cell is dropped once this many frames in a row saw it without an object of its class: 1 trusts every
        # frame (exact perception); more rides out a noisy detector's misses (scene.mapping.forget_after).
        if int(forget_after) < 1:
            raise ValueError(f"forget_after={forget_after!r}: expected a whole number of frames >= 1")
        self.forget_after = int(forget_after)
        self._misses: dict[tuple[str, Cell], int] = defaultdict(int)
        # A frame that only re-sees cells the class's instances hold cannot change the clustering (no two
        # instances of a class are within eps: every DBSCAN pass merges them), so DBSCAN is skipped for it.
        # Exact, and most frames of a walk are such frames; shortcut=False always clusters (the tests compare).
        self.shortcut = bool(shortcut)
        self._instances: dict[str, Instance] = {}
        self._next: dict[str, int] = defaultdict(lambda: 1)  # per class; ids are never reused

    # ---- reading -------------------------------------------------------------------------------------
    def instances(self) -> list[Instance]:
        """Every instance in id order (class, then number: ``table-2`` before ``table-10``)."""
        return sorted(self._instances.values(), key=lambda i: (i.cls, i.number))

    def get(self, id: str) -> Instance | None:
        return self._instances.get(id)

    def __len__(self) -> int:
        return len(self._instances)

    def __contains__(self, id: str) -> bool:
        return id in self._instances

    # ---- association ---------------------------------------------------------------------------------
    def _new_id(self, cls: str) -> str:
        n = self._next[cls]
        self._next[cls] = n + 1
        return f"{cls}-{n}"

    def observe(self, dets: list[Detection], seen: set[Cell] | None = None, step: int = 0) -> list[str]:
        """Associate one frame's detections with the map; returns the ids of the instances it created.

        Per class detected in the frame: DBSCAN over the class's map instances' cells and the frame's
        detection cells (radius by size class). A cluster with map instances keeps the lowest id, takes
        the others' cells and the cluster's detections; one without becomes a new instance. Then every cell
        in ``seen`` where the frame saw no object of the instance's class is dropped; an instance with no
        cell left is removed. Association runs first, so an object that moved within the radius keeps its id.
        """
        seen = set() if seen is None else {(int(c), int(r)) for c, r in seen}
        by_class: dict[str, set[Cell]] = defaultdict(set)
        for d in dets:
            by_class[d.cls].add((int(d.cell[0]), int(d.cell[1])))
        new_ids: list[str] = []
        for cls in sorted(by_class):
            new_ids += self._associate(cls, sorted(by_class[cls]), int(step))
        if seen:
            self._forget(seen, by_class)
        return new_ids

    def _associate(self, cls: str, det_cells: list[Cell], step: int) -> list[str]:
        """One class's detections of a frame associated with its map instances (DBSCAN); the new instances' ids."""
        from sklearn.cluster import DBSCAN

        members = [i for i in self._instances.values() if i.cls == cls]
        if self.shortcut:
            owners = {cell: inst for inst in members for cell in inst.cells}
            if all(cell in owners for cell in det_cells):
                for cell in det_cells:
                    owners[cell].last_seen = max(owners[cell].last_seen, step)
                return []
        points, owner = [], []  # owner: the instance a point belongs to, None for a detection
        for inst in members:
            for cell in sorted(inst.cells):
                points.append(cell)
                owner.append(inst)
        points += det_cells
        owner += [None] * len(det_cells)
        eps = self.eps[size_class(cls)]
        # kd_tree, not "auto": auto may pick brute force, whose OpenMP pool hangs a worker forked after it ran
        labels = DBSCAN(eps=eps, min_samples=1, algorithm="kd_tree").fit(np.asarray(points, dtype=float)).labels_
        clusters: dict[int, list[int]] = defaultdict(list)
        for k, label in enumerate(labels.tolist()):
            clusters[label].append(k)
        fresh = []  # clusters without a map instance: new instances, numbered in reading order
        for ks in clusters.values():
            insts = {owner[k].id: owner[k] for k in ks if owner[k] is not None}
            cells = {points[k] for k in ks if owner[k] is None}
            if insts:
                self._merge(list(insts.values()), cells, step)
            else:
                fresh.append(cells)
        new_ids = []
        for cells in sorted(fresh, key=lambda cs: min((r, c) for c, r in cs)):
            inst = Instance(self._new_id(cls), cls, set(cells), step, step)
            self._instances[inst.id] = inst
            new_ids.append(inst.id)
        return new_ids

    def _merge(self, insts: list[Instance], cells: set[Cell], step: int) -> None:
        """One cluster's map instances become the one with the lowest id ("only one map object is retained"), which
        takes the others' cells and the cluster's detections."""
        keep = min(insts, key=lambda i: i.number)
        for other in insts:
            if other is not keep:
                keep.cells |= other.cells
                keep.first_seen = min(keep.first_seen, other.first_seen)
                keep.last_seen = max(keep.last_seen, other.last_seen)
                del self._instances[other.id]
        if cells:
            keep.cells |= cells
            keep.last_seen = max(keep.last_seen, step)

    def _forget(self, seen: set[Cell], by_class: dict[str, set[Cell]]) -> None:
        """Drop every cell that ``forget_after`` frames in a row saw without an object of the instance's class (a
        detection of it resets the count); remove emptied instances."""
        for inst in list(self._instances.values()):
            here = by_class.get(inst.cls, ())
            gone = set()
            for c in inst.cells & seen:
                key = (inst.id, c)
                if c in here:
                    self._misses.pop(key, None)
                    continue
                self._misses[key] += 1
                if self._misses[key] >= self.forget_after:
                    gone.add(c)
            if gone:
                inst.cells -= gone
                for c in gone:
                    self._misses.pop((inst.id, c), None)
                if not inst.cells:
                    del self._instances[inst.id]

    # ---- serialisation -------------------------------------------------------------------------------
    def to_data(self) -> dict:
        return {
            "eps": dict(self.eps),
            "next": dict(sorted(self._next.items())),
            "instances": [
                {
                    "id": i.id,
                    "cls": i.cls,
                    "cells": [list(c) for c in sorted(i.cells)],
                    "first_seen": i.first_seen,
                    "last_seen": i.last_seen,
                }
                for i in self.instances()
            ],
        }

    @classmethod
    def from_data(cls, data: dict) -> ObjectMap:
        if not isinstance(data, dict) or "instances" not in data:
            raise ValueError(f"object map data: expected a dict with 'instances' (and 'eps', 'next'), got {data!r}")
        omap = cls(data.get("eps"))
        for k, item in enumerate(data["instances"]):
            try:
                inst = Instance(
                    str(item["id"]),
                    str(item["cls"]),
                    {(int(c), int(r)) for c, r in item["cells"]},
                    int(item.get("first_seen", 0)),
                    int(item.get("last_seen", 0)),
                )
                prefix, n = inst.id.rsplit("-", 1)
                int(n)
            except (KeyError, TypeError, ValueError) as e:
                raise ValueError(
                    f"object map data: instance {k} {item!r} needs id '<class>-<n>', cls and "
                    f"cells [[col, row], ...]: {e!r}"
                ) from e
            if prefix != inst.cls or not inst.cells or inst.id in omap._instances:
                raise ValueError(
                    f"object map data: instance {inst.id!r} must be '{inst.cls}-<n>', unique, with at least one cell"
                )
            omap._instances[inst.id] = inst
            omap._next[inst.cls] = max(omap._next[inst.cls], inst.number + 1)
        for name, n in dict(data.get("next", {})).items():
            omap._next[str(name)] = max(omap._next[str(name)], int(n))
        return omap


# ---- the occupancy grid ----------------------------------------------------------------------------------
def _cell_view(smap, array: np.ndarray) -> np.ndarray:
    """A map-pixel array at one pixel per cell (a cell's pixels all carry its content)."""
    s = int(smap.scale)
    return array[::s, ::s]


def occupancy(smap) -> np.ndarray:
    """The occupancy grid ``[row, col]`` (np.int8) of a SemanticMap: UNKNOWN where never seen; OCCUPIED for
    walls, furniture, objects and locked doors; FREE for floor and open or closed doors."""
    explored = _cell_view(smap, smap.explored)
    occ = np.full(explored.shape, UNKNOWN, dtype=np.int8)
    occ[explored] = FREE
    blocked = _cell_view(smap, smap.obstacle).copy()
    for k, name in enumerate(smap.classes):
        if not name.endswith(_PASSABLE_DOORS):
            blocked |= _cell_view(smap, smap.channels[k])
    occ[blocked & explored] = OCCUPIED
    return occ


def door_mask(smap) -> np.ndarray:
    """Door cells ``[row, col]`` (bool), whatever their state: the structure that separates rooms."""
    mask = np.zeros(_cell_view(smap, smap.explored).shape, dtype=bool)
    for k, name in enumerate(smap.classes):
        if _is_door(name):
            mask |= _cell_view(smap, smap.channels[k])
    return mask


# ---- the true map (full-state access: oracles, scoring and tests, never the model's input) ------------------
def true_object_map(spec: dict, eps: dict | None = None) -> ObjectMap:
    """The object map of the whole house as if every object were seen in one frame: each object's cells
    one frame's detections, associated like any frame (so ``eps`` can merge pieces as a real map would)."""
    omap = ObjectMap(eps)
    omap.observe(
        [
            Detection(o["class"], (int(c), int(r)))
            for o in full_objects(spec)
            if o["kind"] != "door"
            for c, r in o["cells"]
        ]
    )
    return omap


def true_occupancy(spec: dict) -> tuple[np.ndarray, np.ndarray]:
    """(occupancy, door mask) of the whole house from its spec, everything known: what :func:`occupancy` and
    :func:`door_mask` read from a fully explored SemanticMap, without building the env."""
    width, height = (int(v) for v in spec["size"])
    house = spec["house"]
    occ = np.zeros((height, width), dtype=np.int8)
    doors = np.zeros((height, width), dtype=bool)
    for c, r in house["walls"]:
        occ[r, c] = OCCUPIED
    for f in house["furniture"]:
        for c, r in f["cells"]:
            occ[r, c] = OCCUPIED
    for o in house["objects"]:
        occ[o["pos"][1], o["pos"][0]] = OCCUPIED
    for d in house["doors"]:
        c, r = d["pos"]
        doors[r, c] = True
        occ[r, c] = OCCUPIED if d["state"] == "locked" else FREE
    return occ, doors


# ---- association quality --------------------------------------------------------------------------------------
def association_scores(instances: list[Instance], spec: dict, known: set[Cell]) -> dict[str, float | None]:
    """How well the map's instances match the house's objects (full-state access: scoring only).

    An instance is right when one of its cells lies on a true object of its class; each true object justifies one
    instance, so a split object's second instance, a ghost and a confused class count against ``precision``
    (objects matched / instances). ``recall``: the objects matched among those with a cell in ``known`` (the
    cells the robot has seen). None where there is nothing to divide by."""
    from pipeline.worlds.houses import full_objects

    truth = [(o["class"], {tuple(c) for c in o["cells"]}) for o in full_objects(spec) if o["kind"] != "door"]
    matched: set[int] = set()
    for inst in instances:
        for i, (cls, cells) in enumerate(truth):
            if i not in matched and cls == inst.cls and inst.cells & cells:
                matched.add(i)
                break
    seen = {i for i, (_, cells) in enumerate(truth) if cells & known}
    return {
        "association_precision": round(len(matched) / len(instances), 4) if instances else None,
        "association_recall": round(len(matched & seen) / len(seen), 4) if seen else None,
    }
