"""The query scenarios on the shared procedural houses: an episode spec from a seed.

OrionNav's Table I/II scenarios (§V-B) and its two §V-C settings:

- ``A`` short-range object retrieval: an object class with an instance in the agent's start room within
  :data:`SCAN_REACH` cells of the start (the paper's "no occlusions": the first 360° scan can see it);
- ``B`` long-range object retrieval: a class found only in other rooms, a small object's where the house has
  one (furniture is seen from a doorway; a mug is found by searching the right room);
- ``C`` room navigation: "find a kitchen", a room type other than the start room's (corridors have no objects
  that tell them, so they are never asked for);
- ``prebuilt`` (§V-C, pre-built map): the agent starts with a map of the whole house made without the target, a
  small object of a class of its own in another room, which appears after mapping (``dynamic.hidden``, left out
  of ``house.objects``); half the time a door not needed to reach it is locked after mapping too
  (``dynamic.lock_door``), so the map is stale twice;
- ``scratch`` (§V-C, map built from scratch): the same kind of target, and the agent starts with no map.

The paper's letters A-D of Fig. 6 are its four office environments; ours are procedural houses, one a seed.

Houses come from :func:`pipeline.worlds.houses.generate_house` (``room_area`` :data:`ROOM_AREA`) with every
locked door unlocked (a quadruped opens no doors; closed ones the executor pushes open): every room is
reachable. The spec is the house spec plus ``query``, ``dynamic``, ``shortest`` (the moves to the nearest target
on the full map, the problem's reference length) and ``oracle_steps`` (the env steps of that path: its moves, a
turn per quarter turn along it and a toggle per closed door; the episode's step budget is a multiple of it).
A seed whose house cannot hold the scenario raises ValueError: the sampler draws another.
"""

from __future__ import annotations

import copy
import random
from collections import Counter

from pipeline.worlds.houses import MINIGRID_TYPES, Furnishing, full_objects, generate_house, reachable

SCENARIOS = ("A", "B", "C", "prebuilt", "scratch")
QUERIES = {"A": "object", "B": "object", "C": "room", "prebuilt": "object", "scratch": "object"}
SCAN_REACH = 3  # cells (Chebyshev) a 360° scan with MiniGrid's 7-cell view sees all round
UNASKED_ROOMS = ("corridor",)
# Ours: rooms whose contents follow their type (a towel in a bathroom more often than not), as in the homes and
# offices a planner's commonsense is for; the grid kind's houses are looser (houses.FURNISHING).
FURNISHING = Furnishing(unlisted=0.02, object_base=0.02, native=0.2, duplicate=0.5, max_objects=2)
ROOM_AREA = 80  # interior cells per room (ours): 6-11 rooms at sides 25-32, bigger rooms than the grid kind's 60


def room_cells(box) -> list[tuple[int, int]]:
    """A room's interior cells, from its wall rectangle ``(c0, r0, c1, r1)``."""
    c0, r0, c1, r1 = box
    return [(c, r) for c in range(c0 + 1, c1) for r in range(r0 + 1, r1)]


def _in_room(box, cell) -> bool:
    c0, r0, c1, r1 = box
    return c0 < cell[0] < c1 and r0 < cell[1] < r1


def room_of(spec: dict, cell) -> int | None:
    """The index of the true room whose interior holds ``cell`` (None: a wall or a door)."""
    for room in spec["rooms"]:
        if _in_room(room["box"], cell):
            return int(room["id"])
    return None


def _objects(spec: dict) -> list[dict]:
    """The house's searchable objects: furniture and small objects (keys, balls and boxes are not asked for)."""
    return [o for o in full_objects(spec) if o["kind"] != "door" and o["type"] not in MINIGRID_TYPES]


def _neighbours(cell):
    c, r = cell
    return ((c + 1, r), (c - 1, r), (c, r + 1), (c, r - 1))


def _walk_graph(spec: dict):
    import networkx as nx

    reach = reachable(spec, locked="blocked")
    graph = nx.Graph()
    graph.add_nodes_from(reach)
    graph.add_edges_from((a, b) for a in reach for b in _neighbours(a) if b in reach)
    return graph


def shortest_path(spec: dict, goals: set[tuple[int, int]]) -> list[tuple[int, int]] | None:
    """A shortest walk from the agent's start to the nearest goal cell over the full grid (None: no goal reached)."""
    import networkx as nx

    graph = _walk_graph(spec)
    start = tuple(spec["agent"]["pos"])
    lengths, paths = nx.single_source_dijkstra(graph, start)
    found = [g for g in goals if g in lengths]
    return paths[min(found, key=lambda g: (lengths[g], g))] if found else None


def shortest(spec: dict, goals: set[tuple[int, int]]) -> int | None:
    """Moves from the agent's start to the nearest goal cell over the full grid's walkable cells (None: none)."""
    path = shortest_path(spec, goals)
    return None if path is None else len(path) - 1


HEADINGS = {(1, 0): 0, (0, 1): 1, (-1, 0): 2, (0, -1): 3}  # MiniGrid's agent_dir of a (dcol, drow) step


def path_steps(spec: dict, path: list[tuple[int, int]]) -> int:
    """The env steps of walking ``path`` from the agent's start heading: a move a cell, one turn per quarter turn
    (two for an about-turn) and a toggle per closed door on it."""
    heading = int(spec["agent"].get("dir", 0))
    closed = {tuple(d["pos"]) for d in spec["house"]["doors"] if d["state"] == "closed"}
    steps = 0
    for a, b in zip(path, path[1:], strict=False):
        want = HEADINGS[(b[0] - a[0], b[1] - a[1])]
        turn = (want - heading) % 4
        steps += {0: 0, 1: 1, 2: 2, 3: 1}[turn] + 1 + (tuple(b) in closed)
        heading = want
    return steps


def target_cells(spec: dict) -> list[tuple[int, int]]:
    """The cells of every instance of an object query's class (the hidden one of scenario prebuilt included); []
    for rooms."""
    query = spec["query"]
    if query["kind"] == "room":
        return []
    cells = [tuple(c) for o in _objects(spec) if o["class"] == query["target"] for c in o["cells"]]
    hidden = (spec.get("dynamic") or {}).get("hidden")
    if hidden:
        cells.append(tuple(hidden["pos"]))
    return cells


def target_goals(spec: dict) -> set[tuple[int, int]]:
    """Where the task is done: the cells next to any instance of the target class, or a target room's interior."""
    query = spec["query"]
    if query["kind"] == "room":
        return {cell for room in spec["rooms"] if room["type"] == query["target"] for cell in room_cells(room["box"])}
    cells = target_cells(spec)
    return {n for c in cells for n in _neighbours(c)} - set(cells)


def _unlock(spec: dict) -> dict:
    spec = copy.deepcopy(spec)
    for door in spec["house"]["doors"]:
        if door["state"] == "locked":
            door["state"] = "closed"
    return spec


def make_scene_episode(
    seed: int,
    size: int,
    scenario: str,
    vocabulary: dict | None = None,
    room_area: int = ROOM_AREA,
    furnishing: Furnishing = FURNISHING,
) -> dict:
    """An episode spec of ``scenario`` in the house of ``seed`` and ``size``; ValueError when it cannot hold one.
    ``room_area`` and ``furnishing``: the house generator's (the scene kind's houses by default)."""
    if scenario not in SCENARIOS:
        raise ValueError(f"scenario {scenario!r} unknown: expected one of {', '.join(SCENARIOS)}")
    spec = _unlock(generate_house(seed, size, "goto", vocabulary, room_area=room_area, furnishing=furnishing))
    rng = random.Random(f"scene:{seed}:{size}:{scenario}")
    start_room = room_of(spec, spec["agent"]["pos"])
    objects = _objects(spec)
    rooms_of, instances = {}, {}
    for o in objects:
        rooms_of.setdefault(o["class"], set()).add(o["room"])
        instances.setdefault(o["class"], []).append(o)
    dynamic = {"hidden": None, "lock_door": None}
    if scenario == "A":
        start = spec["agent"]["pos"]
        near = {
            o["class"]
            for o in objects
            if o["room"] == start_room
            and any(max(abs(c - start[0]), abs(r - start[1])) <= SCAN_REACH for c, r in o["cells"])
        }
        classes = sorted(near)
        if not classes:
            raise ValueError(f"house seed {seed}: no object of the start room is within the first scan (scenario A)")
        target = rng.choice(classes)
    elif scenario == "B":
        classes = sorted(c for c, rooms in rooms_of.items() if start_room not in rooms)
        small = [c for c in classes if instances[c][0]["kind"] == "object"]
        if not classes:
            raise ValueError(f"house seed {seed}: every object class is in the start room (scenario B)")
        target = rng.choice(small or classes)  # a small object where there is one: seen only from near
    elif scenario == "C":
        start_type = spec["rooms"][start_room]["type"] if start_room is not None else None
        types = sorted({r["type"] for r in spec["rooms"]} - {start_type, *UNASKED_ROOMS})
        if not types:
            raise ValueError(f"house seed {seed}: no room of another type than the start room's (scenario C)")
        target = rng.choice(types)
    else:
        counts = Counter(o["class"] for o in objects)
        small = [
            o
            for o in spec["house"]["objects"]
            if o.get("room") not in (None, start_room) and counts.get(o["type"], 0) == 1
        ]
        if not small:
            raise ValueError(
                f"house seed {seed}: no small object of a class of its own outside the start room ({scenario})"
            )
        hidden = rng.choice(sorted(small, key=lambda o: tuple(o["pos"])))
        target = hidden["type"]
        if scenario == "prebuilt":  # added after the mapping: out of the house the map is made of
            spec["house"]["objects"] = [o for o in spec["house"]["objects"] if o is not hidden]
            dynamic["hidden"] = {k: hidden[k] for k in ("type", "color", "pos", "room")}
    spec["query"] = {
        "scenario": scenario,
        "kind": QUERIES[scenario],
        "target": target,
        "instruction": f"find {'an' if target[0] in 'aeiou' else 'a'} {target}",
    }
    spec["dynamic"] = dynamic
    spec["instruction"] = spec["query"]["instruction"]
    spec["target_classes"] = [target] if QUERIES[scenario] == "object" else []
    goals = target_goals(spec)
    path = shortest_path(spec, goals)
    if path is None:
        raise ValueError(f"house seed {seed}: the target {target!r} cannot be reached (scenario {scenario})")
    if scenario == "prebuilt" and spec["house"]["doors"] and rng.random() < 0.5:
        for door in rng.sample(spec["house"]["doors"], len(spec["house"]["doors"])):
            trial = copy.deepcopy(spec)
            next(d for d in trial["house"]["doors"] if d["pos"] == door["pos"])["state"] = "locked"
            if shortest(trial, goals) is not None:  # the target stays reachable around it
                dynamic["lock_door"] = list(door["pos"])
                break
    spec["shortest"] = len(path) - 1
    spec["oracle_steps"] = path_steps(spec, path)
    return spec
