"""The planner answers the models are trained on, their checker, and worse answers for preference pairs.

An answer is a reasoning part made of claims about the graph, templated from ``Decision.facts``
(:mod:`pipeline.kinds.scene.policies`), then one ``Command: <call>`` line. ``paper`` format (for pretrained
LLMs)::

    Reasoning:
    - Objects of class mug in the scene graph: mug-1 in kitchen-1.
    - Rooms searched: none.
    - Rooms not searched yet: kitchen-1, office-1.
    - So I go to mug-1 in kitchen-1.
    Command: goto(kitchen-1, mug-1)

``compact`` format (a tiny model trained from scratch: a few tokens a claim)::

    seen mug-1@kitchen-1
    searched none
    open kitchen-1,office-1
    Command: goto(kitchen-1, mug-1)

The claims: what the graph has of the target (``seen``; an object in no room is ``in no room`` / ``@-``; a room
query lists the rooms with that label), the targets already visited without success (``tried``, only when there
are some), the rooms (object map: objects) searched, the rooms not searched yet (scene graph only), the room a
search_room goes to and why (``likely``: of the unsearched rooms, its label makes the target likeliest by the
room prior), the object a search_object goes to (``near``). :func:`check_answer` reads every claim back and
compares it with the view (a claim missing, unknown, repeated or false is a problem), then checks the command
runs on the graph and follows from the claims (a known target is gone to; a search goes to the claimed room).
"""

from __future__ import annotations

import math
import random
import re

from pipeline.kinds.scene.commands import Command, CommandError, diagnose, parse_answer
from pipeline.kinds.scene.policies import (
    EXPLORE,
    Decision,
    PlannerView,
    expert,
    goto_command,
    likeliest_room,
    likelihood,
    near_choice,
    near_weights,
    observe,
    search_choice,
    search_rank,
    view_graph,
)

FORMATS = ("paper", "compact")
CLAIMS = ("seen", "tried", "searched", "unsearched", "likely", "near", "so")
REJECTED_KINDS = (
    "known elsewhere",
    "explore when known",
    "wrong room",
    "false unseen",
    "wrong label",
    "explore instead of search",
    "searched again",
    "search without it",
    "goto non-target",
)


def _check_fmt(fmt: str) -> str:
    if fmt not in FORMATS:
        raise ValueError(f"scene answer format {fmt!r} unknown: expected one of {FORMATS}")
    return fmt


def _list(ids, sep: str = ", ") -> str:
    return sep.join(ids) if ids else "none"


def _unlist(text: str, sep: str = ",") -> list[str]:
    text = text.strip()
    return [] if text == "none" else [t.strip() for t in text.split(sep)]


def _things(facts: dict) -> str:
    return "Objects" if facts["graph"] == "objects" else "Rooms"


def _paper_claims(facts: dict, command: Command) -> list[str]:
    t = facts["target"]
    if facts["query"] == "object":
        seen = [f"{o} in {facts['seen_in'].get(o) or 'no room'}" for o in facts["seen"]]
        lines = [f"Objects of class {t} in the scene graph: {_list(seen)}."]
    else:
        lines = [f"Rooms labelled {t} in the scene graph: {_list(facts['seen'])}."]
    if facts["tried"]:
        lines.append(f"Already visited without success: {_list(facts['tried'])}.")
    lines.append(f"{_things(facts)} searched: {_list(facts['searched'])}.")
    if facts["graph"] != "objects":
        lines.append(f"Rooms not searched yet: {_list(facts['unsearched'])}.")
    if facts.get("likely"):
        r = facts["likely"]
        lines.append(f"Of the rooms not searched yet, a {t} is likeliest in {r}.")
    if facts.get("near"):
        lines.append(f"A {t} is likeliest next to {facts['near']}, not searched yet.")
    lines.append(_so(command))
    return lines


def _so(command: Command) -> str:
    a = command.args
    if command.name == "goto":
        return f"So I go to {a[1]} in {a[0]}." if len(a) == 2 else f"So I go to {a[0]}."
    if command.name in ("search_room", "search_object"):
        return f"So I search {a[0]}." if a else "So I search."
    return "So I explore to find new rooms and objects."


def _compact_claims(facts: dict) -> list[str]:
    if facts["query"] == "object":
        seen = [f"{o}@{facts['seen_in'].get(o) or '-'}" for o in facts["seen"]]
    else:
        seen = list(facts["seen"])
    lines = [f"seen {_list(seen, ',')}"]
    if facts["tried"]:
        lines.append(f"tried {_list(facts['tried'], ',')}")
    lines.append(f"searched {_list(facts['searched'], ',')}")
    if facts["graph"] != "objects":
        lines.append(f"open {_list(facts['unsearched'], ',')}")
    if facts.get("likely"):
        lines.append(f"likely {facts['likely']}")
    if facts.get("near"):
        lines.append(f"near {facts['near']}")
    return lines


def answer_text(decision: Decision, fmt: str = "paper") -> str:
    """The answer a planner call is trained on: the claims of ``decision.facts`` and the command line."""
    _check_fmt(fmt)
    f, c = decision.facts, decision.command
    if fmt == "paper":
        return "Reasoning:\n" + "\n".join(f"- {line}" for line in _paper_claims(f, c)) + f"\nCommand: {c.text()}"
    return "\n".join(_compact_claims(f)) + f"\nCommand: {c.text()}"


# ---- reading claims back --------------------------------------------------------------------------------
_ID = r"[A-Za-z][A-Za-z0-9 _]*-[1-9]\d*"
_PAPER = {
    "seen": re.compile(r"^(?:Objects of class|Rooms labelled) (?P<target>.+?) in the scene graph: (?P<v>.+)\.$"),
    "tried": re.compile(r"^Already visited without success: (?P<v>.+)\.$"),
    "searched": re.compile(r"^(?:Rooms|Objects) searched: (?P<v>.+)\.$"),
    "unsearched": re.compile(r"^Rooms not searched yet: (?P<v>.+)\.$"),
    "likely": re.compile(r"^Of the rooms not searched yet, an? (?P<target>.+?) is likeliest in (?P<v>" + _ID + r")\.$"),
    "near": re.compile(r"^An? (?P<target>.+?) is likeliest next to (?P<v>" + _ID + r"), not searched yet\.$"),
    "so": re.compile(r"^So I (?P<v>go to .+|search .+|explore to find new rooms and objects)\.$"),
}
_COMPACT = {
    "seen": re.compile(r"^seen (?P<v>.+)$"),
    "tried": re.compile(r"^tried (?P<v>.+)$"),
    "searched": re.compile(r"^searched (?P<v>.+)$"),
    "unsearched": re.compile(r"^open (?P<v>.+)$"),
    "likely": re.compile(r"^likely (?P<v>" + _ID + r")$"),
    "near": re.compile(r"^near (?P<v>" + _ID + r")$"),
}
_PAPER_SEEN = re.compile(r"^(?P<o>" + _ID + r") in (?P<r>no room|" + _ID + r")$")
_COMPACT_SEEN = re.compile(r"^(?P<o>" + _ID + r")@(?P<r>-|" + _ID + r")$")


def detect_format(text: str) -> str:
    return "paper" if text.lstrip().startswith("Reasoning:") else "compact"


def _read_claims(reasoning: str, fmt: str, problems: list[str]) -> dict[str, re.Match]:
    patterns = _PAPER if fmt == "paper" else _COMPACT
    claims: dict[str, re.Match] = {}
    for raw in reasoning.splitlines():
        line = raw.strip()
        if fmt == "paper":
            line = line.removeprefix("- ").strip()
        if not line:
            continue
        for name, pattern in patterns.items():
            m = pattern.match(line)
            if m:
                if name in claims:
                    problems.append(f"claim '{name}' given twice")
                claims[name] = m
                break
        else:
            problems.append(f"unrecognised claim {line!r}")
    return claims


def _read_seen(m: re.Match, facts: dict, fmt: str) -> tuple[list[str], dict] | None:
    """(ids, rooms) an answer's seen claim lists; None when unreadable."""
    items = _unlist(m["v"], ", " if fmt == "paper" else ",")
    if facts["query"] == "room":
        return items, {}
    pattern = _PAPER_SEEN if fmt == "paper" else _COMPACT_SEEN
    ids, rooms = [], {}
    for item in items:
        sm = pattern.match(item)
        if not sm:
            return None
        room = None if sm["r"] in ("no room", "-") else sm["r"]
        ids.append(sm["o"])
        rooms[sm["o"]] = room
    return ids, rooms


def check_answer(text: str, view: PlannerView, fmt: str | None = None) -> str | None:
    """None when every claim of the answer is true of the view and the command follows; else the problems
    ("; "-joined). ``fmt`` None: told from the text (a ``Reasoning:`` start is the paper format)."""
    fmt = _check_fmt(fmt) if fmt else detect_format(text)
    try:
        reasoning, command = parse_answer(text)
    except CommandError as e:
        return f"command: {e}"
    facts = observe(view)
    graph = view_graph(view)
    problems: list[str] = []
    claims = _read_claims(reasoning, fmt, problems)
    target = facts["target"]
    for name, m in claims.items():
        if "target" in m.groupdict() and m["target"] != target:
            problems.append(f"claim '{name}' is about {m['target']!r}, the target is {target!r}")
    problems.extend(_claim_set_problems(set(claims), facts, command, view, fmt))
    problems.extend(_list_problems(claims, facts, fmt))
    if "likely" in claims:
        problems.extend(_likely_problems(claims["likely"]["v"], view, facts))
    if "near" in claims:
        problems.extend(_near_problems(claims["near"]["v"], graph, facts, view))
    if "so" in claims and claims["so"].group(0) != _so(command):
        problems.append(f"so: {claims['so'].group(0)!r} does not say what {command.text()} does")
    problems.extend(_check_command(command, claims, facts, view, graph))
    return "; ".join(problems) if problems else None


def _claim_set_problems(names: set[str], facts: dict, command: Command, view: PlannerView, fmt: str) -> list[str]:
    """The claims every answer has, and those it has exactly when they apply: the missing and the extra ones."""
    required = {"seen", "searched"} | ({"unsearched"} if view.graph_kind == "rooms" else set())
    required |= {"tried"} if facts["tried"] else set()
    required |= {"so"} if fmt == "paper" else set()
    required |= {"likely"} if command.name == "search_room" else set()
    required |= {"near"} if command.name == "search_object" else set()
    problems = [f"claim '{name}' missing" for name in sorted(required - names)]
    problems += [f"claim '{name}' does not apply here" for name in sorted(names - required - {"so"})]
    return problems


def _list_problems(claims: dict, facts: dict, fmt: str) -> list[str]:
    """The listing claims (seen, with the objects' rooms; tried, searched, unsearched) against the view."""
    problems = []
    sep = ", " if fmt == "paper" else ","
    if "seen" in claims:
        read = _read_seen(claims["seen"], facts, fmt)
        if read is None:
            problems.append(f"seen: unreadable {claims['seen']['v']!r}")
        elif sorted(read[0]) != sorted(facts["seen"]):
            problems.append(f"seen: says {read[0]}, the graph has {facts['seen']}")
        elif facts["query"] == "object" and read[1] != {o: facts["seen_in"][o] for o in read[0]}:
            problems.append(f"seen: rooms {read[1]}, the graph has {facts['seen_in']}")
    for name in ("tried", "searched", "unsearched"):
        if name in claims and sorted(_unlist(claims[name]["v"], sep)) != sorted(facts[name]):
            problems.append(f"{name}: says {_unlist(claims[name]['v'], sep)}, the view has {facts[name]}")
    return problems


def _likely_problems(r: str, view: PlannerView, facts: dict) -> list[str]:
    """The room claimed to be searched: an unsearched one, as good as the expert's choice by
    :func:`~pipeline.kinds.scene.policies.search_rank` (a tie is no problem)."""
    target, graph = facts["target"], view.graph
    if r not in facts["unsearched"]:
        return [f"likely: {r} is not an unsearched room"]
    best = search_choice(view, facts)
    if best is None or search_rank(view, r, target) <= search_rank(view, best, target):
        return []
    if search_rank(view, r, target)[0] == 0:  # both make it likely: the claimed one is farther
        return [f"likely: {best} is nearer than {r} and as likely to hold a {target}"]
    if likelihood(graph.label(r), target) < likelihood(graph.label(best), target):
        return [f"likely: {r}'s label {graph.label(r)!r} makes a {target} less likely than {best}'s"]
    return [f"likely: {r}'s label {graph.label(r)!r} does not make a {target} likely, {best}'s does"]


def _near_problems(o: str, graph, facts: dict, view: PlannerView) -> list[str]:
    """The object claimed the target likeliest stands next to: unsearched, of a class it stands by, the likeliest
    and nearest such."""
    target = facts["target"]
    best = near_choice(graph, target, set(facts["searched"]), view.agent)
    weights = near_weights(target)
    if not graph.has(o) or o in facts["searched"] or graph.label(o) not in weights:
        return [f"near: {o} is no unsearched object a {target} stands next to"]
    if best is not None and (
        weights[graph.label(o)] < weights[graph.label(best)]
        or (
            view.agent is not None
            and math.dist(graph.location(o), view.agent) > math.dist(graph.location(best), view.agent)
        )
    ):
        return [f"near: {best} is the likelier or nearer choice than {o}"]
    return []


def _check_command(command: Command, claims: dict, facts: dict, view: PlannerView, graph) -> list[str]:
    found = diagnose(command, graph, view.allowed)
    if found:
        return [f"command: {found[1]}"]
    untried = [s for s in facts["seen"] if s not in facts["tried"]]
    if command.name == "goto":
        dest = command.args[-1]
        if dest not in facts["seen"]:
            return [f"command: {dest} is not a {facts['target']}"]
        if dest in facts["tried"]:
            return [f"command: {dest} was visited already without success"]
        return []
    if untried:
        return [f"command: {untried[0]} is in the graph, but the command does not go to it"]
    if command.name == "search_room" and "likely" in claims and command.args[0] != claims["likely"]["v"]:
        return [f"command: searches {command.args[0]}, the claims point to {claims['likely']['v']}"]
    if command.name == "search_object" and "near" in claims and command.args[0] != claims["near"]["v"]:
        return [f"command: searches {command.args[0]}, the claims point to {claims['near']['v']}"]
    return []


# ---- worse answers ------------------------------------------------------------------------------------
def _text(facts: dict, command: Command, fmt: str, **changes) -> str:
    return answer_text(Decision(command, {**facts, "likely": None, "near": None, **changes}), fmt)


def rejected_answers(view: PlannerView, truth: dict, rng: random.Random, fmt: str = "paper") -> list[tuple[str, str]]:
    """Worse answers than the expert's for this view, each (text, why): ``why`` starts with its kind
    (REJECTED_KINDS) and says what makes it worse. Most have a false claim or a command the claims do not
    support (check_answer refuses them); ``explore instead of search`` and ``search without it`` state true
    claims and are worse by the truth (the target is, or is not, in an unsearched room the graph has)."""
    _check_fmt(fmt)
    best = expert(view, truth)
    facts = {k: v for k, v in best.facts.items() if k != "policy"}
    graph = view_graph(view)
    t = facts["target"]
    out: list[tuple[str, str]] = []
    untried = [s for s in facts["seen"] if s not in facts["tried"]]
    targets = set(truth.get("target_rooms") or [])
    of_region = truth.get("room_of_region") or {}
    others = list(facts["unsearched"])
    if untried:
        dest = untried[0]
        home = facts["seen_in"].get(dest) if facts["query"] == "object" else dest
        elsewhere = [r for r in others if r != home]
        if elsewhere:
            r = rng.choice(elsewhere)
            out.append(
                (
                    _text(facts, Command("search_room", (r,)), fmt, likely=r),
                    f"known elsewhere: searches {r} while {dest} is known"
                    + (f" in {home}" if home and home != dest else ""),
                )
            )
        out.append((_text(facts, EXPLORE, fmt), f"explore when known: explores while {dest} is in the graph"))
        if facts["query"] == "object":
            wrong = [r for r in graph.rooms() if r != home]
            if wrong:
                r = rng.choice(wrong)
                out.append(
                    (
                        _text(facts, Command("goto", (r, dest)), fmt),
                        f"wrong room: {dest} is in {home or 'no room'}, not {r}",
                    )
                )
            unseen = {**facts, "seen": [], "seen_in": {}, "tried": []}
            out.append((_text(unseen, EXPLORE, fmt), f"false unseen: claims no {t} is in the graph"))
        else:
            wrong = [r for r in graph.rooms() if graph.label(r) != t]
            if wrong:
                r = rng.choice(wrong)
                out.append(
                    (
                        _text(facts, Command("goto", (r,)), fmt),
                        f"wrong label: {r} is labelled {graph.label(r)}, not {t}",
                    )
                )
    elif best.command.name == "search_room":
        chosen = best.command.args[0]
        p = likelihood(graph.label(chosen), t)
        lower = [r for r in others if likelihood(graph.label(r), t) < p]
        if lower:
            r = rng.choice(lower)
            out.append(
                (
                    _text(facts, Command("search_room", (r,)), fmt, likely=r),
                    (
                        f"wrong label: {r}'s label ({graph.label(r)}) makes a {t} less likely than {chosen}'s "
                        f"({graph.label(chosen)})"
                    ),
                )
            )
        if any(of_region.get(r) in targets for r in others):
            out.append(
                (
                    _text(facts, EXPLORE, fmt),
                    f"explore instead of search: the {t} is in a room the graph has, not searched yet",
                )
            )
        if facts["searched"]:
            r = rng.choice(facts["searched"])
            out.append(
                (_text(facts, Command("search_room", (r,)), fmt, likely=r), f"searched again: {r} was searched already")
            )
    elif best.command.name == EXPLORE.name and others and facts["query"] == "object" and not view.explored_all:
        r = likeliest_room(graph, others, t)
        if not any(of_region.get(x) in targets for x in others):
            out.append(
                (
                    _text(facts, Command("search_room", (r,)), fmt, likely=r),
                    f"search without it: no room the graph has left to search holds a {t}",
                )
            )
    decoys = [o for o in graph.objects() if graph.label(o) != t] if facts["query"] == "object" else []
    if decoys:
        o = rng.choice(decoys)
        decoy_facts = {**facts, "seen_in": {**facts["seen_in"], o: graph.room_of(o)}}
        out.append(
            (
                _text(decoy_facts, goto_command(decoy_facts, o), fmt),
                f"goto non-target: {o} is a {graph.label(o)}, not a {t}",
            )
        )
    seen, unique = set(), []
    for text, why in out:
        if text not in seen:
            seen.add(text)
            unique.append((text, why))
    rng.shuffle(unique)
    return unique


def expert_answer(view: PlannerView, truth: dict, fmt: str = "paper") -> tuple[Decision, str]:
    """The expert's decision and its answer text (a training record's target)."""
    d = expert(view, truth)
    return d, answer_text(d, fmt)
