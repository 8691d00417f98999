"""The planners that are not an LLM: the expert (the teacher of the training records), the oracle, the paper's two
baselines (§V-C) and the controls.

Each policy is ``(view, truth) -> Decision``: the command and the facts its answer text is written from
(:mod:`pipeline.kinds.scene.answers` templates the reasoning from ``Decision.facts``, and checks an answer's
every claim against the view's graph). ``facts`` (all JSON-able)::

    policy      the policy's name (POLICIES)
    query       "object" | "room";  target: the class ("mug") or room type ("kitchen")
    graph       "rooms" (the scene graph) | "objects" (the flat object map) | "full" (the oracle's true map)
    seen        object query: the target's instance ids; room query: the ids of the rooms with that label
    seen_in     object query: {instance id: its room id or None}; room query: {}
    tried       the seen ids a goto in the history already went to (without success)
    searched    sorted ids searched so far: rooms (search_room), or objects (search_object) on the object map
    unsearched  the graph's rooms not searched yet, in region order ([] on the object map)
    likely      the room a search_room goes to (the unsearched room whose label makes the target likeliest)
    near        the object a search_object goes to (of the furniture class the target is likeliest next to)

The rows:

- ``expert``: the teacher. It decides from what its prompt shows only (the graph with its labels and locations,
  the robot's cell, the rooms searched, the frontiers left, the history): goto the target when the graph has it;
  else search_room the nearest unsearched room whose label makes the target at least ``search_ratio`` times
  likelier than the average room type does (ours: the paper's planner reasons the same way in words); else,
  with no frontier left, the likeliest unsearched room; else explore_globally(). On the flat object map it
  teaches ``object_map_rule``.
- ``oracle``: ``truth["full_graph"]`` (the SceneGraph of the whole house) and ``truth["distance"]`` ({object id:
  moves from the agent to it on the true map}): it goes to the nearest target instance at once. Its answer's
  claims hold on the full graph, so check it with a PlannerView whose graph is the full one.
- ``frontier_search``: the paper's Frontier-Search: explore_globally() and nothing else (no labels, no goto);
  the episode checks its object map for the target once its time is up (:mod:`pipeline.kinds.scene.episode`).
- ``goto_if_seen`` (a control: the simplest rule that could pass): explore until the target is in the graph,
  then go to it; a room query is answered with the rooms' prior labels.
- ``object_map_rule`` (scripted, ours): a rule on the flat object map: goto the target when seen; else
  search_object the nearest unsearched object of the furniture class the target is likeliest next to (the grid
  vocabulary's ``near`` weights); else explore. The paper's Object-Map-Search is the same planner as
  OrionNav's on the flat map: a model row with ``scene.graph=objects``.
- ``random_valid`` (a control): a uniformly random command that the graph makes valid (every goto, every
  search_room, explore_globally()); its rooms are labelled at random. ``truth["rng"]`` draws it.

The room prior P(class | room type) is ``pipeline.kinds.scene.labels.ROOM_PRIOR`` (imported when first needed);
the furniture a small object stands next to is the grid vocabulary's ``near`` weights.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field, replace

from pipeline.kinds.scene.commands import ORION, Command, CommandError, parse_command
from pipeline.kinds.scene.graph import SceneGraph
from pipeline.worlds.vocabulary import SMALL_OBJECTS

GRAPH_KINDS = ("rooms", "objects")
POLICIES = ("expert", "oracle", "frontier_search", "goto_if_seen", "object_map_rule", "random_valid")
SEARCH_RATIO = 1.5  # the expert's default scene.search_ratio
EXPLORE = Command("explore_globally")


@dataclass
class PlannerView:
    """What a planner call sees. ``query``: the episode spec's query dict (``kind``, ``target``, ``instruction``).
    ``searched``: room ids searched (search_room), or on the object map object ids searched (search_object);
    the history's search commands count too. ``agent``: the agent's (col, row) when the caller gives it (the
    object-map rule's 'nearest'); ``allowed``: the primitives the planner may use. ``frontiers``: the frontiers
    left on the map (the prompt shows their count; ``explored_all`` is none left). ``search_ratio``: the
    expert's threshold (``scene.search_ratio``)."""

    query: dict
    graph: SceneGraph
    history: list[str]
    feedback: str | None
    searched: set[str]
    explored_all: bool
    allowed: tuple[str, ...] = ORION
    graph_kind: str = "rooms"
    agent: tuple[float, float] | None = None
    frontiers: int = 0
    search_ratio: float = SEARCH_RATIO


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


def likelihood_ratio(label: str, target: str) -> float:
    """How many times likelier the label makes the target than the average room type does (0: unknown label)."""
    prior = room_prior()
    mean = sum(row.get(target, 0.0) for row in prior.values()) / max(1, len(prior))
    return likelihood(label, target) / mean if mean > 0 else 0.0


def nearest(graph: SceneGraph, nodes: Iterable[str], agent) -> str | None:
    """The node whose location is nearest the agent (Euclidean; the first when ``agent`` is None or on ties)."""
    nodes = list(nodes)
    if not nodes:
        return None
    if agent is None:
        return nodes[0]
    return min(nodes, key=lambda n: math.dist(graph.location(n), agent))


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
def search_rank(view: PlannerView, room: str, target: str) -> tuple[int, float]:
    """How the expert orders the rooms to search, lowest first: those whose label makes the target at least
    ``view.search_ratio`` times likelier than the average room type, nearest the agent first (``(0, distance)``;
    0 without an agent); then the others, likeliest first (``(1, -P(target | label))``)."""
    label = view.graph.label(room)
    if likelihood_ratio(label, target) >= view.search_ratio:
        return 0, math.dist(view.graph.location(room), view.agent) if view.agent is not None else 0.0
    return 1, -likelihood(label, target)


def search_choice(view: PlannerView, facts: dict) -> str | None:
    """The room the expert searches (None: it explores): the best unsearched room by :func:`search_rank` (region
    order breaks ties) when its label clears ``view.search_ratio``, or with no frontier left."""
    if facts["query"] != "object" or not facts["unsearched"]:
        return None
    best = min(facts["unsearched"], key=lambda r: search_rank(view, r, facts["target"]))
    return best if search_rank(view, best, facts["target"])[0] == 0 or view.explored_all else None


def expert(view: PlannerView, truth: dict | None = None) -> Decision:
    """The teacher, from its prompt alone (the module's docstring): goto the target when the graph has it (the
    nearest not visited yet; for a room query a room of that label); else search_room :func:`search_choice`;
    else explore_globally(). On the flat object map (no rooms to search) it teaches :func:`object_map_rule`."""
    if view.graph_kind == "objects":
        d = object_map_rule(view)
        return Decision(d.command, {**d.facts, "policy": "expert"})
    facts = observe(view)
    untried = _untried(facts)
    if untried:
        return _decide("expert", facts, goto_command(facts, nearest(view_graph(view), untried, view.agent)))
    room = search_choice(view, facts)
    if room is not None:
        facts["likely"] = room
        return _decide("expert", facts, Command("search_room", (room,)))
    return _decide("expert", facts, EXPLORE)


def oracle(view: PlannerView, truth: dict) -> Decision:
    """The true map: reads the whole house's graph (truth['full_graph']) and goes to the nearest target instance
    by truth['distance'] (explore_globally() only when even the true map lacks it, or every instance was
    visited)."""
    full = truth.get("full_graph") if truth else None
    if not isinstance(full, SceneGraph):
        raise ValueError("oracle needs truth['full_graph'], the SceneGraph of the whole house")  # noqa: TRY004 (the documented error is ValueError)
    facts = observe(replace(view, graph=full, graph_kind="rooms"))
    facts["graph"] = "full"
    distance = truth.get("distance") or {}
    untried = sorted(_untried(facts), key=lambda o: (distance.get(o, math.inf), facts["seen"].index(o)))
    return _decide("oracle", facts, goto_command(facts, untried[0]) if untried else EXPLORE)


def frontier_search(view: PlannerView, truth: dict | None = None) -> Decision:
    """Frontier-Search as the paper runs it: explore_globally(), always (the map is checked afterwards)."""
    return _decide("frontier_search", observe(view), EXPLORE)


def goto_if_seen(view: PlannerView, truth: dict | None = None) -> Decision:
    """The control rule: explore_globally() until the target is in the graph, then goto it."""
    facts = observe(view)
    untried = _untried(facts)
    return _decide("goto_if_seen", facts, goto_command(facts, untried[0]) if untried else EXPLORE)


def object_map_rule(view: PlannerView, truth: dict | None = None) -> Decision:
    """A scripted rule on the flat object map (no rooms): goto(target) when seen; else search_object(the nearest
    unsearched object of the furniture class the target is likeliest next to); else explore_globally(). A room
    query has no rooms to go to here: it explores."""
    flat = replace(view, graph_kind="objects")
    facts = observe(flat)
    untried = _untried(facts)
    if untried:
        return _decide("object_map_rule", facts, goto_command(facts, untried[0]))
    if facts["query"] == "object":
        obj = near_choice(view_graph(flat), facts["target"], set(facts["searched"]), view.agent)
        if obj is not None:
            facts["near"] = obj
            return _decide("object_map_rule", facts, Command("search_object", (obj,)))
    return _decide("object_map_rule", facts, EXPLORE)


def valid_commands(view: PlannerView) -> list[Command]:
    """Every command the view's graph makes valid: goto each room and each object (in its room), search_room each
    room (search_object each object on the flat map), and explore_globally()."""
    graph = view_graph(view)
    out = [EXPLORE]
    for o in graph.objects():
        room = graph.room_of(o) if view.graph_kind == "rooms" else None
        out.append(Command("goto", (room, o) if room else (o,)))
        if view.graph_kind == "objects":
            out.append(Command("search_object", (o,)))
    if view.graph_kind == "rooms":
        for r in graph.rooms():
            out += [Command("goto", (r,)), Command("search_room", (r,))]
    return out


def random_valid(view: PlannerView, truth: dict) -> Decision:
    """The control: a uniformly random valid command (truth['rng'], a random.Random, draws it)."""
    rng = (truth or {}).get("rng")
    if rng is None:
        raise ValueError("random_valid needs truth['rng'], the episode's random.Random")
    options = valid_commands(view)
    return _decide("random_valid", observe(view), options[rng.randrange(len(options))])


REGISTRY = {
    "expert": expert,
    "oracle": oracle,
    "frontier_search": frontier_search,
    "goto_if_seen": goto_if_seen,
    "object_map_rule": object_map_rule,
    "random_valid": random_valid,
}


def get(name: str):
    """The policy function called ``name``; ValueError listing the known ones."""
    if name not in REGISTRY:
        raise ValueError(f"scene planner policy {name!r} unknown: expected one of {POLICIES}")
    return REGISTRY[name]
