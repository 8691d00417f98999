"""BabyAI levels as a second task source: minigrid's own level classes, snapshotted into episode specs.

:func:`generate_level` builds a level (GoTo, GoToLocal, PickupLoc, PutNextLocal, Open) through
``minigrid.envs.babyai``, resets it with the seed, and writes what it generated in the same
``house`` data as a procedural house (walls, doors with color and state, keys/balls/boxes
with colors), the agent's start, the mission text as the instruction, and the subgoals read
off the level's instruction tree (``env.instrs``) with every description resolved to the one
object it names (``ObjDesc.find_matching_objs``). :func:`pipeline.worlds.houses.make_env`
rebuilds the snapshot through ``HouseEnv``: nothing downstream is BabyAI-specific.

A level whose description matches several objects ("go to a red ball"), or whose target's
class ("red ball") is not unique on the grid, is refused with a ValueError naming the level
and the seed: a board names classes, so its target must be the only one of its class.
"""

from __future__ import annotations

import contextlib
import io

from pipeline.worlds.houses import finish_spec
from pipeline.worlds.semantic_map import class_name

LEVELS = ("GoTo", "GoToLocal", "PickupLoc", "PutNextLocal", "Open")
MULTI_ROOM = ("GoTo", "Open")  # 3 x 3 rooms; the others are one room
# The smallest room side (walls included) a level's distractors fit in without minutes of rejection sampling:
# GoTo and Open put 18 distractors in 9 rooms (0.5 s a level at side 5, 10 ms at 6), the local levels 8 in one.
MIN_ROOM = {"multi": 6, "one": 6}


def _level(task_type: str, size: int):
    """The level's env. One-room levels take ``size`` as the room's side; GoTo and Open are 3 x 3 rooms of side
    ``(size - 1) // 3 + 1`` (so the grid is ``size`` across when ``size - 1`` is a multiple of 3)."""
    from minigrid.envs import babyai

    if task_type not in LEVELS:
        raise ValueError(f"BabyAI task_type {task_type!r} unknown: expected one of {LEVELS}")
    multi = task_type in MULTI_ROOM
    room = (size - 1) // 3 + 1 if multi else size
    least_room = MIN_ROOM["multi" if multi else "one"]
    if room < least_room:
        least = 3 * (least_room - 1) + 1 if multi else least_room
        raise ValueError(f"BabyAI {task_type} size {size} too small: at least {least} cells across")
    return getattr(babyai, task_type)(room_size=room)


def _snapshot(env) -> dict:
    """The generated grid as house data: walls, doors, objects (positions (column, row))."""
    walls, doors, objects = [], [], []
    for r in range(env.grid.height):
        for c in range(env.grid.width):
            cell = env.grid.get(c, r)
            if cell is None:
                continue
            if cell.type == "wall":
                walls.append([c, r])
            elif cell.type == "door":
                state = "open" if cell.is_open else "locked" if cell.is_locked else "closed"
                doors.append({"pos": [c, r], "color": cell.color, "state": state})
            elif cell.type in ("key", "ball", "box"):
                if getattr(cell, "contains", None) is not None:
                    raise ValueError(f"a box holding a {cell.contains.type} at {(c, r)}: not snapshotted")
                objects.append({"type": cell.type, "color": cell.color, "pos": [c, r], "room": None, "near": None})
            else:
                raise ValueError(f"BabyAI object {cell.type!r} at {(c, r)} has no place in a house snapshot")
    return {"walls": walls, "doors": doors, "furniture": [], "objects": objects}


def _rooms(env) -> list[dict]:
    out = []
    for j in range(env.num_rows):
        for i in range(env.num_cols):
            room = env.get_room(i, j)
            (x0, y0), (w, h) = room.top, room.size
            out.append({"id": len(out), "type": "room", "box": [x0, y0, x0 + w - 1, y0 + h - 1]})
    return out


class _Resolver:
    """Instruction tree -> subgoals, each description resolved to the one object of a unique class it names."""

    def __init__(self, env, where: str):
        self.env, self.where = env, where
        self.counts: dict[str, int] = {}
        for r in range(env.grid.height):
            for c in range(env.grid.width):
                cell = env.grid.get(c, r)
                if cell is not None:
                    name = self.name(cell)
                    if name:
                        self.counts[name] = self.counts.get(name, 0) + 1

    @staticmethod
    def name(cell) -> str | None:
        state = None
        if cell.type == "door":
            state = "open" if cell.is_open else "locked" if cell.is_locked else "closed"
        return class_name(cell.type, cell.color, state)

    def resolve(self, desc):
        objs, _ = desc.find_matching_objs(self.env)
        if len(objs) != 1:
            raise ValueError(f"{self.where}: {desc.surface(self.env)!r} matches {len(objs)} objects, not one")
        name = self.name(objs[0])
        if self.counts.get(name, 0) != 1:
            raise ValueError(
                f"{self.where}: its target class {name!r} is not unique on the grid "
                f"({self.counts.get(name, 0)} objects)"
            )
        return objs[0], name

    def unique(self, name: str) -> str:
        if self.counts.get(name, 0) != 1:
            raise ValueError(f"{self.where}: {name!r} is not unique on the grid ({self.counts.get(name, 0)} objects)")
        return name

    def subgoals(self, instr) -> list[list[str]]:
        from minigrid.envs.babyai.core.verifier import (
            AfterInstr,
            AndInstr,
            BeforeInstr,
            GoToInstr,
            OpenInstr,
            PickupInstr,
            PutNextInstr,
        )

        if isinstance(instr, (BeforeInstr, AndInstr)):  # "a and b" done in the order said
            return self.subgoals(instr.instr_a) + self.subgoals(instr.instr_b)
        if isinstance(instr, AfterInstr):  # "a after you b": b first
            return self.subgoals(instr.instr_b) + self.subgoals(instr.instr_a)
        if isinstance(instr, GoToInstr):
            return [["GOTO", self.resolve(instr.desc)[1]]]
        if isinstance(instr, PickupInstr):
            name = self.resolve(instr.desc)[1]
            return [["GOTO", name], ["PICKUP", name]]
        if isinstance(instr, PutNextInstr):
            move, fixed = self.resolve(instr.desc_move)[1], self.resolve(instr.desc_fixed)[1]
            return [["GOTO", move], ["PICKUP", move], ["GOTO", fixed], ["PUT", fixed]]
        if isinstance(instr, OpenInstr):
            door, name = self.resolve(instr.desc)
            if door.is_open:
                raise ValueError(f"{self.where}: the {name} to open is open already")
            if door.is_locked:
                key = self.unique(f"{door.color} key")
                return [["GOTO", key], ["PICKUP", key], ["GOTO", name], ["OPEN", name]]
            return [["GOTO", name], ["OPEN", name]]
        raise ValueError(f"{self.where}: instruction {type(instr).__name__} has no subgoals here")


def _allowed(name: str, vocabulary: dict | None) -> bool:
    """Whether a target class is in the vocabulary's objects ("red ball" by class or "ball" by type)."""
    objects = (vocabulary or {}).get("objects")
    if not objects or name.endswith(" door"):
        return True
    return name in objects or name.split()[-1] in objects


def generate_level(seed: int, size: int, task_type: str, vocabulary: dict | None = None) -> dict:
    """The episode spec of BabyAI level ``task_type`` (GoTo, GoToLocal, PickupLoc, PutNextLocal, Open) reset with
    ``seed``: ``"source": "babyai"``, the grid snapshot in ``house``, the mission as the instruction.

    ``size``: the room's side for the one-room levels (GoToLocal, PickupLoc, PutNextLocal; at least 6, BabyAI's
    own is 8); GoTo and Open are 3 x 3 rooms of side ``(size - 1) // 3 + 1`` (at least 16; BabyAI's own is 22),
    so the spec's size is ``3 * (side - 1) + 1``, ``size`` rounded down to that. ``vocabulary``:
    only its ``objects`` are read: a level whose target is not among them (by class or type) is refused.
    Refused with ValueError naming the level and seed: an ambiguous target, a class not unique on the grid."""
    env = _level(task_type, int(size))
    where = f"BabyAI {task_type} seed {seed}"
    with contextlib.redirect_stdout(io.StringIO()):  # the level prints its rejection sampling
        env.reset(seed=int(seed))
    resolver = _Resolver(env, where)
    subgoals = resolver.subgoals(env.instrs)
    for _, name in subgoals:
        if not _allowed(name, vocabulary):
            raise ValueError(f"{where}: target {name!r} is not in the vocabulary's objects")
    spec = {
        "source": "babyai",
        "seed": int(seed),
        "size": [env.grid.width, env.grid.height],
        "task_type": task_type,
        "level": type(env).__name__,
        "house": _snapshot(env),
        "agent": {"pos": [int(v) for v in env.agent_pos], "dir": int(env.agent_dir)},
        "rooms": _rooms(env),
        "instruction": str(env.mission),
        "subgoals": subgoals,
        "solvable": True,
    }
    return finish_spec(spec)


def level_env(spec: dict):
    """The BabyAI level itself, reset to the spec's seed (to compare a snapshot with its source)."""
    env = _level(spec["task_type"], int(spec["size"][0]))  # a 3 x 3 grid's width gives back its room side
    with contextlib.redirect_stdout(io.StringIO()):
        env.reset(seed=int(spec["seed"]))
    return env
