"""The planners that are not an LLM: the expert (the teacher of the training records), the oracle, and the
paper's two baselines (§V): Frontier-Search and Object-Map-Search.

Each policy is ``(view, truth) -> Decision``: the command and the facts its answer text is written from
(:mod:`pipeline.kinds.scene.answers` templates the reasoning from ``Decision.facts``, and checks an answer's
every claim against the view's graph). ``facts`` (all JSON-able)::

    policy      "expert" | "oracle" | "frontier_search" | "object_map_search"
    query       "object" | "room";  target: the class ("mug") or room type ("kitchen")
    graph       "rooms" (the scene graph) | "objects" (the flat object map) | "full" (the oracle's true map)
    seen        object query: the target's instance ids; room query: the ids of the rooms with that label
    seen_in     object query: {instance id: its room id or None}; room query: {}
    tried       the seen ids a goto in the history already went to (without success)
    searched    sorted ids searched so far: rooms (search_room), or objects (search_object) on the object map
    unsearched  the graph's rooms not searched yet, in region order ([] on the object map)
    likely      the room a search_room goes to (the unsearched room whose label makes the target likeliest)
    near        the object a search_object goes to (of the furniture class the target is likeliest next to)

What each policy reads from ``truth`` (the coordinator builds it from the episode spec):

- ``expert``: ``truth["target_rooms"]`` (the true room indices, spec["rooms"], that hold the target) and
  ``truth["room_of_region"]`` ({room node id: the true room index of that region, or None}); it decides whether
  a search_room can find the target in a room the graph has (otherwise it explores). Nothing else.
- ``oracle``: ``truth["full_graph"]`` only (the SceneGraph of the whole house); its answer's claims hold on that
  graph, so check it with a PlannerView whose graph is the full one.
- ``frontier_search`` and ``object_map_search``: nothing (``truth`` may be None).

The room prior P(class | room type) is ``pipeline.kinds.scene.labels.ROOM_PRIOR`` (imported when first needed:
only the expert's search needs it); the furniture a small object stands next to is the grid vocabulary's
``near`` weights.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field, replace

from pipeline.kinds.scene.commands import ORION, Command, CommandError, parse_command
from pipeline.kinds.scene.graph import SceneGraph
from pipeline.worlds.vocabulary import SMALL_OBJECTS

GRAPH_KINDS = ("rooms", "objects")
POLICIES = ("expert", "oracle", "frontier_search", "object_map_search")
EXPLORE = Command("explore_globally")


@dataclass
class PlannerView:
    """What a planner call sees. ``query``: the episode spec's query dict (``kind``, ``target``, ``instruction``).
    ``searched``: room ids searched (search_room), or on the object map object ids searched (search_object);
    the history's search commands count too. ``agent``: the agent's (col, row) when the caller gives it (the
    object-map baseline's 'nearest'); ``allowed``: the primitives the planner may use."""

    query: dict
    graph: SceneGraph
    history: list[str]
    feedback: str | None
    searched: set[str]
    explored_all: bool
    allowed: tuple[str, ...] = ORION
    graph_kind: str = "rooms"
    agent: tuple[float, float] | None = None


@dataclass(frozen=True)
class Decision:
    command: Command
    facts: dict = field(default_factory=dict)


# ---- priors ---------------------------------------------------------------------------------------------
def room_prior() -> dict:
    """labels.ROOM_PRIOR (room type -> class -> probability), imported lazily."""
    try:
        from pipeline.kinds.scene.labels import ROOM_PRIOR
    except ImportError as e:
        raise RuntimeError(
            "the expert's search_room needs pipeline.kinds.scene.labels.ROOM_PRIOR (the room-type "
            f"object prior), which could not be imported: {e}"
        ) from e
    return ROOM_PRIOR


def likelihood(label: str, target: str) -> float:
    """P(target class | room label) from the room prior; 0 for a label the prior does not know ('room')."""
    return float(room_prior().get(label, {}).get(target, 0.0))


def likeliest_room(graph: SceneGraph, rooms: Iterable[str], target: str) -> str | None:
    """The room whose label makes the target likeliest (region order breaks ties)."""
    best, best_p = None, -1.0
    for r in rooms:
        p = likelihood(graph.label(r), target)
        if p > best_p:
            best, best_p = r, p
    return best


def near_weights(target: str) -> dict[str, float]:
    """Furniture class -> weight of the target standing next to it (the grid vocabulary's ``near``)."""
    return {k: float(v) for k, v in SMALL_OBJECTS.get(target, {}).get("near", {}).items() if v > 0}


def near_choice(graph: SceneGraph, target: str, searched: set[str], agent=None) -> str | None:
    """The unsearched object of the furniture class the target is likeliest next to (the likeliest class with an
    unsearched instance), the nearest to the agent (lowest id without one)."""
    weights = near_weights(target)
    options = [o for o in graph.objects() if graph.label(o) in weights and o not in searched]
    if not options:
        return None
    top = max(weights[graph.label(o)] for o in options)
    best = [o for o in options if weights[graph.label(o)] == top]
    if agent is not None:
        best.sort(key=lambda o: math.dist(graph.location(o), agent))
    return best[0]


# ---- what the view says ---------------------------------------------------------------------------------
def _history_commands(history: Iterable[str]) -> list[Command]:
    out = []
    for h in history:
        try:
            out.append(parse_command(h))
        except CommandError:
            continue  # a refused answer in the history names nothing that ran
    return out


def view_graph(view: PlannerView) -> SceneGraph:
    """The graph the view's planner reads: the scene graph, or its flat object map."""
    if view.graph_kind not in GRAPH_KINDS:
        raise ValueError(f"PlannerView.graph_kind {view.graph_kind!r} unknown: expected one of {GRAPH_KINDS}")
    return view.graph.object_map() if view.graph_kind == "objects" else view.graph


def observe(view: PlannerView) -> dict:
    """The facts of the view alone (no decision): seen, seen_in, tried, searched, unsearched."""
    kind, target = view.query.get("kind"), view.query.get("target")
    if kind not in ("object", "room") or not isinstance(target, str):
        raise ValueError(f"query {view.query!r}: expected 'kind' object|room and a 'target' string")
    graph = view_graph(view)
    commands = _history_commands(view.history)
    search = "search_room" if view.graph_kind == "rooms" else "search_object"
    searched = set(view.searched) | {c.args[0] for c in commands if c.name == search and c.args}
    searched &= set(graph.rooms() if view.graph_kind == "rooms" else graph.objects())
    visited = {a for c in commands if c.name == "goto" for a in c.args}
    if kind == "object":
        seen = graph.find(target)
        seen_in = {o: graph.room_of(o) for o in seen}
        tried = [o for o in seen if o in visited]
    else:
        seen = graph.rooms_labelled(target) if view.graph_kind == "rooms" else []
        seen_in = {}
        tried = [r for r in seen if any(c.name == "goto" and c.args == (r,) for c in commands)]
    unsearched = [r for r in graph.rooms() if r not in searched] if view.graph_kind == "rooms" else []
    return {
        "query": kind,
        "target": target,
        "graph": view.graph_kind,
        "seen": seen,
        "seen_in": seen_in,
        "tried": tried,
        "searched": sorted(searched),
        "unsearched": unsearched,
        "likely": None,
        "near": None,
    }


def goto_command(facts: dict, node: str) -> Command:
    """goto(room, object) for an object in a room, goto(object) for one in no room, goto(room) for a room."""
    room = facts["seen_in"].get(node)
    return Command("goto", (room, node) if room else (node,))


def _untried(facts: dict) -> list[str]:
    return [s for s in facts["seen"] if s not in facts["tried"]]


def _decide(policy: str, facts: dict, command: Command) -> Decision:
    return Decision(command, {"policy": policy, **facts})


# ---- the policies ---------------------------------------------------------------------------------------
def expert(view: PlannerView, truth: dict) -> Decision:
    """The teacher: goto the target when the graph has it (the first not visited yet); for a room query goto a
    room of that label; else, for an object query, search_room the unsearched room whose label makes the
    target likeliest when truth says the target is in one of the unsearched rooms the graph has (or the whole
    house is explored), else explore_globally()."""
    facts = observe(view)
    untried = _untried(facts)
    if untried:
        return _decide("expert", facts, goto_command(facts, untried[0]))
    if facts["query"] == "object" and facts["unsearched"]:
        targets = set(truth.get("target_rooms") or [])
        of_region = truth.get("room_of_region") or {}
        holds = any(of_region.get(r) in targets for r in facts["unsearched"])
        if holds or view.explored_all:
            room = likeliest_room(view.graph, facts["unsearched"], facts["target"])
            facts["likely"] = room
            return _decide("expert", facts, Command("search_room", (room,)))
    return _decide("expert", facts, EXPLORE)


def oracle(view: PlannerView, truth: dict) -> Decision:
    """The true map: reads the whole house's graph (truth['full_graph']) and goes to the target at once
    (explore_globally() only when even the true map lacks it, or every instance was visited)."""
    full = truth.get("full_graph") if truth else None
    if not isinstance(full, SceneGraph):
        raise ValueError("oracle needs truth['full_graph'], the SceneGraph of the whole house")  # noqa: TRY004 (the documented error is ValueError)
    facts = observe(replace(view, graph=full, graph_kind="rooms"))
    facts["graph"] = "full"
    untried = _untried(facts)
    return _decide("oracle", facts, goto_command(facts, untried[0]) if untried else EXPLORE)


def frontier_search(view: PlannerView, truth: dict | None = None) -> Decision:
    """Frontier-Search: explore_globally() until the target is in the graph, then goto it."""
    facts = observe(view)
    untried = _untried(facts)
    return _decide("frontier_search", facts, goto_command(facts, untried[0]) if untried else EXPLORE)


def object_map_search(view: PlannerView, truth: dict | None = None) -> Decision:
    """Object-Map-Search: the flat object map (no rooms). goto(target) when seen; else search_object(the nearest
    unsearched object of the furniture class the target is likeliest next to); else explore_globally(). A room
    query has no rooms to go to here: it explores."""
    flat = replace(view, graph_kind="objects")
    facts = observe(flat)
    untried = _untried(facts)
    if untried:
        return _decide("object_map_search", facts, goto_command(facts, untried[0]))
    if facts["query"] == "object":
        obj = near_choice(view_graph(flat), facts["target"], set(facts["searched"]), view.agent)
        if obj is not None:
            facts["near"] = obj
            return _decide("object_map_search", facts, Command("search_object", (obj,)))
    return _decide("object_map_search", facts, EXPLORE)


REGISTRY = {
    "expert": expert,
    "oracle": oracle,
    "frontier_search": frontier_search,
    "object_map_search": object_map_search,
}


def get(name: str):
    """The policy function called ``name``; ValueError listing the known ones."""
    if name not in REGISTRY:
        raise ValueError(f"scene planner policy {name!r} unknown: expected one of {POLICIES}")
    return REGISTRY[name]
