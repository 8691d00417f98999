"""The four query scenarios of OrionNav §V on the shared procedural houses: an episode spec from a seed.

- ``A`` short-range object retrieval: an object class with an instance in the agent's start room;
- ``B`` long-range object retrieval: a class found only in other rooms;
- ``C`` room navigation: "find a kitchen", a room type other than the start room's (corridors have no objects
  that tell them, so they are never asked for);
- ``D`` dynamic (§V-C): the agent starts with a map of the whole house made without the target, a small
  object of a class of its own in another room, which appears after mapping (``dynamic.hidden``, left out of
  ``house.objects``); half the time a door not needed to reach it is locked after mapping too
  (``dynamic.lock_door``), so the map is stale twice.

Houses come from :func:`pipeline.worlds.houses.generate_house` with every locked door unlocked (a quadruped
opens no doors; closed ones the executor pushes open): every room is reachable. The spec is the
house spec plus ``query``, ``dynamic`` and ``shortest`` (the path length to the nearest target on the full map,
the problem's reference length). A seed whose house cannot hold the scenario raises ValueError: the sampler draws
another.
"""

from __future__ import annotations

import copy
import random
from collections import Counter

from pipeline.worlds.houses import MINIGRID_TYPES, full_objects, generate_house, reachable

SCENARIOS = ("A", "B", "C", "D")
QUERIES = {"A": "object", "B": "object", "C": "room", "D": "object"}
UNASKED_ROOMS = ("corridor",)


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


def shortest(spec: dict, goals: set[tuple[int, int]]) -> int | None:
    """Moves from the agent's start to the nearest goal cell over the full grid's walkable cells (None: none)."""
    import networkx as nx

    reach = reachable(spec, locked="blocked")
    graph = nx.Graph()
    graph.add_nodes_from(reach)
    graph.add_edges_from((a, b) for a in reach for b in _neighbours(a) if b in reach)
    start = tuple(spec["agent"]["pos"])
    lengths = nx.single_source_shortest_path_length(graph, start)
    found = [lengths[g] for g in goals if g in lengths]
    return min(found) if found else None


def target_cells(spec: dict) -> list[tuple[int, int]]:
    """The cells of every instance of an object query's class (the hidden one of scenario D included); [] for rooms."""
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
        return {
            (c, r)
            for room in spec["rooms"]
            if room["type"] == query["target"]
            for c in range(room["box"][0] + 1, room["box"][2])
            for r in range(room["box"][1] + 1, room["box"][3])
        }
    cells = target_cells(spec)
    return {n for c in cells for n in _neighbours(c)} - set(cells)


def _unlock(spec: dict) -> dict:
    spec = copy.deepcopy(spec)
    for door in spec["house"]["doors"]:
        if door["state"] == "locked":
            door["state"] = "closed"
    return spec


def make_scene_episode(seed: int, size: int, scenario: str, vocabulary: dict | None = None) -> dict:
    """An episode spec of ``scenario`` in the house of ``seed`` and ``size``; ValueError when it cannot hold one."""
    if scenario not in SCENARIOS:
        raise ValueError(f"scenario {scenario!r} unknown: expected one of {', '.join(SCENARIOS)}")
    spec = _unlock(generate_house(seed, size, "goto", vocabulary))
    rng = random.Random(f"scene:{seed}:{size}:{scenario}")
    start_room = room_of(spec, spec["agent"]["pos"])
    objects = _objects(spec)
    rooms_of = {}
    for o in objects:
        rooms_of.setdefault(o["class"], set()).add(o["room"])
    dynamic = {"hidden": None, "lock_door": None}
    if scenario == "A":
        classes = sorted(c for c, rooms in rooms_of.items() if start_room in rooms)
        if not classes:
            raise ValueError(f"house seed {seed}: the start room holds no object to find (scenario A)")
        target = rng.choice(classes)
    elif scenario == "B":
        classes = sorted(c for c, rooms in rooms_of.items() if start_room not in rooms)
        if not classes:
            raise ValueError(f"house seed {seed}: every object class is in the start room (scenario B)")
        target = rng.choice(classes)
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
            raise ValueError(f"house seed {seed}: no small object of a class of its own outside the start room (D)")
        hidden = rng.choice(sorted(small, key=lambda o: tuple(o["pos"])))
        spec["house"]["objects"] = [o for o in spec["house"]["objects"] if o is not hidden]
        target = hidden["type"]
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
    length = shortest(spec, goals)
    if length is None:
        raise ValueError(f"house seed {seed}: the target {target!r} cannot be reached (scenario {scenario})")
    if scenario == "D" and spec["house"]["doors"] and rng.random() < 0.5:
        for door in rng.sample(spec["house"]["doors"], len(spec["house"]["doors"])):
            trial = copy.deepcopy(spec)
            next(d for d in trial["house"]["doors"] if d["pos"] == door["pos"])["state"] = "locked"
            if shortest(trial, goals) is not None:  # the target stays reachable around it
                dynamic["lock_door"] = list(door["pos"])
                break
    spec["shortest"] = length
    return spec
