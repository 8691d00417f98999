"""The hierarchical scene graph (OrionNav §IV-A3): a networkx tree floor -> rooms -> objects.

Every node carries the paper's properties (Fig. 2): ``level`` (0 floor, 1 room, 2 object), ``label`` (the
room type or object class), ``id`` (``<label>-<n>``, n counted per label from 1), ``location`` ([col, row],
one decimal), ``parent`` (the parent's id, None for the floor) and ``children`` (ids, in order). Objects that
fall in no room region hang under the floor directly (level 2 under level 0), so a level only has to exceed
its parent's.

Serialised as JSON for the planner prompt in two styles: ``nested`` (the paper's Python-dict tree, children
nested inside their parent) and ``node_link`` (networkx's node_link_data, edges parent -> child). Reading
back (:meth:`SceneGraph.from_json`) validates the tree and names the node at fault. :meth:`SceneGraph.compact`
is the few-tokens-a-node text a tiny model trained from scratch reads (``kitchen-1@3,4: table-1@2,3
mug-1@2,2``).

Rooms keep their region order: the i-th of :meth:`SceneGraph.rooms` is the i-th region given to
:func:`build_graph` (what the executor uses to find a room's cells), and the order survives a JSON round trip.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Iterable, Sequence

import networkx as nx

FLOOR, ROOM, OBJECT = 0, 1, 2
LEVELS = (FLOOR, ROOM, OBJECT)
FLOOR_ID = "floor-1"
UNLABELLED = "room"  # the label of a room the labeller could not label (ids room-1, room-2, ...)
KEYS = ("id", "level", "label", "location", "parent", "children")
STYLES = ("nested", "node_link")
_ID = re.compile(r"^(?P<label>.+)-(?P<n>[1-9]\d*)$")


def _loc(xy: Sequence[float]) -> list[float]:
    return [round(float(xy[0]), 1), round(float(xy[1]), 1)]


def _mean(points: list[list[float]]) -> list[float]:
    if not points:
        return [0.0, 0.0]
    return _loc((sum(p[0] for p in points) / len(points), sum(p[1] for p in points) / len(points)))


class SceneGraph:
    """A validated floor -> rooms -> objects tree over a networkx DiGraph (edges parent -> child)."""

    def __init__(self, g: nx.DiGraph):
        _validate(g)
        self.g = g

    # ---- queries ---------------------------------------------------------------------------------------
    def node(self, node_id: str) -> dict:
        """The node's attributes (a copy); KeyError naming the id when it is not in the graph."""
        if node_id not in self.g:
            raise KeyError(f"no node {node_id!r} in the scene graph")
        return {k: (list(v) if isinstance(v, list) else v) for k, v in self.g.nodes[node_id].items()}

    def has(self, node_id: str, level: int | None = None) -> bool:
        return node_id in self.g and (level is None or self.g.nodes[node_id]["level"] == level)

    def rooms(self) -> list[str]:
        """Room ids in region order."""
        return [c for c in self.g.nodes[FLOOR_ID]["children"] if self.g.nodes[c]["level"] == ROOM]

    def objects(self, room: str | None = None) -> list[str]:
        """Object ids: of one room (or of the floor itself, ``room=FLOOR_ID``), or all of them in tree order."""
        if room is not None:
            return [c for c in self.node(room)["children"] if self.g.nodes[c]["level"] == OBJECT]
        out = []
        for c in self.g.nodes[FLOOR_ID]["children"]:
            if self.g.nodes[c]["level"] == OBJECT:
                out.append(c)
            else:
                out.extend(self.objects(c))
        return out

    def room_of(self, obj_id: str) -> str | None:
        """The room an object is in; None for an object under the floor (in no room)."""
        parent = self.node(obj_id)["parent"]
        return None if parent == FLOOR_ID else parent

    def label(self, node_id: str) -> str:
        return self.node(node_id)["label"]

    def location(self, node_id: str) -> tuple[float, float]:
        x, y = self.node(node_id)["location"]
        return (x, y)

    def find(self, cls: str) -> list[str]:
        """The ids of the objects of class ``cls`` (tree order)."""
        return [o for o in self.objects() if self.g.nodes[o]["label"] == cls]

    def rooms_labelled(self, label: str) -> list[str]:
        return [r for r in self.rooms() if self.g.nodes[r]["label"] == label]

    def region_index(self, room_id: str) -> int:
        """The index of the room's region in the list build_graph was given."""
        rooms = self.rooms()
        if room_id not in rooms:
            raise KeyError(f"{room_id!r} is not a room of the scene graph (rooms: {', '.join(rooms) or 'none'})")
        return rooms.index(room_id)

    def object_map(self) -> SceneGraph:
        """The Object-Map-Search baseline's flat graph: the same objects, all under the floor, no rooms."""
        objects = [(o, self.g.nodes[o]["label"], self.g.nodes[o]["location"]) for o in self.objects()]
        return _assemble([], [(o, label, loc, None) for o, label, loc in objects])

    # ---- text ------------------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        """The paper's nested dict: each node with its properties, its children nested in ``children``."""

        def nest(n: str) -> dict:
            d = self.node(n)
            d["children"] = [nest(c) for c in d["children"]]
            return {k: d[k] for k in KEYS}

        return nest(FLOOR_ID)

    def to_json(self, style: str = "nested", indent: int | None = None) -> str:
        if style == "nested":
            return json.dumps(self.to_dict(), indent=indent)
        if style == "node_link":
            return json.dumps(nx.node_link_data(self.g, edges="edges"), indent=indent)
        raise ValueError(f"scene graph JSON style {style!r} unknown: expected one of {STYLES}")

    @classmethod
    def from_json(cls, text: str) -> SceneGraph:
        """Read either style back, validating it (ValueError naming the node and what is wrong)."""
        try:
            data = json.loads(text)
        except json.JSONDecodeError as e:
            raise ValueError(f"scene graph JSON unreadable: {e}") from e
        return cls.from_data(data)

    @classmethod
    def from_data(cls, data: dict) -> SceneGraph:
        if isinstance(data, dict) and "nodes" in data and ("edges" in data or "links" in data):
            return cls(_from_node_link(data))
        if isinstance(data, dict) and "level" in data:
            return cls(_from_nested(data))
        raise ValueError(
            "scene graph JSON is neither a nested tree (a root with 'level') nor node_link data ('nodes' and 'edges')"
        )

    def compact(self, object_locations: bool = True) -> str:
        """One line per room, ``kitchen-1@3,4: table-1@2,3 mug-1@2,2``; objects in no room on a ``floor-1:`` line
        after them; ``empty`` for a graph with nothing. Locations rounded to whole cells; ``object_locations``
        False gives the rooms' only (``kitchen-1@3,4: table-1 mug-1``: a whole house's map in a tiny model's
        context)."""

        def at(n: str) -> str:
            x, y = self.g.nodes[n]["location"]
            return f"{n}@{math.floor(x + 0.5)},{math.floor(y + 0.5)}"  # halves up (round() would go to even)

        def obj(n: str) -> str:
            return at(n) if object_locations else n

        lines = [f"{at(r)}: {' '.join(obj(o) for o in self.objects(r))}".rstrip() for r in self.rooms()]
        loose = self.objects(FLOOR_ID)
        if loose:
            lines.append(f"{FLOOR_ID}: {' '.join(obj(o) for o in loose)}")
        return "\n".join(lines) if lines else "empty"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, SceneGraph) and self.to_dict() == other.to_dict()

    def __repr__(self) -> str:
        return f"SceneGraph({len(self.rooms())} rooms, {len(self.objects())} objects)"


# ---- building -------------------------------------------------------------------------------------------
def _assemble(
    rooms: list[tuple[str, str, list[float]]], objects: list[tuple[str, str, list[float], str | None]]
) -> SceneGraph:
    """rooms: (id, label, location); objects: (id, label, location, room id or None)."""
    g = nx.DiGraph()
    room_locs = [loc for _, _, loc in rooms]
    loose_locs = [loc for _, _, loc, r in objects if r is None]
    g.add_node(
        FLOOR_ID,
        id=FLOOR_ID,
        level=FLOOR,
        label="floor",
        location=_mean(room_locs + loose_locs),
        parent=None,
        children=[],
    )
    for rid, label, loc in rooms:
        g.add_node(rid, id=rid, level=ROOM, label=label, location=_loc(loc), parent=FLOOR_ID, children=[])
        g.add_edge(FLOOR_ID, rid)
        g.nodes[FLOOR_ID]["children"].append(rid)
    for oid, label, loc, room in objects:
        parent = FLOOR_ID if room is None else room
        g.add_node(oid, id=oid, level=OBJECT, label=label, location=_loc(loc), parent=parent, children=[])
        g.add_edge(parent, oid)
        g.nodes[parent]["children"].append(oid)
    return SceneGraph(g)


def build_graph(rooms: Iterable[tuple[str | None, object]], instances: Iterable[object]) -> SceneGraph:
    """The scene graph of labelled regions and object instances.

    ``rooms``: (label, region) pairs in region order; a region has ``.members`` (instance ids) and ``.center``
    ((col, row)); a None or empty label is the unlabelled ``room``. Room ids are numbered per label in that
    order (``kitchen-1``, ``office-1``, ``kitchen-2``). ``instances``: objects with ``.id``, ``.cls`` and
    ``.location``; each goes under the first region listing it, under the floor when none does. A region member
    that is no given instance, or an instance id that does not read ``<cls>-<n>``, is a ValueError.
    """
    instances = list(instances)
    by_id = {}
    for inst in instances:
        m = _ID.match(str(inst.id))
        if not m or m["label"] != inst.cls or inst.id in by_id:
            raise ValueError(f"instance id {inst.id!r} must read '<class>-<n>' with class {inst.cls!r}, once each")
        by_id[inst.id] = inst
    counts: dict[str, int] = {}
    room_rows, room_of = [], {}
    for label, region in rooms:
        label = label or UNLABELLED
        counts[label] = counts.get(label, 0) + 1
        rid = f"{label}-{counts[label]}"
        if rid in by_id:
            raise ValueError(f"room id {rid!r} clashes with an object instance id")
        room_rows.append((rid, label, list(region.center)))
        for member in region.members:
            if member not in by_id:
                raise ValueError(f"region {rid} lists member {member!r}, which is not among the instances given")
            room_of.setdefault(member, rid)
    objects = [(i.id, i.cls, list(i.location), room_of.get(i.id)) for i in instances]
    objects.sort(key=lambda o: _id_key(o[0]))
    return _assemble(room_rows, objects)


def _id_key(node_id: str) -> tuple[str, int]:
    m = _ID.match(node_id)
    return (m["label"], int(m["n"])) if m else (node_id, 0)


# ---- reading back and validating ------------------------------------------------------------------------
def _check_node(d: object, where: str) -> None:
    if not isinstance(d, dict):
        raise ValueError(f"scene graph {where}: a node must be a JSON object, got {type(d).__name__}")  # noqa: TRY004 (the documented error is ValueError)
    name = d.get("id", where)
    missing = [k for k in KEYS if k not in d]
    if missing:
        raise ValueError(f"scene graph node {name!r}: missing key(s) {missing} (each node needs {list(KEYS)})")
    if not isinstance(d["id"], str) or not _ID.match(d["id"]):
        raise ValueError(f"scene graph node {name!r}: id must read '<label>-<n>' (n from 1)")
    if d["level"] not in LEVELS or isinstance(d["level"], bool):
        raise ValueError(f"scene graph node {name!r}: level {d['level']!r} must be one of {LEVELS}")
    if not isinstance(d["label"], str) or _ID.match(d["id"])["label"] != d["label"]:
        raise ValueError(f"scene graph node {name!r}: label {d['label']!r} does not match its id")
    loc = d["location"]
    if (
        not isinstance(loc, list)
        or len(loc) != 2
        or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in loc)
    ):
        raise ValueError(f"scene graph node {name!r}: location must be [col, row] numbers, got {loc!r}")
    if d["parent"] is not None and not isinstance(d["parent"], str):
        raise ValueError(f"scene graph node {name!r}: parent must be an id or null, got {d['parent']!r}")


def _add(g: nx.DiGraph, d: dict, children: list[str]) -> None:
    if d["id"] in g and "level" in g.nodes[d["id"]]:
        raise ValueError(f"scene graph node {d['id']!r}: duplicate id")
    g.add_node(
        d["id"],
        id=d["id"],
        level=d["level"],
        label=d["label"],
        location=_loc(d["location"]),
        parent=d["parent"],
        children=children,
    )


def _from_nested(root: dict) -> nx.DiGraph:
    g = nx.DiGraph()
    stack = [(root, None, "root")]
    while stack:
        d, parent, where = stack.pop()
        _check_node(d, where)
        if not isinstance(d["children"], list):
            raise ValueError(f"scene graph node {d['id']!r}: children must be a list of nodes")  # noqa: TRY004 (the documented error is ValueError)
        if d["parent"] != parent:
            raise ValueError(
                f"scene graph node {d['id']!r}: child/parent mismatch: it says parent {d['parent']!r} "
                f"but is nested under {parent!r}"
            )
        kids = [c.get("id") if isinstance(c, dict) else None for c in d["children"]]
        _add(g, d, [k for k in kids if isinstance(k, str)])
        if parent is not None:
            g.add_edge(parent, d["id"])
        for i, c in reversed(list(enumerate(d["children"]))):
            stack.append((c, d["id"], f"child {i} of {d['id']!r}"))
    return g


def _from_node_link(data: dict) -> nx.DiGraph:
    nodes, edges = data.get("nodes"), data.get("edges", data.get("links"))
    if not isinstance(nodes, list) or not isinstance(edges, list):
        raise ValueError("scene graph node_link data: 'nodes' and 'edges' must be lists")  # noqa: TRY004 (the documented error is ValueError)
    g = nx.DiGraph()
    for i, d in enumerate(nodes):
        _check_node(d, f"node {i}")
        if not isinstance(d["children"], list) or not all(isinstance(c, str) for c in d["children"]):
            raise ValueError(f"scene graph node {d['id']!r}: children must be a list of ids")
        _add(g, d, list(d["children"]))
    for e in edges:
        if not isinstance(e, dict) or e.get("source") not in g or e.get("target") not in g:
            raise ValueError(f"scene graph edge {e!r}: source and target must be node ids")
        g.add_edge(e["source"], e["target"])
    for n in g:
        kids = list(g.successors(n))
        if sorted(kids) != sorted(g.nodes[n]["children"]):
            raise ValueError(
                f"scene graph node {n!r}: child/parent mismatch: children {g.nodes[n]['children']} "
                f"but edges to {sorted(kids)}"
            )
    return g


def _validate(g: nx.DiGraph) -> None:
    """The tree's rules, each a ValueError naming the node."""
    if FLOOR_ID not in g:
        raise ValueError(f"scene graph has no floor node {FLOOR_ID!r}")
    if not nx.is_arborescence(g):
        roots = [n for n in g if g.in_degree(n) == 0]
        many = [n for n in g if g.in_degree(n) > 1]
        where = f"node {many[0]!r} has {g.in_degree(many[0])} parents" if many else f"roots {sorted(roots)}"
        raise ValueError(f"scene graph is not a tree rooted at {FLOOR_ID!r}: {where}")
    for n in g:
        a = g.nodes[n]
        missing = [k for k in KEYS if k not in a]
        if missing:
            raise ValueError(f"scene graph node {n!r}: missing key(s) {missing}")
        preds = list(g.predecessors(n))
        parent = preds[0] if preds else None
        if n == FLOOR_ID:
            if a["level"] != FLOOR or parent is not None:
                raise ValueError(f"scene graph node {n!r}: the floor must be the root at level {FLOOR}")
        elif a["level"] == FLOOR:
            raise ValueError(f"scene graph node {n!r}: level out of order: only {FLOOR_ID!r} is at level {FLOOR}")
        if a["parent"] != parent:
            raise ValueError(
                f"scene graph node {n!r}: child/parent mismatch: parent {a['parent']!r}, edge from {parent!r}"
            )
        if list(dict.fromkeys(a["children"])) != a["children"] or sorted(a["children"]) != sorted(g.successors(n)):
            raise ValueError(f"scene graph node {n!r}: child/parent mismatch: children {a['children']}")
        if parent is not None:
            plevel = g.nodes[parent]["level"]
            if a["level"] <= plevel or (a["level"] == ROOM and plevel != FLOOR):
                raise ValueError(
                    f"scene graph node {n!r}: level out of order: level {a['level']} under {parent!r} at level {plevel}"
                )
