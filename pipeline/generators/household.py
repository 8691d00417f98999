"""Generators for the paper's three unseen task families (PLAN2EVOLVE B.2.1, B.2.2).

- :func:`prepare_experiment`: fetch lab equipment from storage furniture and set
  it up (on the platform surface or stacked on other equipment) on the
  experiment platform (``domains/prepare_experiment``);
- :func:`reorganize_room`: put household items at their designated furniture
  and pack some into containers, which end closed (``domains/reorganize_room``);
- :func:`machine_parts_assembly`: collect parts piled across the factory and
  assemble each product at its station in the required order
  (``domains/machine_parts_assembly``).

All three share blocksworld's pick-up / put-down / stack / unstack with the
furniture the single robot stands at, plus ``move`` between furniture. Object
and furniture names come from ``family.vocabulary`` (``objects`` and
``furniture``) through :func:`pddl_name`; when a list runs out, names repeat
with a numeric suffix (``beakers-2``). ``size`` is the number of items or parts
the robot has to handle; an optimal plan takes about three to four steps per
item (move, pick, move, place), a little more for items buried under others.

Every goal is built from a reachable target state (all actions but assembly
are reversible, and assembly follows the parts' order), so every problem is
solvable, and the goal always has an atom that is false initially. Output
depends only on ``rng``: nothing iterates over a set or a hash.
"""

from __future__ import annotations

import hashlib
import random
import re
from typing import Iterable, Sequence

from pipeline.generators import Draft, pddl_name

Pile = tuple[str, list[str]]  # (furniture, items bottom to top)

# Household objects that hold other objects: the containers of reorganize_room.
CONTAINER_WORDS = re.compile(r"(box|boxes|bin|bins|basket|baskets|hamper|crate|bag|case|bucket|organizer)$")


# ---- names ----------------------------------------------------------------------------------
def vocabulary_names(values: Iterable[str]) -> list[str]:
    """Vocabulary entries as PDDL names, duplicates (after conversion) dropped, order kept."""
    return list(dict.fromkeys(pddl_name(v) for v in values))


def draw_names(rng: random.Random, pool: Sequence[str], k: int, taken: set[str] | None = None) -> list[str]:
    """``k`` distinct names from ``pool`` in random order; once it runs out, ``name-2``, ``name-3``..."""
    taken = set() if taken is None else taken
    if k > 0 and not pool:
        raise ValueError("the family's vocabulary list is empty")
    out: list[str] = []
    round_ = 1
    while len(out) < k:
        order = list(pool)
        rng.shuffle(order)
        for name in order:
            cand = name if round_ == 1 else f"{name}-{round_}"
            if cand not in taken:
                taken.add(cand)
                out.append(cand)
                if len(out) == k:
                    break
        round_ += 1
    return out


def _vocab(family, key: str) -> list[str]:
    vocab = getattr(family, "vocabulary", None) or {}
    names = vocabulary_names(vocab.get(key) or [])
    if not names:
        raise ValueError(f"family '{getattr(family, 'name', '?')}' has no vocabulary.{key} to draw names from")
    return names


def _furniture_and_objects(family) -> tuple[list[str], list[str]]:
    furniture = _vocab(family, "furniture")
    objects = [n for n in _vocab(family, "objects") if n not in set(furniture)]
    return furniture, objects


# ---- states ---------------------------------------------------------------------------------
def random_piles(rng: random.Random, items: Sequence[str], furniture: Sequence[str], max_height: int = 3) -> list[Pile]:
    """Spread the items over the furniture as piles (stacks) of at most ``max_height``."""
    order = list(items)
    rng.shuffle(order)
    piles: list[Pile] = []
    for item in order:
        open_piles = [p for p in piles if len(p[1]) < max_height]
        if open_piles and rng.random() < 0.45:
            rng.choice(open_piles)[1].append(item)
        else:
            piles.append((rng.choice(list(furniture)), [item]))
    return piles


def pile_atoms(piles: Sequence[Pile]) -> list[str]:
    atoms = []
    for furn, stack in piles:
        atoms.append(f"(on-furniture {stack[0]} {furn})")
        atoms += [f"(on {up} {down})" for down, up in zip(stack, stack[1:])]
    return atoms


def tops(piles: Sequence[Pile]) -> list[str]:
    return [stack[-1] for _, stack in piles]


def random_towers(rng: random.Random, items: Sequence[str], max_height: int) -> list[list[str]]:
    """Cut the items (in random order) into towers of 1..max_height."""
    order = list(items)
    rng.shuffle(order)
    towers: list[list[str]] = []
    for item in order:
        if towers and len(towers[-1]) < max_height and rng.random() < 0.5:
            towers[-1].append(item)
        else:
            towers.append([item])
    return towers


def problem_text(name: str, domain: str, objects: dict[str, list[str]], init: list[str], goal: list[str]) -> str:
    decl = "\n".join(f"    {' '.join(names)} - {typ}" for typ, names in objects.items() if names)
    init_text = "\n".join(f"    {a}" for a in init)
    goal_text = "\n".join(f"      {a}" for a in goal)
    return (
        f"(define (problem {name})\n  (:domain {domain})\n  (:objects\n{decl})\n"
        f"  (:init\n{init_text})\n  (:goal (and\n{goal_text})))\n"
    )


def _name(prefix: str, size: int, parts: Sequence[str]) -> str:
    digest = hashlib.sha1("\n".join(parts).encode()).hexdigest()[:8]
    return f"{prefix}-{size}-{digest}"


def _draft(prefix, domain, size, task_type, objects, init, goal, meta) -> Draft:
    name = _name(prefix, size, init + ["|"] + goal)
    return Draft(problem=problem_text(name, domain, objects, init, goal), task_type=task_type, size=size, meta=meta)


# ---- prepare_experiment -----------------------------------------------------------------------
def prepare_experiment(rng: random.Random, size: int, task_type: str, family) -> Draft:
    """``size`` pieces of equipment to fetch from storage and set up on the platform.

    Init: the required equipment plus a few distractors in piles on 2-4 storage
    furniture (a distractor may also stand on the platform); the robot at a
    random furniture. Goal: the required equipment on the platform as a layout
    of small towers (``(on-furniture base platform)``, ``(on up down)``); with
    task type ``fetch`` every piece stands on the platform surface itself.
    """
    k = max(1, int(size))
    furniture_pool, object_pool = _furniture_and_objects(family)
    n_storage = min(4, 2 + k // 6)
    furniture = draw_names(rng, furniture_pool, 1 + n_storage)
    platform, storage = furniture[0], furniture[1:]
    n_extra = rng.randint(0, 1 + k // 4)
    equipment = draw_names(rng, object_pool, k + n_extra)
    required, extra = equipment[:k], equipment[k:]

    piles = random_piles(rng, required + extra[: max(0, len(extra) - 1)], storage)
    if extra:  # the last distractor: on the platform or in storage
        piles.append((rng.choice([platform] + storage), [extra[-1]]))
    init = ["(hand-empty)"] + pile_atoms(piles) + [f"(clear {x})" for x in tops(piles)]

    height = 1 if task_type == "fetch" else rng.choice([2, 3])
    layout = random_towers(rng, required, height)
    goal = []
    for tower in layout:
        goal.append(f"(on-furniture {tower[0]} {platform})")
        goal += [f"(on {up} {down})" for down, up in zip(tower, tower[1:])]
    objects = {"equipment": equipment, "furniture": furniture}
    meta = {"platform": platform, "equipment": len(equipment), "required": k, "furniture": len(furniture)}
    return _draft("prepare-experiment", "prepare-experiment", k, task_type, objects, init, goal, meta)


# ---- reorganize_room --------------------------------------------------------------------------
def reorganize_room(rng: random.Random, size: int, task_type: str, family) -> Draft:
    """``size`` household items to put at their designated places or pack.

    Task types: ``tidy`` (every item goes to a designated furniture), ``pack``
    (every item goes into a designated container), ``mixed`` (either; the
    default). Containers (vocabulary objects named like a box, bin, basket,
    bag, crate, case, ...) have designated furniture too and must end closed
    when something is packed in them. Init: items and containers in piles over
    the furniture, containers open (only on top of a pile) or closed, in
    ``mixed`` some items packed in the wrong container. Each item's designated
    place differs from where it starts.
    """
    k = max(1, int(size))
    kind = task_type or "mixed"
    furniture_pool, object_pool = _furniture_and_objects(family)
    container_pool = [n for n in object_pool if CONTAINER_WORDS.search(n)]
    thing_pool = [n for n in object_pool if not CONTAINER_WORDS.search(n)]

    if kind == "tidy":
        packed = [False] * k
    elif kind == "pack":
        packed = [True] * k
    else:
        packed = [rng.random() < 0.4 for _ in range(k)]
    n_packed = sum(packed)
    n_cont = 0 if n_packed == 0 else max(1, min(3, (n_packed + 2) // 3))
    if kind == "tidy" and rng.random() < 0.5:
        n_cont = 1  # a closed container that only has to be put in its place
    n_furn = min(5, 3 + k // 6)

    taken: set[str] = set()
    furniture = draw_names(rng, furniture_pool, n_furn, taken)
    containers = draw_names(rng, container_pool, n_cont, taken)
    things = draw_names(rng, thing_pool, k, taken)

    # Initial state: some items (mixed only) start packed in a container.
    start_in: dict[str, str] = {}
    if kind == "mixed" and containers:
        for t, pack in zip(things, packed):
            # An item to be packed starts in a container only if another one can take it.
            if rng.random() < 0.2 and (not pack or len(containers) > 1):
                start_in[t] = rng.choice(containers)
    loose = [t for t in things if t not in start_in]
    piles = random_piles(rng, loose + containers, furniture)
    where = {x: f for f, stack in piles for x in stack}
    is_open = {c: False for c in containers}
    for _, stack in piles:
        if stack[-1] in is_open and rng.random() < 0.5:
            is_open[stack[-1]] = True
    init = ["(hand-empty)"] + pile_atoms(piles)
    init += [f"(clear {x})" for x in tops(piles) if not is_open.get(x)]
    init += [f"(in {t} {c})" for t, c in start_in.items()]
    init += [f"({'open' if is_open[c] else 'closed'} {c})" for c in containers]

    # Goal: a designated place for every item and container.
    goal = []
    filled: list[str] = []
    for t, pack in zip(things, packed):
        if pack:
            choices = [c for c in containers if c != start_in.get(t)]
            c = rng.choice(choices)
            goal.append(f"(in {t} {c})")
            if c not in filled:
                filled.append(c)
        else:
            choices = [f for f in furniture if t in start_in or f != where[t]]
            goal.append(f"(on-furniture {t} {rng.choice(choices)})")
    for c in containers:
        goal.append(f"(on-furniture {c} {rng.choice(furniture)})")
        if c in filled:
            goal.append(f"(closed {c})")
    objects = {"thing": things, "container": containers, "furniture": furniture}
    meta = {"things": k, "packed": n_packed, "containers": n_cont, "furniture": n_furn}
    return _draft("reorganize-room", "reorganize-room", k, kind, objects, init, goal, meta)


# ---- machine_parts_assembly ---------------------------------------------------------------------
def machine_parts_assembly(rng: random.Random, size: int, task_type: str, family) -> Draft:
    """``size`` parts to collect and assemble, split over one to three products.

    Each product has an assembly station (a furniture) and an order of parts:
    ``(base-part p1 station)``, ``(next-part p1 p2)``, ... Init: the parts and
    some other stock (items that only get in the way) piled in random order on
    2-4 storage furniture, so a part may lie under a later one. Goal: every
    part ``(assembled ...)``. Task type ``single`` makes one product, ``multi``
    two or three (from two parts on), anything else draws the number.
    """
    k = max(1, int(size))
    furniture_pool, object_pool = _furniture_and_objects(family)
    n_prod = 1
    if task_type == "multi" and k >= 2:
        n_prod = 2 if k < 8 or rng.random() < 0.6 else 3
    elif task_type != "single":
        if k >= 6 and rng.random() < 0.5:
            n_prod += 1
        if k >= 12 and rng.random() < 0.3:
            n_prod += 1
    n_storage = min(4, 2 + k // 8)
    furniture = draw_names(rng, furniture_pool, n_prod + n_storage)
    stations, storage = furniture[:n_prod], furniture[n_prod:]
    n_stock = rng.randint(0, k // 3)
    names = draw_names(rng, object_pool, k + n_stock)
    parts, stock = names[:k], names[k:]

    # Cut the parts (already in random order) into n_prod chains.
    cuts = sorted(rng.sample(range(1, k), n_prod - 1)) if n_prod > 1 else []
    chains = [parts[a:b] for a, b in zip([0] + cuts, cuts + [k])]

    piles = random_piles(rng, parts + stock, storage)
    init = ["(hand-empty)"] + pile_atoms(piles) + [f"(clear {x})" for x in tops(piles)]
    for chain, station in zip(chains, stations):
        init.append(f"(base-part {chain[0]} {station})")
        init += [f"(next-part {a} {b})" for a, b in zip(chain, chain[1:])]
    goal = [f"(assembled {p})" for p in parts]
    objects = {"part": parts, "item": stock, "furniture": furniture}
    meta = {"parts": k, "products": n_prod, "stock": n_stock, "furniture": len(furniture)}
    return _draft("machine-parts-assembly", "machine-parts-assembly", k, task_type, objects, init, goal, meta)
