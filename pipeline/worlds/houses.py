"""Procedural houses on MiniGrid: rooms joined by doors, furniture and small objects by room-type priors.

:func:`generate_house` draws an EPISODE SPEC (the shared architecture's JSON-able dict:
layout, instruction, subgoals, agent start) from a seed, deterministically, with no minigrid
import; :func:`make_env` rebuilds that exact layout as a :class:`~pipeline.worlds.house_env.HouseEnv`
(for BabyAI snapshots too: :mod:`pipeline.worlds.babyai` writes the same ``house`` data).

The house is a rectangle of ``size`` x ``size`` MiniGrid cells, outer walls included, cut
into rooms by a binary space partition; a random spanning tree of the rooms' shared walls
(plus a few extra doors for loops) gets the doors: open, closed, or locked with its key in
a room reached from the agent's room through unlocked doors only. Furniture pieces are
rectangles that never touch a door's cells and always leave a room's free floor in one
piece; small objects stand next to the furniture their priors name. Every subgoal's target
class is unique in the house, so a board names it unambiguously.

Positions are MiniGrid's ``(column, row)`` throughout the spec.
"""

from __future__ import annotations

import random
from collections import Counter, deque
from dataclasses import dataclass

from pipeline.worlds import vocabulary as vocab
from pipeline.worlds.semantic_map import class_name  # the one place that names things (grid_arch.md)

TASK_TYPES = ("goto", "pickup", "put", "open")
MIN_SIZE = 5  # cells a side, the outer walls included: 3 of floor inside them
COLORS = ("red", "green", "blue", "purple", "yellow", "grey")  # minigrid's COLOR_NAMES, sorted
MINIGRID_TYPES = ("key", "ball", "box")
MIN_ROOM = 3  # interior cells across: the narrowest room (or corridor) a split may leave
ROOM_AREA = 60  # interior cells per room, roughly: size 8 is one room, 16 three or four, 25 about nine
DOOR_STATES = (("open", 0.45), ("closed", 0.4), ("locked", 0.15))
MAX_LOCKED = 2
TRIES = 40  # positions tried per piece before it is left out
DUPLICATE = 0.02  # prior factor of a small object class already in the house: unique classes make targets


@dataclass(frozen=True)
class Furnishing:
    """How closely what stands in a room follows its type: the weight of a furniture piece the room type does not
    list, the weight every small object class has in any room on top of the furniture it stands near, and the
    weight of a key, ball or box (smaller is more typical: a towel in the bathroom, a mug in the kitchen); the
    prior factor of a small object class already in the house, and the most small objects a room gets."""

    unlisted: float = 0.2
    object_base: float = 0.5
    native: float = 1.0
    duplicate: float = DUPLICATE
    max_objects: int = 4


FURNISHING = Furnishing()  # the grid kind's houses


# ---- the full state, for oracles and scoring only --------------------------------------------------------
def full_objects(spec: dict) -> list[dict]:
    """Every object of a spec's house with its class and cells: furniture, small objects, keys/balls/boxes, doors.

    ``{"class", "type", "color", "kind": furniture|object|door, "cells": [[col,row],...], "room", "state"}``.
    Full-state access: for oracles and scoring only, never for the model's input."""
    house = spec["house"]
    out = []
    for f in house["furniture"]:
        out.append(
            {
                "class": class_name(f["type"], f["color"], None),
                "type": f["type"],
                "color": f["color"],
                "kind": "furniture",
                "cells": [list(c) for c in f["cells"]],
                "room": f.get("room"),
                "state": None,
            }
        )
    for o in house["objects"]:
        out.append(
            {
                "class": class_name(o["type"], o["color"], None),
                "type": o["type"],
                "color": o["color"],
                "kind": "object",
                "cells": [list(o["pos"])],
                "room": o.get("room"),
                "state": None,
            }
        )
    for d in house["doors"]:
        out.append(
            {
                "class": class_name("door", d["color"], d["state"]),
                "type": "door",
                "color": d["color"],
                "kind": "door",
                "cells": [list(d["pos"])],
                "room": None,
                "state": d["state"],
            }
        )
    return out


def reachable(spec: dict, locked: str = "blocked", start: tuple[int, int] | None = None) -> set[tuple[int, int]]:
    """Cells the agent can walk to from its start on the full grid (doors open/closed passable).

    ``locked``: "blocked" (locked doors are walls), "keys" (a locked door opens once its key's cell has been
    reached, as an agent that picks keys up would), or "open" (every door passable)."""
    house = spec["house"]
    width, height = spec["size"]
    blocked = {tuple(c) for c in house["walls"]}
    for f in house["furniture"]:
        blocked.update(tuple(c) for c in f["cells"])
    objects = {tuple(o["pos"]): o for o in house["objects"]}
    blocked.update(objects)
    doors = {tuple(d["pos"]): d for d in house["doors"]}
    keys = {o["color"] for o in house["objects"] if o["type"] == "key"}
    start = tuple(start or spec["agent"]["pos"])
    seen = {start}
    queue = deque([start])
    have: set[str] = set()  # key colors reached
    waiting: dict[str, list[tuple[int, int]]] = {}  # key color -> locked door cells reached, waiting for the key
    while queue:
        c, r = queue.popleft()
        for n in ((c + 1, r), (c - 1, r), (c, r + 1), (c, r - 1)):
            if n in seen or not (0 <= n[0] < width and 0 <= n[1] < height):
                continue
            if n in objects and objects[n]["type"] == "key" and objects[n]["color"] not in have:
                color = objects[n]["color"]
                have.add(color)
                for d in waiting.pop(color, []):  # the doors this key opens, reached before it
                    seen.add(d)
                    queue.append(d)
            if n in blocked:
                continue
            door = doors.get(n)
            if door is not None and door["state"] == "locked" and locked != "open":
                if locked == "blocked" or door["color"] not in keys:
                    continue
                if door["color"] not in have:
                    waiting.setdefault(door["color"], []).append(n)
                    continue
            seen.add(n)
            queue.append(n)
    return seen


def approachable(spec: dict, cells: list, reach: set[tuple[int, int]]) -> bool:
    """Whether some cell 4-adjacent to an object's cells is reachable (where the agent stands to use it)."""
    return any((c + dc, r + dr) in reach for c, r in cells for dc, dr in ((1, 0), (-1, 0), (0, 1), (0, -1)))


# ---- the layout ---------------------------------------------------------------------------------------
def _partition(
    rng: random.Random, width: int, height: int, room_area: int = ROOM_AREA
) -> list[tuple[int, int, int, int]]:
    """Rooms as wall rectangles (x0, y0, x1, y1) inclusive, by splitting the largest splittable room in two until
    there are about one per ``room_area`` interior cells."""
    target = max(1, round((width - 2) * (height - 2) / room_area))
    rects = [(0, 0, width - 1, height - 1)]

    def splits(rect):
        x0, y0, x1, y1 = rect
        out = []
        if x1 - x0 - 1 >= 2 * MIN_ROOM + 1:
            out.append("v")
        if y1 - y0 - 1 >= 2 * MIN_ROOM + 1:
            out.append("h")
        return out

    while len(rects) < target:
        candidates = [r for r in rects if splits(r)]
        if not candidates:
            break
        rect = max(candidates, key=lambda r: ((r[2] - r[0]) * (r[3] - r[1]), r))
        x0, y0, x1, y1 = rect
        axes = splits(rect)
        # split across the longer side (rooms stay roughly square), else at random
        axis = "v" if (x1 - x0) > (y1 - y0) and "v" in axes else "h" if "h" in axes else "v"
        if len(axes) == 2 and (x1 - x0) == (y1 - y0):
            axis = rng.choice(axes)
        rects.remove(rect)
        if axis == "v":
            c = rng.randint(x0 + MIN_ROOM + 1, x1 - MIN_ROOM - 1)
            rects += [(x0, y0, c, y1), (c, y0, x1, y1)]
        else:
            r = rng.randint(y0 + MIN_ROOM + 1, y1 - MIN_ROOM - 1)
            rects += [(x0, y0, x1, r), (x0, r, x1, y1)]
    return sorted(rects, key=lambda r: (r[1], r[0]))


def _shared_walls(rects: list) -> dict[tuple[int, int], list[tuple[int, int]]]:
    """(room i, room j) -> candidate door cells on the wall they share (cells with both rooms' floor either side)."""
    out = {}
    for i, a in enumerate(rects):
        for j, b in enumerate(rects):
            if j <= i:
                continue
            cells = []
            for p, q in ((a, b), (b, a)):
                if p[2] == q[0]:  # p left of q: vertical wall at column p[2]
                    cells = [(p[2], r) for r in range(max(p[1], q[1]) + 1, min(p[3], q[3]))]
                elif p[3] == q[1]:  # p above q: horizontal wall at row p[3]
                    cells = [(c, p[3]) for c in range(max(p[0], q[0]) + 1, min(p[2], q[2]))]
                if cells:
                    break
            if cells:
                out[(i, j)] = cells
    return out


def _room_types(rng: random.Random, rects: list, allowed: list[str]) -> list[str]:
    """A type for each room: the most elongated narrow room is the corridor (if allowed), the rest drawn in turn."""
    types = [None] * len(rects)
    others = [t for t in allowed if t != "corridor"] or ["corridor"]
    if "corridor" in allowed and len(rects) > 2:
        dims = [(min(r[2] - r[0], r[3] - r[1]) - 1, max(r[2] - r[0], r[3] - r[1]) - 1) for r in rects]
        ratios = [(lng / short, -i) for i, (short, lng) in enumerate(dims) if short <= 4 and lng / short >= 2]
        if ratios:
            types[-max(ratios)[1]] = "corridor"
    pool: list[str] = []
    for i in range(len(rects)):
        if types[i] is None:
            if not pool:
                pool = list(others)
                rng.shuffle(pool)
            types[i] = pool.pop()
    return types


class _Builder:
    """The house being furnished: cell contents, reserved cells (doors and their sides), connectivity checks."""

    def __init__(self, rng: random.Random, width: int, height: int, rects: list):
        self.rng, self.width, self.height, self.rects = rng, width, height, rects
        self.walls: set[tuple[int, int]] = set()
        for x0, y0, x1, y1 in rects:
            for c in range(x0, x1 + 1):
                self.walls.update({(c, y0), (c, y1)})
            for r in range(y0, y1 + 1):
                self.walls.update({(x0, r), (x1, r)})
        self.doors: list[dict] = []
        self.furniture: list[dict] = []
        self.objects: list[dict] = []
        self.taken: set[tuple[int, int]] = set()  # furniture and objects
        self.reserved: set[tuple[int, int]] = set()  # kept free: door sides, the agent's cell
        self.key_rooms: list[int] = []  # rooms reached from the agent's without a locked door

    def interior(self, room: int) -> list[tuple[int, int]]:
        x0, y0, x1, y1 = self.rects[room]
        return [(c, r) for r in range(y0 + 1, y1) for c in range(x0 + 1, x1)]

    def add_door(self, pos: tuple[int, int], color: str, state: str, rooms: tuple[int, int]) -> None:
        self.walls.discard(pos)
        self.doors.append({"pos": list(pos), "color": color, "state": state, "rooms": list(rooms)})
        c, r = pos
        self.reserved.update({pos, (c + 1, r), (c - 1, r), (c, r + 1), (c, r - 1)})

    def free(self, room: int) -> list[tuple[int, int]]:
        return [p for p in self.interior(room) if p not in self.taken]

    def connected_after(self, room: int, cells: set[tuple[int, int]]) -> bool:
        """Whether taking ``cells`` leaves the room's free floor in one piece with every piece still approachable."""
        free = {p for p in self.interior(room) if p not in self.taken and p not in cells}
        if not free:
            return False
        start = next(iter(sorted(free)))
        seen = {start}
        queue = deque([start])
        while queue:
            c, r = queue.popleft()
            for n in ((c + 1, r), (c - 1, r), (c, r + 1), (c, r - 1)):
                if n in free and n not in seen:
                    seen.add(n)
                    queue.append(n)
        if len(seen) != len(free):
            return False
        pieces = [f["cells"] for f in self.furniture if f["room"] == room] + [cells]
        pieces += [[o["pos"]] for o in self.objects if o["room"] == room]
        return all(
            any((c + dc, r + dr) in free for c, r in map(tuple, piece) for dc, dr in ((1, 0), (-1, 0), (0, 1), (0, -1)))
            for piece in pieces
        )

    def place_furniture(self, room: int, name: str) -> bool:
        """Place a piece in a room: its footprints in turn (each in both orientations, at random positions)."""
        info = vocab.furniture_info(name)
        x0, y0, x1, y1 = self.rects[room]
        for rows, cols in info["sizes"]:
            shapes = [(cols, rows), (rows, cols)] if rows != cols else [(cols, rows)]
            self.rng.shuffle(shapes)
            options = []
            for w, h in shapes:
                for c in range(x0 + 1, x1 - w + 1):
                    for r in range(y0 + 1, y1 - h + 1):
                        touches = c == x0 + 1 or r == y0 + 1 or c + w == x1 or r + h == y1
                        if info.get("wall") and not touches:
                            continue
                        cells = {(c + i, r + j) for i in range(w) for j in range(h)}
                        if cells & (self.taken | self.reserved):
                            continue
                        options.append(sorted(cells))
            self.rng.shuffle(options)
            for cells in options[:TRIES]:
                if self.connected_after(room, set(cells)):
                    self.furniture.append(
                        {"type": name, "color": info["color"], "cells": [list(p) for p in cells], "room": room}
                    )
                    self.taken.update(cells)
                    return True
        return False

    def place_object(self, room: int, type_: str, color: str, near: int | None = None) -> bool:
        """Put an object in a free cell of a room, next to furniture piece ``near`` when given (and possible)."""
        free = [p for p in self.free(room) if p not in self.reserved]
        cells = free
        if near is not None:
            piece = {tuple(p) for p in self.furniture[near]["cells"]}
            cells = [
                p for p in free if any((p[0] + dc, p[1] + dr) in piece for dc, dr in ((1, 0), (-1, 0), (0, 1), (0, -1)))
            ]
        self.rng.shuffle(cells)
        for pos in cells[:TRIES]:
            if self.connected_after(room, {pos}):
                self.objects.append({"type": type_, "color": color, "pos": list(pos), "room": room, "near": near})
                self.taken.add(pos)
                return True
        return False


def _weighted(rng: random.Random, weights: dict) -> str | None:
    items = [(k, w) for k, w in weights.items() if w > 0]
    if not items:
        return None
    return rng.choices([k for k, _ in items], [w for _, w in items])[0]


def _doors(rng: random.Random, b: _Builder, start_room: int) -> None:
    """Doors on a random spanning tree of the rooms (plus a loop or two); locked ones get keys on the agent's side."""
    walls = _shared_walls(b.rects)
    n = len(b.rects)
    edges = list(walls)
    rng.shuffle(edges)
    parent = list(range(n))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    chosen, spare = [], []
    for i, j in edges:
        if find(i) != find(j):
            parent[find(i)] = find(j)
            chosen.append((i, j))
        else:
            spare.append((i, j))
    chosen += spare[: (n - 1) // 4]  # a few loops: more than one way round
    colors = list(COLORS)
    rng.shuffle(colors)
    states = [rng.choices([s for s, _ in DOOR_STATES], [w for _, w in DOOR_STATES])[0] for _ in chosen]
    # locked doors first in the color order, so a locked door's color (and its key's) is its own
    locked = [k for k, s in enumerate(states) if s == "locked"][:MAX_LOCKED]
    states = ["closed" if s == "locked" and k not in locked else s for k, s in enumerate(states)]
    order = locked + [k for k in range(len(chosen)) if k not in locked]
    for rank, k in enumerate(order):
        i, j = chosen[k]
        pos = rng.choice(walls[(i, j)])
        if any(abs(pos[0] - d["pos"][0]) + abs(pos[1] - d["pos"][1]) <= 1 for d in b.doors):
            pos = next(
                (
                    p
                    for p in walls[(i, j)]
                    if all(abs(p[0] - d["pos"][0]) + abs(p[1] - d["pos"][1]) > 1 for d in b.doors)
                ),
                None,
            )
            if pos is None:
                continue
        color = colors[rank] if rank < len(colors) else rng.choice(colors[len(locked) :] or colors)
        b.add_door(pos, color, states[k], (i, j))
    # the rooms reached from the agent's room without a locked door: where keys go
    side = {start_room}
    grew = True
    while grew:
        grew = False
        for d in b.doors:
            i, j = d["rooms"]
            if d["state"] != "locked" and (i in side) != (j in side):
                side.update({i, j})
                grew = True
    b.key_rooms = sorted(side)


def _furnish(rng: random.Random, b: _Builder, types: list[str], voc: dict, how: Furnishing) -> None:
    used: Counter = Counter()
    for room, rtype in enumerate(types):
        area = len(b.interior(room))
        count = 1 if rtype == "corridor" else max(1, min(4, area // 12))
        if rtype == "corridor" and rng.random() < 0.5:
            count = 0
        for _ in range(count):
            weights = {}
            for name in voc["furniture"]:
                prior = vocab.furniture_info(name)["rooms"]
                w = prior.get(rtype, how.unlisted if name in vocab.FURNITURE else 1.0)
                if any(f["type"] == name and f["room"] == room for f in b.furniture):
                    w = 0  # one of each per room
                weights[name] = w * (0.3 if used[name] else 1.0)
            name = _weighted(rng, weights)
            if name is not None and b.place_furniture(room, name):
                used[name] += 1


def _populate(rng: random.Random, b: _Builder, voc: dict, locked_colors: list[str], how: Furnishing) -> None:
    used: Counter = Counter()
    small = [o for o in voc["objects"] if o not in MINIGRID_TYPES]
    native = [o for o in voc["objects"] if o in MINIGRID_TYPES]
    for room in range(len(b.rects)):
        area = len(b.interior(room))
        count = max(1, min(how.max_objects, area // 10))
        pieces = [k for k, f in enumerate(b.furniture) if f["room"] == room]
        for _ in range(count):
            weights = {}
            for name in small:
                near = vocab.object_info(name)["near"]
                w = sum(near.get(b.furniture[k]["type"], 0) for k in pieces)
                if name not in vocab.SMALL_OBJECTS:
                    w = 1.0 if pieces else 0.0  # an extension: next to any furniture
                weights[name] = (w + 0.1) * how.duplicate if used[name] else w + how.object_base
            for name in native:  # a ball or box of another color is another class: no penalty for the type
                weights[name] = how.native
            name = _weighted(rng, weights)
            if name is None:
                break
            if name in MINIGRID_TYPES:
                colors = [c for c in COLORS if c not in locked_colors or name != "key"]
                taken = {o["color"] for o in b.objects if o["type"] == name}
                color = rng.choice([c for c in colors if c not in taken] or colors)
                ok = b.place_object(room, name, color)
            else:
                near = vocab.object_info(name)["near"]
                nw = {k: near.get(b.furniture[k]["type"], 0) + 0.1 for k in pieces}
                k = _weighted(rng, nw) if nw else None
                color = vocab.object_info(name)["color"]
                ok = b.place_object(room, name, color, near=k) or b.place_object(room, name, color)
            if ok:
                used[name] += 1


# ---- tasks ----------------------------------------------------------------------------------------------
# The instruction's wordings per task (the first is the plain one), drawn from a generator of their own so the house
# and its task are the same whatever the wording. A locked door is always said to be locked (with its key): the
# instruction and the board are all a decomposition may rest on, and a closed and a locked door need different
# subgoals.
PHRASINGS = {
    "goto": ("go to the {x}", "walk over to the {x}", "find the {x} and stand next to it", "head to the {x}"),
    "pickup": ("pick up the {x}", "grab the {x}", "fetch the {x} and hold it", "get the {x}"),
    "put": (
        "put the {x} next to the {y}",
        "place the {x} beside the {y}",
        "bring the {x} over to the {y}",
        "move the {x} so it lies next to the {y}",
    ),
    "open": ("open the {c} door", "go and open the {c} door", "open up the {c} door"),
    "unlock": (
        "unlock the {c} door with the {c} key and open it",
        "fetch the {c} key and open the locked {c} door",
        "the {c} door is locked: get its key and open it",
    ),
}


def phrase(seed: int, task: str, **names: str) -> str:
    """One wording of a task's instruction, drawn from its seed (:data:`PHRASINGS`)."""
    options = PHRASINGS[task]
    return random.Random(f"phrasing:{seed}:{task}").choice(options).format(**names)


def _task(rng: random.Random, spec: dict, task_type: str) -> tuple[str, list[list[str]]]:
    """(instruction, subgoals) for a task type, with targets whose class is unique and reachable."""
    objs = full_objects(spec)
    counts = Counter(o["class"] for o in objs)
    reach = reachable(spec, locked="blocked")
    ok = [o for o in objs if counts[o["class"]] == 1 and approachable(spec, o["cells"], reach)]
    pickable = [o for o in ok if o["kind"] == "object"]
    tasks = {"goto": _goto_task, "pickup": _pickup_task, "put": _put_task, "open": _open_task}
    if task_type not in tasks:
        raise ValueError(f"task_type {task_type!r} unknown: expected one of {TASK_TYPES}")
    return tasks[task_type](rng, spec["seed"], objs, ok, pickable, reach)


def _goto_task(rng, seed, objs, ok, pickable, reach) -> tuple[str, list[list[str]]]:
    things = [o for o in ok if o["kind"] != "door"]
    if not things:
        raise ValueError(f"house seed {seed}: no object of a unique class to go to")
    t = rng.choice(things)
    return phrase(seed, "goto", x=t["class"]), [["GOTO", t["class"]]]


def _pickup_task(rng, seed, objs, ok, pickable, reach) -> tuple[str, list[list[str]]]:
    if not pickable:
        raise ValueError(f"house seed {seed}: no pickable object of a unique class")
    t = rng.choice(pickable)
    return phrase(seed, "pickup", x=t["class"]), [["GOTO", t["class"]], ["PICKUP", t["class"]]]


def _put_task(rng, seed, objs, ok, pickable, reach) -> tuple[str, list[list[str]]]:
    pairs = []
    doors = {tuple(o["cells"][0]) for o in objs if o["kind"] == "door"}
    for x in pickable:
        for y in ok:
            if y is x or y["kind"] == "door":
                continue
            near = {(c + dc, r + dr) for c, r in y["cells"] for dc, dr in ((1, 0), (-1, 0), (0, 1), (0, -1))}
            if any(tuple(cell) in near for cell in x["cells"]):
                continue  # already next to it
            if near & reach - doors:  # a free floor cell by Y the agent can reach, where X is put down
                pairs.append((x, y))
    if not pairs:
        raise ValueError(f"house seed {seed}: no pair of unique-class objects to put one next to the other")
    x, y = rng.choice(pairs)
    return (
        phrase(seed, "put", x=x["class"], y=y["class"]),
        [["GOTO", x["class"]], ["PICKUP", x["class"]], ["GOTO", y["class"]], ["PUT", y["class"]]],
    )


def _open_task(rng, seed, objs, ok, pickable, reach) -> tuple[str, list[list[str]]]:
    door_colors = Counter(o["color"] for o in objs if o["kind"] == "door")
    doors = [
        o for o in ok if o["kind"] == "door" and o["state"] in ("closed", "locked") and door_colors[o["color"]] == 1
    ]
    usable = []
    for d in doors:
        if d["state"] == "closed" or any(o["class"] == f"{d['color']} key" for o in pickable):
            usable.append(d)
    if not usable:
        raise ValueError(f"house seed {seed}: no closed or locked door (of a color of its own) to open")
    d = rng.choice(usable)
    if d["state"] == "locked":
        key = f"{d['color']} key"
        text = phrase(seed, "unlock", c=d["color"])
        return text, [["GOTO", key], ["PICKUP", key], ["GOTO", d["class"]], ["OPEN", d["class"]]]
    return phrase(seed, "open", c=d["color"]), [["GOTO", d["class"]], ["OPEN", d["class"]]]


def _wall_off(spec: dict, target: str) -> None:
    """Ring the target's cells with walls (doors and small objects in the ring too), so no path reaches it."""
    house = spec["house"]
    obj = next(o for o in full_objects(spec) if o["class"] == target)
    cells = {tuple(c) for c in obj["cells"]}
    ring = {(c + dc, r + dr) for c, r in cells for dc in (-1, 0, 1) for dr in (-1, 0, 1)} - cells
    width, height = spec["size"]
    ring = {p for p in ring if 0 <= p[0] < width and 0 <= p[1] < height}
    furniture = {tuple(c) for f in house["furniture"] for c in f["cells"]}
    ring -= furniture  # furniture stays: it blocks already
    walls = {tuple(c) for c in house["walls"]} | ring
    house["walls"] = [list(p) for p in sorted(walls)]
    house["doors"] = [d for d in house["doors"] if tuple(d["pos"]) not in ring]
    house["objects"] = [o for o in house["objects"] if tuple(o["pos"]) not in ring]
    if tuple(spec["agent"]["pos"]) in ring | cells:  # the agent stood by the target: move it to free floor outside
        taken = (
            walls | furniture | {tuple(o["pos"]) for o in house["objects"]} | {tuple(d["pos"]) for d in house["doors"]}
        )
        outside = [(c, r) for r in range(height) for c in range(width) if (c, r) not in taken | cells]
        if not outside:
            raise ValueError(f"house seed {spec['seed']}: nowhere outside the walled-off {target} for the agent")
        spec["agent"]["pos"] = list(outside[0])


def generate_house(
    seed: int,
    size: int | tuple[int, int],
    task_type: str,
    vocabulary: dict | None = None,
    walled_off: bool = False,
    room_area: int = ROOM_AREA,
    furnishing: Furnishing = FURNISHING,
) -> dict:
    """An episode spec: a house of ``size`` x ``size`` MiniGrid cells (outer walls included; 8 is one room, 25
    about nine), a task of ``task_type`` (goto, pickup, put, open) and the agent's start, all drawn from ``seed``.

    ``vocabulary`` ({"rooms", "furniture", "objects"}, each a list of names, missing keys the defaults of
    :mod:`vocabulary`) restricts or extends what the house holds. ``walled_off=True`` walls the first subgoal's
    target in (an unsolvable spec: ``spec["solvable"]`` is False). ``room_area``: interior cells per room, roughly
    (the default gives the sizes above; larger makes fewer, bigger rooms); ``furnishing``: how typical of its type
    a room's contents are (:class:`Furnishing`). Raises ValueError when the drawn house has no
    target for the task (a single room has no door to open): the sampler draws another seed."""
    if task_type not in TASK_TYPES:
        raise ValueError(f"task_type {task_type!r} unknown: expected one of {TASK_TYPES}")
    width, height = (size, size) if isinstance(size, int) else (int(size[0]), int(size[1]))
    if width < MIN_SIZE or height < MIN_SIZE:
        raise ValueError(f"house size {size!r} too small: at least 5 cells across (3 of floor inside the walls)")
    voc = vocab.resolve(vocabulary)
    for name in voc["furniture"]:
        if name in MINIGRID_TYPES or name in ("wall", "door", "floor", "goal", "lava"):
            raise ValueError(f"vocabulary['furniture'] has {name!r}, a MiniGrid type: furniture needs its own name")
    rng = random.Random(f"house:{seed}:{width}x{height}:{task_type}")
    rects = _partition(rng, width, height, room_area)
    types = _room_types(rng, rects, voc["rooms"])
    b = _Builder(rng, width, height, rects)
    start_candidates = [i for i, t in enumerate(types) if t != "corridor"] or list(range(len(rects)))
    start_room = rng.choice(start_candidates)
    _doors(rng, b, start_room)
    if task_type == "open" and b.doors and all(d["state"] == "open" for d in b.doors):
        rng.choice(b.doors)["state"] = "closed"  # an open task needs a door to open
    # the agent's cell first, so nothing is put there
    agent_pos = rng.choice([p for p in b.interior(start_room) if p not in b.reserved])
    b.reserved.add(agent_pos)
    _furnish(rng, b, types, voc, furnishing)
    locked = [d["color"] for d in b.doors if d["state"] == "locked"]
    for color in locked:  # each locked door's key, in a room reached without a locked door
        for room in rng.sample(b.key_rooms, len(b.key_rooms)):
            pieces = [k for k, f in enumerate(b.furniture) if f["room"] == room]
            near = rng.choice(pieces) if pieces else None
            if b.place_object(room, "key", color, near=near) or b.place_object(room, "key", color):
                break
        else:
            next(d for d in b.doors if d["color"] == color and d["state"] == "locked")["state"] = "closed"
    _populate(rng, b, voc, locked, furnishing)
    house = {
        "walls": [list(p) for p in sorted(b.walls)],
        "doors": b.doors,
        "furniture": b.furniture,
        "objects": b.objects,
    }
    spec = {
        "source": "house",
        "seed": int(seed),
        "size": [width, height],
        "task_type": task_type,
        "house": house,
        "agent": {"pos": list(agent_pos), "dir": rng.randrange(4)},
        "rooms": [{"id": i, "type": t, "box": list(r)} for i, (r, t) in enumerate(zip(rects, types, strict=False))],
    }
    spec["instruction"], spec["subgoals"] = _task(rng, spec, task_type)
    spec["solvable"] = True
    if walled_off:
        _wall_off(spec, spec["subgoals"][0][1])
        spec["solvable"] = False
    return finish_spec(spec)


def finish_spec(spec: dict) -> dict:
    """Fill the derived keys every spec carries: object_classes (every non-door class), target_classes, room_types."""
    objs = full_objects(spec)
    spec["object_classes"] = sorted({o["class"] for o in objs if o["kind"] != "door"})
    spec["target_classes"] = list(dict.fromkeys(s[1] for s in spec["subgoals"]))
    spec["room_types"] = sorted({r["type"] for r in spec["rooms"]})
    return spec


def make_env(spec: dict, agent_view_size: int = 7, max_steps: int | None = None, render_mode=None):
    """The MiniGrid env of a spec (house or BabyAI snapshot): ``HouseEnv``; ``reset(seed=spec["seed"])`` (or any
    seed: the layout is the spec's) always gives the same state."""
    from pipeline.worlds.house_env import HouseEnv

    return HouseEnv(spec, agent_view_size=agent_view_size, max_steps=max_steps, render_mode=render_mode)
