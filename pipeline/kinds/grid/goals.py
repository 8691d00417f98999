"""The task's goal conditions, read from the environment's state at the end of an episode: GC and SR.

R2C reports GC, "the ratio of goal conditions completed at the end of an episode" (ALFRED's metric), beside SR.
Ours are the end-state facts each task type asks for, read from MiniGrid's grid (not from the subgoals walked
through, which a later action may undo):

- go to X: the agent stands next to X (4-adjacent to one of its cells);
- pick up X: the agent holds X;
- put X next to Y: X is no longer where it started; X lies on the floor next to Y (BabyAI's "next to");
- open the D door: the door is open (a locked one is unlocked by the same toggle that opens it).

The conditions come from the episode's subgoals' last action (and, for PUT, the object picked up before it), so
a BabyAI level's episodes get them too; a TOGGLE task has no end-state fact of its own here and is scored by its
subgoal done. SR is "every condition holds"; GC the share that holds.
"""

from __future__ import annotations

from dataclasses import dataclass

from pipeline.kinds.grid.oracle import same_object
from pipeline.worlds.semantic_map import object_name

NEIGHBOURS = ((1, 0), (-1, 0), (0, 1), (0, -1))


@dataclass(frozen=True)
class Condition:
    text: str  # "the agent holds the red ball"
    holds: bool


def cells_of(env, name: str) -> list[tuple[int, int]]:
    """MiniGrid (col, row) cells holding an object of the class ``name`` (a door in any state)."""
    out = []
    for row in range(env.height):
        for col in range(env.width):
            obj = env.grid.get(col, row)
            if obj is not None and same_object(object_name(obj) or "", name):
                out.append((col, row))
    return out


def _next_to(cells: list[tuple[int, int]], others: list[tuple[int, int]]) -> bool:
    near = {(c + dc, r + dr) for c, r in others for dc, dr in NEIGHBOURS}
    return any(cell in near for cell in cells)


def start_cells(env, subgoals) -> dict[str, list[tuple[int, int]]]:
    """Where each subgoal's object is before the agent moves (what "no longer where it started" compares with)."""
    return {obj: cells_of(env, obj) for _, obj in subgoals}


def goal_conditions(env, subgoals, started: dict[str, list[tuple[int, int]]], done: int) -> list[Condition]:
    """The task's conditions and whether each holds now (``done``: subgoals the session completed, for TOGGLE)."""
    if not subgoals:
        return []
    action, obj = subgoals[-1]
    agent = tuple(int(v) for v in env.agent_pos)
    held = object_name(env.carrying)
    if action == "GOTO":
        return [Condition(f"the agent is next to the {obj}", _next_to([agent], cells_of(env, obj)))]
    if action == "PICKUP":
        return [Condition(f"the agent holds the {obj}", held is not None and same_object(held, obj))]
    if action == "PUT":
        picked = next((o for a, o in reversed(subgoals[:-1]) if a == "PICKUP"), None)
        if picked is None:
            return [Condition(f"something is put next to the {obj}", done == len(subgoals))]
        now = [] if held is not None and same_object(held, picked) else cells_of(env, picked)
        moved = (held is not None and same_object(held, picked)) or set(now) != set(started.get(picked, []))
        return [
            Condition(f"the {picked} is no longer where it started", moved),
            Condition(f"the {picked} lies next to the {obj}", bool(now) and _next_to(now, cells_of(env, obj))),
        ]
    if action == "OPEN":
        doors = [env.grid.get(*c) for c in cells_of(env, obj)]
        return [Condition(f"the {obj} is open", any(d.type == "door" and d.is_open for d in doors))]
    return [Condition(f"{action} {obj} is done", done == len(subgoals))]
