"""The planner's commands as robot actions (OrionNav §IV-B primitives, §IV-C1 navigation).

``execute`` runs one checked :class:`~pipeline.kinds.scene.commands.Command` against the scene the planner was
shown (``scene``: the coordinator's ``SceneState`` with ``objects`` (ObjectMap), ``regions`` (rooms.Region list)
and ``graph`` (SceneGraph)) and returns None when the action ran, or the robot's log line (the paper's
``get_recent_action_logs``: the feedback of the next planner call):

- ``goto(room)``: to the room region's free cell nearest its center (an objects-method region holds only object
  cells: then the free cells next to them), any of its free cells when that one cannot be reached;
- ``goto(room, object)`` / ``goto(object)``: to a free cell next to the instance (the room names where it is;
  the commands' checker has already refused an object not in that room); an object seen from afar, with no
  known free cell next to it yet, is approached first (the known free cells nearest it), then gone to;
- ``search_room(room)``: goto the room, then a 360° scan; ``search_object(object)`` (the Object-Map-Search
  baseline): goto the object, then a 360° scan;
- ``explore_globally()``: frontier exploration for ``scene.explore_steps`` env steps.

Whether the task is done is not decided here: the episode checks the ground truth after a goto.
"""

from __future__ import annotations

import math
import random

from pipeline.kinds.scene.mapping import FREE
from pipeline.kinds.scene.navigation import approach_cells

_ROOM, _OBJECT = 1, 2  # scene graph levels


def _level(graph, node_id: str) -> int | None:
    try:
        return int(graph.node(node_id)["level"])
    except KeyError:
        return None


def _region(scene, room: str):
    """The room node's region: the node's ``region`` index, else the graph's region order."""
    node = scene.graph.node(room)
    index = node.get("region")
    if index is None and hasattr(scene.graph, "region_index"):
        index = scene.graph.region_index(room)
    if index is None or not 0 <= int(index) < len(scene.regions):
        return None
    return scene.regions[int(index)]


def _goto_room(scene, robot, room: str, what: str) -> str | None:
    if _level(scene.graph, room) != _ROOM:
        return f"{what} failed: {room} is not a room of the scene graph"
    region = _region(scene, room)
    if region is None:
        return f"{what} failed: room {room} has no region in the map"
    occ = robot.occupancy()
    cells = {(int(c), int(r)) for c, r in region.cells}
    free = {c for c in cells if occ[c[1], c[0]] == FREE} or approach_cells(occ, cells)
    if not free:
        return f"{what} failed: no known free cell in {room}"
    cx, cy = region.center
    dist = {c: math.hypot(c[0] - cx, c[1] - cy) for c in free}
    best = min(dist.values())
    log = robot.goto({c for c, d in dist.items() if d <= best + 1e-9}, label=room)
    if log is not None:  # the cell nearest the center is cut off (behind furniture): anywhere in the room will do
        log = robot.goto(free, label=room)
    return None if log is None else f"{what} failed: {log}"


def _closer(robot, cells) -> str | None:
    """Go to the reachable known free cells nearest ``cells`` (an object seen from afar); None when there."""
    dist = {c: min(math.dist(c, o) for o in cells) for c in robot.reachable()}
    best = min(dist.values())
    return robot.goto({c for c, d in dist.items() if d <= best + 1e-9}, label="the cells nearest it")


def _goto_object(scene, robot, obj: str, what: str) -> str | None:
    inst = scene.objects.get(obj)
    if inst is None or not inst.cells:
        return f"{what} failed: {obj} is not in the object map"
    cells = [tuple(c) for c in inst.cells]
    goals = approach_cells(robot.occupancy(), cells)
    if not goals:  # seen from afar: go as near as the map allows, then look again
        _closer(robot, cells)
        goals = approach_cells(robot.occupancy(), cells)
    if not goals:
        return f"{what} failed: no known free cell next to {obj}"
    log = robot.goto(goals, label=obj)
    return None if log is None else f"{what} failed: {log}"


def execute(command, scene, robot, rng: random.Random | None = None) -> str | None:
    """Run one command (see the module's docstring); None when it ran, else the log line for the planner."""
    name, args = str(command.name), tuple(str(a) for a in command.args)
    what = f"{name}({', '.join(args)})"
    if name == "explore_globally" and not args:
        log = robot.explore(robot.scene.explore_steps, rng)
        return None if log is None else f"{what} failed: {log}"
    if name == "goto" and len(args) == 2:
        return _goto_object(scene, robot, args[1], what)
    if name == "goto" and len(args) == 1:
        level = _level(scene.graph, args[0])
        if level == _ROOM:
            return _goto_room(scene, robot, args[0], what)
        if level == _OBJECT:
            return _goto_object(scene, robot, args[0], what)
        return f"{what} failed: {args[0]} is not in the scene graph"
    if name == "search_room" and len(args) == 1:
        log = _goto_room(scene, robot, args[0], what)
        if log is None:
            robot.scan()
        return log
    if name == "search_object" and len(args) == 1:
        log = _goto_object(scene, robot, args[0], what)
        if log is None:
            robot.scan()
        return log
    return (
        f"{what} failed: not a primitive the robot can run (goto(room[, object]), search_room(room), "
        "search_object(object), explore_globally())"
    )
