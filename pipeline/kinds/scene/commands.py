"""The planner's command language (OrionNav §IV-B): parse an answer strictly, check a command against the graph.

An answer is a reasoning part and exactly one line ``Command: <call>``. The calls:

- ``goto(room)``: go into a room; ``goto(room, object)``: go to an object of that room (the paper's
  ``goto(office-2, printer-1)``); ``goto(object)``: go to an object directly (an object in no room, or the
  Object-Map-Search baseline's flat map);
- ``search_room(room)``: go into the room and scan 360°;
- ``explore_globally()``: frontier exploration for a time box;
- ``search_object(object)``: go to an object and scan there (only the Object-Map-Search baseline, which has no
  rooms: allowed only when the caller says so).

Arguments are node ids (``kitchen-1``, ``red ball-2``); they may be quoted ('kitchen-1' or "kitchen-1") as a
Python call would have them, and a full stop or backticks around the call are dropped; nothing else is forgiven.
:func:`parse_answer` checks the syntax only (a ``CommandError`` with its
``reason`` ``"syntax"`` or ``"unknown primitive"``); :func:`check` / :func:`diagnose` check a parsed command
against the scene graph (arity, allowed primitive, unknown room or object, object not in that room) and give
the feedback text the next planner call reads (the paper's error handling). :func:`read` does both. A bad
answer is never an exception in the episode: it is feedback plus a counted error under its reason.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass

from pipeline.kinds.scene.graph import OBJECT, ROOM, SceneGraph

# name -> the arities it takes
PRIMITIVES: dict[str, tuple[int, ...]] = {
    "goto": (1, 2),
    "search_room": (1,),
    "explore_globally": (0,),
    "search_object": (1,),
}
ORION = ("goto", "search_room", "explore_globally")  # the paper's primitives (the LLM planner, the expert, oracle)
OBJECT_MAP = ("goto", "search_object", "explore_globally")  # the Object-Map-Search baseline's
# The reasons an answer is refused, as counted in the episode metrics' "errors".
REASONS = (
    "syntax",
    "unknown primitive",
    "wrong arity",
    "not allowed",
    "unknown room",
    "unknown object",
    "object not in room",
)

_LINE = re.compile(r"^\s*Command:\s*(.*?)\s*$", re.MULTILINE)
_CALL = re.compile(r"^([A-Za-z_]\w*)\s*\((.*)\)$", re.DOTALL)
_ARG = re.compile(r"^[A-Za-z][A-Za-z0-9 _]*-[1-9]\d*$")


class CommandError(ValueError):
    """A refused answer: ``reason`` is one of REASONS (what is counted), the message the feedback text."""

    def __init__(self, reason: str, message: str):
        self.reason = reason
        super().__init__(message)


@dataclass(frozen=True)
class Command:
    name: str
    args: tuple[str, ...] = ()

    def text(self) -> str:
        return f"{self.name}({', '.join(self.args)})"

    def __str__(self) -> str:
        return self.text()


def _unquote(a: str) -> str:
    if len(a) >= 2 and a[0] == a[-1] and a[0] in "'\"":
        return a[1:-1].strip()
    return a


def parse_command(call: str) -> Command:
    """``goto(kitchen-1, mug-1)`` -> Command; CommandError("syntax" | "unknown primitive") otherwise."""
    m = _CALL.match(call.strip().rstrip(".").strip("`").strip())
    if not m:
        raise CommandError("syntax", f"Syntax error: {call!r} is not a call like goto(kitchen-1, mug-1).")
    name, inner = m[1], m[2].strip()
    if name not in PRIMITIVES:
        raise CommandError(
            "unknown primitive", f"Unknown command {name!r}: use one of {', '.join(p + '()' for p in PRIMITIVES)}."
        )
    args = tuple(_unquote(a.strip()) for a in inner.split(",")) if inner else ()
    for a in args:
        if not _ARG.match(a):
            raise CommandError(
                "syntax", f"Syntax error: argument {a!r} of {name} is not a node id like kitchen-1 or mug-2."
            )
    return Command(name, args)


def parse_answer(text: str) -> tuple[str, Command]:
    """(reasoning, command) of an answer; CommandError unless it has exactly one ``Command: <call>`` line.

    The reasoning is the text before the command line, with a leading ``Reasoning:`` removed; anything after the
    command line is refused (the command closes the answer)."""
    lines = _LINE.findall(text)
    if not lines:
        raise CommandError("syntax", "Syntax error: the answer has no 'Command: <call>' line.")
    if len(lines) > 1:
        raise CommandError("syntax", f"Syntax error: the answer has {len(lines)} 'Command:' lines; give exactly one.")
    m = _LINE.search(text)
    if text[m.end() :].strip():
        raise CommandError("syntax", "Syntax error: the 'Command: <call>' line must be the last line of the answer.")
    command = parse_command(m[1])
    reasoning = text[: m.start()].strip()
    if reasoning.startswith("Reasoning:"):
        reasoning = reasoning[len("Reasoning:") :].strip()
    return reasoning, command


def diagnose(command: Command, graph: SceneGraph, allowed: Iterable[str] = ORION) -> tuple[str, str] | None:
    """(reason, feedback) when the command cannot run on this graph; None when it can."""
    allowed = tuple(allowed)
    if command.name not in PRIMITIVES:
        return "unknown primitive", f"Unknown command {command.name!r}."
    if command.name not in allowed:
        return "not allowed", f"{command.name}() is not available: use one of {', '.join(a + '()' for a in allowed)}."
    if len(command.args) not in PRIMITIVES[command.name]:
        want = " or ".join(str(n) for n in PRIMITIVES[command.name])
        return "wrong arity", f"{command.text()} takes {want} argument(s), got {len(command.args)}."
    rooms = graph.rooms()
    room_list = ", ".join(rooms) or "none"

    def room_problem(r: str) -> tuple[str, str] | None:
        if graph.has(r, ROOM):
            return None
        what = "an object, not a room" if graph.has(r, OBJECT) else "not in the scene graph"
        return "unknown room", f"{r} is {what} (rooms: {room_list})."

    def object_problem(o: str) -> tuple[str, str] | None:
        if graph.has(o, OBJECT):
            return None
        what = "a room, not an object" if graph.has(o, ROOM) else "not an object of the scene graph"
        return "unknown object", f"{o} is {what}."

    a = command.args
    if command.name == "goto" and len(a) == 1:
        if graph.has(a[0], ROOM) or graph.has(a[0], OBJECT):
            return None
        return "unknown room", f"{a[0]} is neither a room nor an object of the scene graph (rooms: {room_list})."
    if command.name == "goto":
        problem = room_problem(a[0]) or object_problem(a[1])
        if problem:
            return problem
        actual = graph.room_of(a[1])
        if actual != a[0]:
            where = f"in {actual}" if actual else "in no room (use goto(" + a[1] + "))"
            return "object not in room", f"{a[1]} is not in {a[0]}: it is {where}."
        return None
    if command.name == "search_room":
        return room_problem(a[0])
    if command.name == "search_object":
        return object_problem(a[0])
    return None  # explore_globally()


def check(command: Command, graph: SceneGraph, allowed: Iterable[str] = ORION) -> str | None:
    """The feedback text for a command that cannot run on this graph; None when it can."""
    found = diagnose(command, graph, allowed)
    return None if found is None else found[1]


@dataclass(frozen=True)
class Reading:
    """What an answer amounts to: a command that can run (reason and feedback None), or why not."""

    reasoning: str
    command: Command | None
    reason: str | None
    feedback: str | None

    @property
    def ok(self) -> bool:
        return self.reason is None


def read(text: str, graph: SceneGraph, allowed: Iterable[str] = ORION) -> Reading:
    """Parse and check an answer in one go (the episode's call)."""
    try:
        reasoning, command = parse_answer(text)
    except CommandError as e:
        return Reading("", None, e.reason, str(e))
    found = diagnose(command, graph, allowed)
    if found:
        return Reading(reasoning, command, found[0], found[1])
    return Reading(reasoning, command, None, None)
