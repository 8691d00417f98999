"""The planner prompt (OrionNav Fig. 4): a system prompt with the agent's role, the primitives' documentation and
use cases, and the map format; a user prompt with the map, the rooms (objects) searched, the frontiers left, the
command history, the feedback and the task.

The paper's figure gives the prompt's parts, not its words: the text here is written from §IV-B (the primitives'
descriptions and the ``goto(office-2, printer-1)`` / ``goto(office-1)`` examples). As in the figure, the first
call has no command history and no feedback: those lines are left out while empty. The searched and frontier
lines and the robot's cell are ours: what the robot's controller knows and the history (its last few commands) may
no longer show, so that a decision can rest on the prompt alone. The answer format asked for is
:mod:`pipeline.kinds.scene.answers`'s (claims, then one ``Command:`` line).

``fmt="compact"`` is the same content in a few tokens for a tiny model trained from scratch: a one-line system
prompt (the primitives' names) and ``map`` / ``at`` / ``srch`` / ``front`` / ``hist`` / ``fb`` / ``task`` lines,
the map as :meth:`SceneGraph.compact`. ``graph_kind="objects"`` is the Object-Map-Search baseline's prompt: the
flat object map, and ``search_object`` in place of ``search_room``.
"""

from __future__ import annotations

from pipeline.kinds.scene.graph import STYLES, SceneGraph

FORMATS = ("paper", "compact")
GRAPH_KINDS = ("rooms", "objects")

ROLE = (
    "You are the high-level planner of a robot that looks for objects and rooms in a house it is mapping. "
    "You read the scene graph of what the robot has mapped so far and give it one command at a time."
)

_GOTO_ROOMS = (
    "- goto(<room id>, <object id>): go to an object in a room. Use it when the object the task asks for is in the "
    "scene graph; give the object and the room it is in, e.g. goto(office-2, printer-1) for 'find the printer in "
    "the office'. For an object in no room, give the object only: goto(<object id>).\n"
    "- goto(<room id>): go into a room, e.g. goto(office-1) for 'go to an office'. Use it for tasks that ask for "
    "a room.\n"
    "- search_room(<room id>): go into a room and turn 360° to see what is in it. Use it when the target is not "
    "in the scene graph but a room not searched yet is likely to hold it (a microwave is likelier in a kitchen "
    "than in an office), or a room may have changed since it was seen.\n"
)
_GOTO_OBJECTS = (
    "- goto(<object id>): go to an object. Use it when the object the task asks for is in the map, e.g. "
    "goto(printer-1).\n"
    "- search_object(<object id>): go to an object and turn 360° there. Use it when the target is not in the map "
    "but often stands next to an object that is (a mug next to a counter), e.g. search_object(counter-1).\n"
)
_EXPLORE = (
    "- explore_globally(): explore the unknown parts of the house for a while (frontier exploration), updating the "
    "map. Use it when the map is empty or holds nothing likely to lead to the target; 'Frontiers left' says how "
    "many unknown edges the map still has (0: the house is mapped).\n"
    "After a goto the robot checks whether the task is done; the feedback says if it is not, or why a command "
    "failed. Do not repeat a command that did not accomplish the task; use only ids that are in the map."
)

_MAP_ROOMS = {
    "nested": "The map is a JSON tree: the root is the floor (level 0), its children are the rooms (level 1), "
    "their children the objects in them (level 2); an object in no room hangs under the floor.",
    "node_link": "The map is a JSON tree in node-link form: 'nodes' lists the floor (level 0), the rooms (level "
    "1) and the objects (level 2); 'edges' go from each node to its children; an object in no room "
    "is a child of the floor.",
}
_MAP_OBJECTS = {
    "nested": "The map is a JSON tree: the root is the floor (level 0) and its children are the objects (level "
    "2); it has no rooms.",
    "node_link": "The map is a JSON tree in node-link form: 'nodes' lists the floor (level 0) and the objects "
    "(level 2); 'edges' go from the floor to each object; it has no rooms.",
}
_NODE = (
    "Each node has an 'id' (its label and a number: kitchen-1, mug-2), a 'level', a 'label' (room type or "
    "object class), a 'location' [column, row] on the map's grid, a 'parent' id and its 'children'."
)
_ANSWER = (
    "Answer with your reasoning, a few claims about the map, then the command on its own last line:\n"
    "Reasoning:\n- <what the map has of the target and where>\n- <what has been searched, what not>\n"
    "- So I <what the command does>.\nCommand: <one command>"
)

COMPACT_SYSTEM = {
    "rooms": "Plan: goto search_room explore_globally",
    "objects": "Plan: goto search_object explore_globally",
}


def _check(fmt: str, graph_kind: str, style: str) -> None:
    if fmt not in FORMATS:
        raise ValueError(f"planner prompt format {fmt!r} unknown: expected one of {FORMATS}")
    if graph_kind not in GRAPH_KINDS:
        raise ValueError(f"planner prompt graph_kind {graph_kind!r} unknown: expected one of {GRAPH_KINDS}")
    if style not in STYLES:
        raise ValueError(f"planner prompt style {style!r} unknown: expected one of {STYLES}")


def system_prompt(fmt: str = "paper", graph_kind: str = "rooms", style: str = "nested") -> str:
    _check(fmt, graph_kind, style)
    if fmt == "compact":
        return COMPACT_SYSTEM[graph_kind]
    rooms = graph_kind == "rooms"
    primitives = (_GOTO_ROOMS if rooms else _GOTO_OBJECTS) + _EXPLORE
    map_text = (_MAP_ROOMS if rooms else _MAP_OBJECTS)[style]
    return f"{ROLE}\n\nCommands:\n{primitives}\n\nMap format: {map_text} {_NODE}\n\n{_ANSWER}"


def planner_prompt(
    query_text: str,
    graph: SceneGraph,
    history: list[str],
    feedback: str | None,
    fmt: str = "paper",
    graph_kind: str = "rooms",
    style: str = "nested",
    searched: list[str] | None = None,
    frontiers: int | None = None,
    robot: tuple[float, float] | None = None,
) -> list[dict]:
    """The chat messages of one planner call. ``graph_kind="objects"`` shows the graph's flat object map;
    ``style`` is the paper format's JSON style (nested: the paper's dict; node_link). ``searched``: the ids
    searched so far; ``frontiers``: how many frontiers the map has left; ``robot``: its (col, row) (each line left out
    when None). The compact map gives the rooms' locations only (a whole house in a tiny model's context)."""
    _check(fmt, graph_kind, style)
    shown = graph.object_map() if graph_kind == "objects" else graph
    things = "Objects" if graph_kind == "objects" else "Rooms"
    if fmt == "compact":  # the task last, as in the paper's order: next to the answer a small model writes
        lines = ["map", shown.compact(object_locations=False)]
        if robot is not None:
            lines.append(f"at {_cell(robot)}")
        if searched is not None:
            lines.append("srch " + (",".join(searched) or "none"))
        if frontiers is not None:
            lines.append(f"front {frontiers}")
        if history:
            lines.append("hist " + ";".join(history))
        if feedback:
            lines.append(f"fb {feedback}")
        lines.append(f"task {query_text}")
    else:
        lines = ["Map:", shown.to_json(style)]
        if robot is not None:
            lines.append(f"Robot at: [{_cell(robot)}]")
        if searched is not None:
            lines.append(f"{things} searched: " + (", ".join(searched) or "none"))
        if frontiers is not None:
            lines.append(f"Frontiers left: {frontiers}")
        if history:
            lines.append("Command history: " + "; ".join(history))
        if feedback:
            lines.append(f"Feedback: {feedback}")
        lines.append(f"Task: {query_text}")
    return [
        {"role": "system", "content": system_prompt(fmt, graph_kind, style)},
        {"role": "user", "content": "\n".join(lines)},
    ]


def _cell(at) -> str:
    return ", ".join(str(int(round(float(v)))) for v in at)


def view_prompt(view, fmt: str = "paper", style: str = "nested") -> list[dict]:
    """The planner prompt of a :class:`~pipeline.kinds.scene.policies.PlannerView`: what the episode asks and what
    make_cot trains on, from the one view (its searched ids as the answer's claims count them)."""
    from pipeline.kinds.scene.policies import observe

    return planner_prompt(
        view.query["instruction"],
        view.graph,
        view.history,
        view.feedback,
        fmt,
        graph_kind=view.graph_kind,
        style=style,
        searched=observe(view)["searched"],
        frontiers=view.frontiers,
        robot=view.agent,
    )
