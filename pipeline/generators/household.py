"""Generators for the paper's three unseen task families (PLAN2EVOLVE B.2.1, B.2.2).

- :func:`prepare_experiment`: fetch lab equipment from storage furniture and set
  it up on the experiment platform as towers (``domains/prepare_experiment``);
- :func:`reorganize_room`: put household items at their designated furniture,
  on a container's lid or into containers, which end closed
  (``domains/reorganize_room``);
- :func:`machine_parts_assembly`: collect parts piled across the factory and
  assemble each product at its station in the required order
  (``domains/machine_parts_assembly``).

All three share blocksworld's pick-up / put-down / stack / unstack for a
single gripper, with the furniture an item is taken from or put on (every
furniture is in reach, as in the paper's example domain in B.6). Object and
furniture names come from ``family.vocabulary`` (``objects`` and
``furniture``) through :func:`pddl_name`; when a list runs out, names repeat
with a numeric suffix (``beakers-2``). ``size`` is the number of items or parts
the robot has to handle.

Interactions, at every size: a piece lying right on the one it must end above,
an item on the lid of the container it goes into, a part on one mounted before
it (each must be put aside once: :func:`tangle`); equipment in the way that
goes back on its pile; containers to open (their pile cleared first) and close,
containers that must move (closed first); the assembly order. So long problems
are not "every item moves once": :func:`trivial_bound` is that length, and
``benchmarks/household_difficulty.py`` measures the share of problems at it.

Optimal lengths. Fast Downward's A* with LM-cut proves them up to about ten
interacting items; beyond, it must expand every interleaving of the
independent items (LM-cut does not see a put-aside). So each draft carries a
certificate where it can: :func:`lower_bound` (the trivial bound plus two steps
per object :func:`handled_twice`, a proof that every plan is at least that long)
and :func:`constructive_plan` (a valid plan built Gupta & Nau style); when the
two meet, ``meta["optimal_length"]`` is the optimal length and
``meta["certified_plan"]`` a plan of that length (None otherwise; about 95% of
drafts at every size are certified). ``meta`` also has ``trivial_bound`` and
``lower_bound``.

Target state (``Draft.target``, the s_g of the paper's eqs. 9-10): every atom
that every goal-reaching plan ends in, on the target's predicates.
prepare_experiment and reorganize_room pin every movable object's place in the
goal (``on-furniture``, ``on``, ``in``; ``closed`` for every container in
reorganize_room), so the target is the goal itself, and nothing else of those
predicates can hold at the end (each object has exactly one place, none is
held). machine_parts_assembly's goal is ``assembled`` for every part; its
target adds where each is ``mounted`` (its product's station, forced by
``base-part``/``next-part``). Where stock ends is free, so ``on``/
``on-furniture`` are not target predicates there.

Every goal is built from a reachable target state (all actions but assembly
are reversible, and assembly follows the parts' order), so every problem is
solvable, and the goal always has an atom that is false initially. Output
depends only on ``rng``: nothing iterates over a set or a hash.
"""

from __future__ import annotations

import hashlib
import itertools
import random
import re
from collections.abc import Iterable, Sequence

from pipeline.generators import Draft, accepts, pddl_name

Atom = tuple[str, tuple[str, ...]]
Pile = tuple[str, list[str]]  # (furniture, items bottom to top)

# Chance that a pair (a piece and the one it must end on, a part and one mounted before it) starts with
# the upper one lying right on the lower one: it then has to be put aside once (see ``tangle``).
TANGLE_RATE = 0.35

# Household objects that hold other objects: the containers of reorganize_room.
CONTAINER_WORDS = re.compile(r"(box|boxes|bin|bins|basket|baskets|hamper|crate|bag|case|bucket|organizer)$")

# Never used as object names: PDDL's own words and the domains' type names.
RESERVED = frozenset({"object", "either", "and", "not", "equipment", "furniture", "item", "part", "thing", "container"})


# ---- names ----------------------------------------------------------------------------------
def vocabulary_names(values: Iterable[str]) -> list[str]:
    """Vocabulary entries as PDDL names, duplicates (after conversion) dropped, order kept."""
    return list(dict.fromkeys(pddl_name(v) for v in values))


def draw_names(rng: random.Random, pool: Sequence[str], k: int, taken: set[str] | None = None) -> list[str]:
    """``k`` distinct names from ``pool`` in random order, none in ``taken`` (which
    gets them); once the pool runs out, ``name-2``, then ``name-3``, ..."""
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
    names = [n for n in vocabulary_names(vocab.get(key) or []) if n not in RESERVED]
    if not names:
        raise ValueError(f"family '{getattr(family, 'name', '?')}' has no vocabulary.{key} to draw names from")
    return names


def _furniture_and_objects(family) -> tuple[list[str], list[str]]:
    furniture = _vocab(family, "furniture")
    taken = set(furniture)
    objects = [n for n in _vocab(family, "objects") if n not in taken]
    if not objects:
        raise ValueError(f"family '{getattr(family, 'name', '?')}': every vocabulary object is also a furniture name")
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


def pile_atoms(piles: Sequence[Pile]) -> list[Atom]:
    """``on-furniture`` and ``on`` atoms of the piles, then ``clear`` for each top."""
    atoms: list[Atom] = []
    for furn, stack in piles:
        atoms.append(("on-furniture", (stack[0], furn)))
        atoms += [("on", (up, down)) for down, up in itertools.pairwise(stack)]
    return atoms


def tops(piles: Sequence[Pile]) -> list[str]:
    return [stack[-1] for _, stack in piles]


def move_order(rng: random.Random, piles: Sequence[Pile]) -> list[str]:
    """A random order to clear the piles in: each step takes the top of a random pile."""
    stacks = [list(stack) for _, stack in piles]
    order = []
    while any(stacks):
        stack = rng.choice([s for s in stacks if s])
        order.append(stack.pop())
    return order


def sort_piles(piles: Sequence[Pile], rank: dict[str, int]) -> list[Pile]:
    """The same piles, each reordered so that the item with the lowest rank is on top."""
    return [(furn, sorted(stack, key=lambda x: -rank[x])) for furn, stack in piles]


def towers_in_order(rng: random.Random, order: Sequence[str], max_height: int) -> list[list[str]]:
    """Cut items into towers of at most ``max_height``; within a tower, items keep
    ``order`` (a tower's lower item comes earlier in it)."""
    towers: list[list[str]] = []
    for item in order:
        growable = [t for t in towers if len(t) < max_height]
        if growable and rng.random() < 0.5:
            rng.choice(growable).append(item)
        else:
            towers.append([item])
    return towers


# ---- output ---------------------------------------------------------------------------------
def _fmt(atom: Atom) -> str:
    pred, args = atom
    return f"({pred}{''.join(' ' + a for a in args)})"


def problem_text(name: str, domain: str, objects: dict[str, list[str]], init: list[Atom], goal: list[Atom]) -> str:
    """PDDL for a problem, one atom a line; ``objects`` maps each type to its objects."""
    decl = "\n".join(f"    {' '.join(names)} - {typ}" for typ, names in objects.items() if names)
    init_text = "\n".join(f"    {_fmt(a)}" for a in init)
    goal_text = "\n".join(f"      {_fmt(a)}" for a in goal)
    return (
        f"(define (problem {name})\n  (:domain {domain})\n  (:objects\n{decl})\n"
        f"  (:init\n{init_text})\n  (:goal (and\n{goal_text})))\n"
    )


def _draft(
    domain: str,
    size: int,
    task_type: str,
    objects: dict[str, list[str]],
    init: list[Atom],
    goal: list[Atom],
    meta: dict,
    target: list[Atom],
) -> Draft:
    digest = hashlib.sha1(repr((init, goal)).encode()).hexdigest()[:8]
    name = f"{domain}-{size}-{digest}"
    bound = lower_bound(init, goal)
    plan = constructive_plan(init, goal)
    certified = plan is not None and len(plan) == bound
    # optimal_length: proved by construction (a plan as long as a lower bound), None when not proved.
    meta = dict(
        meta,
        trivial_bound=trivial_bound(init, goal),
        lower_bound=bound,
        optimal_length=bound if certified else None,
        certified_plan=plan if certified else None,
    )
    return Draft(
        problem=problem_text(name, domain, objects, init, goal),
        task_type=task_type,
        size=size,
        meta=meta,
        objects={o: typ for typ, names in objects.items() for o in names},
        init=list(init),
        goal_pos=list(goal),
        target=sorted(target),
    )


# ---- interactions ---------------------------------------------------------------------------
def tangle(rng: random.Random, piles: list[Pile], pairs: Sequence[tuple[str, str]], rate: float) -> list[str]:
    """For each pair ``(lower, upper)`` (``upper`` must end above ``lower``), with chance ``rate`` move
    ``upper`` to lie right on ``lower`` in ``lower``'s pile: it then has to be put aside once, since it
    leaves before ``lower`` is in place and can only come back after. Returns the items moved."""
    moved: list[str] = []
    for lower, upper in pairs:
        if upper in moved or lower in moved or rng.random() >= rate:
            continue
        for _, stack in piles:
            if upper in stack:
                stack.remove(upper)
        for _, stack in piles:
            if lower in stack:
                stack.insert(stack.index(lower) + 1, upper)
        moved.append(upper)
    piles[:] = [p for p in piles if p[1]]
    return moved


def _position(piles: Sequence[Pile]) -> dict[str, Atom]:
    """Each piled object's position atom."""
    out: dict[str, Atom] = {}
    for furn, stack in piles:
        out[stack[0]] = ("on-furniture", (stack[0], furn))
        out.update({up: ("on", (up, down)) for down, up in itertools.pairwise(stack)})
    return out


# ---- prepare_experiment -----------------------------------------------------------------------
@accepts("fetch", "arrange")
def prepare_experiment(rng: random.Random, size: int, task_type: str, family) -> Draft:
    """``size`` pieces of equipment to fetch from storage and set up on the platform.

    Init: the required equipment in piles (up to three high) on 2-4 storage
    furniture, with other equipment under the piles, on its own, or on top of
    them (in the way). Goal, which is the full target: every piece's place. The
    required ones on the platform as towers (``on-furniture`` the platform, then
    ``on``): up to three high with task type ``arrange`` (the default), one high
    with ``fetch``. The other equipment stays where it is, except what is in the
    way: it is put away on a given storage furniture or, when the pile it covers
    stands on other equipment, back on that bottom piece once the required ones
    above it are gone (so it has to be put aside first).

    Interactions that make plans longer than two steps a piece: a piece lying
    right on the one it must end above (``tangle``, rate ``TANGLE_RATE`` per pair of
    the layout): it has to be put aside until that one is on the platform; and the
    pieces in the way that go back on their pile.
    """
    k = max(1, int(size))
    kind = task_type or "arrange"
    furniture_pool, object_pool = _furniture_and_objects(family)
    taken: set[str] = set()
    n_storage = min(4, 2 + k // 8)
    furniture = draw_names(rng, furniture_pool, 1 + n_storage, taken)
    platform, storage = furniture[0], furniture[1:]
    n_extra = rng.randint(1, 2 + k // (3 if kind == "fetch" else 4))
    equipment = draw_names(rng, object_pool, k + n_extra, taken)
    required, extra = equipment[:k], equipment[k:]

    piles = random_piles(rng, required, storage)
    layout = towers_in_order(rng, move_order(rng, piles), 1 if kind == "fetch" else rng.choice([2, 3]))
    target: dict[str, Atom] = {}
    for tower in layout:
        target[tower[0]] = ("on-furniture", (tower[0], platform))
        target.update({up: ("on", (up, down)) for down, up in itertools.pairwise(tower)})
    tangled = tangle(rng, piles, [pair for tower in layout for pair in itertools.pairwise(tower)], TANGLE_RATE)

    # The other equipment: at the bottom of a pile or on its own (it stays), or on top of a pile (in the way).
    roles = {x: rng.choices(["bottom", "alone", "in-the-way"], [0.45, 0.05, 0.5])[0] for x in extra}
    for x in extra:
        if roles[x] == "bottom":
            rng.choice(piles)[1].insert(0, x)
        elif roles[x] == "alone":
            piles.append((rng.choice(storage), [x]))
    stays = _position(piles)
    target.update({x: stays[x] for x in extra if roles[x] != "in-the-way"})
    # A bottom piece that everything above leaves (the piece on it is required) can take one back.
    free_bottoms = {stack[0] for _, stack in piles if stack[0] in extra and len(stack) > 1 and stack[1] in required}
    back_on_pile = []
    for x in (x for x in extra if roles[x] == "in-the-way"):
        _, stack = rng.choice(piles)
        if stack[0] in free_bottoms and rng.random() < 0.8:
            free_bottoms.discard(stack[0])
            target[x] = ("on", (x, stack[0]))
            back_on_pile.append(x)
        else:
            target[x] = ("on-furniture", (x, rng.choice(storage)))
        stack.append(x)
    init = [("hand-empty", ())] + pile_atoms(piles) + [("clear", (x,)) for x in tops(piles)]
    goal = [target[x] for x in equipment]
    objects = {"equipment": equipment, "furniture": furniture}
    meta = {
        "platform": platform,
        "required": k,
        "extra": n_extra,
        "furniture": len(furniture),
        "towers": len(layout),
        "tangled": len(tangled),
        "back_on_pile": len(back_on_pile),
    }
    return _draft("prepare-experiment", k, kind, objects, init, goal, meta, goal)


# ---- reorganize_room --------------------------------------------------------------------------
@accepts("tidy", "pack", "mixed")
def reorganize_room(rng: random.Random, size: int, task_type: str, family) -> Draft:
    """``size`` household items to put at their designated place, every container closed at the end.

    Task types: ``tidy`` (every item goes to a designated furniture, or on the
    lid of a closed container), ``pack`` (every item into a designated
    container), ``mixed`` (either; the default). Containers are the vocabulary's
    objects named like a box, bin, basket, bag, crate, case, hamper, bucket or
    organizer; each has a designated furniture too, and about a quarter start
    elsewhere (an open one must be closed before it is carried). Items start
    piled on the furniture (a closed container only at the bottom of a pile, an
    open one alone), about a fifth packed in a container they do not belong in.

    The goal is the full target: every item's and every container's place, and
    every container ``closed``. Interactions: a container whose contents change
    must be opened (its pile cleared first) and closed again; an item lying on a
    closed container that it goes into or onto (about half the containers to
    open get one) must be put aside until the container is packed and closed.
    """
    k = max(1, int(size))
    kind = task_type or "mixed"
    furniture_pool, object_pool = _furniture_and_objects(family)
    container_pool = [n for n in object_pool if CONTAINER_WORDS.search(n)] or object_pool
    thing_pool = [n for n in object_pool if not CONTAINER_WORDS.search(n)] or object_pool
    taken: set[str] = set()
    furniture = draw_names(rng, furniture_pool, min(5, 3 + k // 8), taken)
    containers = draw_names(rng, container_pool, min(4, 1 + (k + 2) // 6), taken)
    things = draw_names(rng, thing_pool, k, taken)

    home = {c: rng.choice(furniture) for c in containers}
    lids: set[str] = set()
    target: dict[str, Atom] = {}
    for t in things:
        pack = kind == "pack" or (kind == "mixed" and rng.random() < 0.5)
        if pack:
            target[t] = ("in", (t, rng.choice(containers)))
        elif rng.random() < 0.15 and len(lids) < len(containers):
            c = rng.choice([c for c in containers if c not in lids])
            lids.add(c)
            target[t] = ("on", (t, c))
        else:
            target[t] = ("on-furniture", (t, rng.choice(furniture)))
    target.update({c: ("on-furniture", (c, home[c])) for c in containers})

    # Where the items start: some packed in a container they do not go in, the others loose in piles.
    start_in = {}
    for t in things:
        wrong = [c for c in containers if target[t] != ("in", (t, c))]
        if wrong and rng.random() < 0.2:
            start_in[t] = rng.choice(wrong)
    loose = [t for t in things if t not in start_in]
    piles = random_piles(rng, loose, furniture)
    opened = [c for c in containers if rng.random() < 0.4]  # the others start closed
    closed = [c for c in containers if c not in opened]
    moved = {c for c in containers if rng.random() < 0.25}
    where = {
        c: (rng.choice([f for f in furniture if f != home[c]] or furniture) if c in moved else home[c])
        for c in containers
    }
    for c in closed:
        # A closed container under a pile; now and then under an item that goes into it or onto its lid.
        own = [t for t in loose if target[t] in (("in", (t, c)), ("on", (t, c)))]
        if own and rng.random() < 0.5:
            t = rng.choice(own)
            for _, stack in piles:
                if t in stack:
                    stack.remove(t)
            piles[:] = [p for p in piles if p[1]]
            piles.append((where[c], [c, t]))
        elif piles and rng.random() < 0.5:
            rng.choice(piles)[1].insert(0, c)
        else:
            piles.append((where[c], [c]))
    init = [("hand-empty", ())] + pile_atoms(piles) + [("clear", (x,)) for x in tops(piles)]
    init += [("on-furniture", (c, where[c])) for c in opened] + [("open", (c,)) for c in opened]
    init += [("closed", (c,)) for c in closed] + [("in", (t, c)) for t, c in start_in.items()]
    goal = [target[x] for x in things + containers] + [("closed", (c,)) for c in containers]
    objects = {"thing": things, "container": containers, "furniture": furniture}
    meta = {
        "things": k,
        "packed": sum(target[t][0] == "in" for t in things),
        "containers": len(containers),
        "furniture": len(furniture),
        "start_packed": len(start_in),
        "open_at_start": len(opened),
        "containers_to_move": sum(1 for c in containers if ("on-furniture", (c, home[c])) not in init),
    }
    return _draft("reorganize-room", k, kind, objects, init, goal, meta, goal)


# ---- machine_parts_assembly ---------------------------------------------------------------------
@accepts("single", "multi")
def machine_parts_assembly(rng: random.Random, size: int, task_type: str, family) -> Draft:
    """``size`` parts to collect and assemble, split over one to three products.

    Each product has an assembly station (a furniture) and an order of parts:
    ``(base-part p1 station)``, ``(next-part p1 p2)``, ... Task type ``single``
    makes one product, ``multi`` two or three (from two parts on), anything
    else draws the number. Init: the parts piled on 2-4 storage furniture, other
    stock under a pile, on its own, or on top of a pile (in the way: it must be
    put somewhere first). Goal: every part ``(assembled ...)``; the full target
    is every part ``mounted`` at its product's station and ``assembled`` (where
    stock ends is free, so it is not part of the target).

    Interactions: the assembly order, and parts lying on parts that must be
    mounted before them (``tangle``, rate ``TANGLE_RATE`` per part): such a part has to
    be put aside until its predecessor is mounted.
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
    taken: set[str] = set()
    n_storage = min(4, 2 + k // 8)
    furniture = draw_names(rng, furniture_pool, n_prod + n_storage, taken)
    stations, storage = furniture[:n_prod], furniture[n_prod:]
    n_stock = rng.randint(0, 2 + k // 4)
    names = draw_names(rng, object_pool, k + n_stock, taken)
    parts, stock = names[:k], names[k:]

    # Cut the parts (already in random order) into n_prod chains; interleave them
    # at random into the order the robot could fetch them in without a put-aside.
    cuts = sorted(rng.sample(range(1, k), n_prod - 1)) if n_prod > 1 else []
    chains = [parts[a:b] for a, b in zip([0] + cuts, cuts + [k], strict=False)]
    queues = [list(c) for c in chains]
    order = []
    while any(queues):
        order.append(rng.choice([q for q in queues if q]).pop(0))
    piles = sort_piles(random_piles(rng, parts, storage), {p: i for i, p in enumerate(order)})
    pairs = [(rng.choice(chain[:i]), chain[i]) for chain in chains for i in range(1, len(chain))]
    tangled = tangle(rng, piles, pairs, TANGLE_RATE)

    n_block = min(n_stock, rng.randint(0, 1 + k // 6))
    for x in stock[:n_block]:  # in the way: on top of a pile of parts
        rng.choice(piles)[1].append(x)
    for x in stock[n_block:]:
        if rng.random() < 0.5:
            rng.choice(piles)[1].insert(0, x)
        else:
            piles.append((rng.choice(furniture), [x]))
    init = [("hand-empty", ())] + pile_atoms(piles) + [("clear", (x,)) for x in tops(piles)]
    target: list[Atom] = []
    for chain, station in zip(chains, stations, strict=False):
        init.append(("base-part", (chain[0], station)))
        init += [("next-part", (a, b)) for a, b in itertools.pairwise(chain)]
        target += [("mounted", (p, station)) for p in chain] + [("assembled", (p,)) for p in chain]
    goal: list[Atom] = [("assembled", (p,)) for p in parts]
    objects = {"part": parts, "item": stock, "furniture": furniture}
    meta = {
        "parts": k,
        "products": n_prod,
        "stock": n_stock,
        "in_the_way": n_block,
        "tangled": len(tangled),
        "furniture": len(furniture),
    }
    return _draft("machine-parts-assembly", k, task_type, objects, init, goal, meta, target)


# ---- difficulty -------------------------------------------------------------------------------
POSITION_PREDICATES = ("on-furniture", "on", "in", "mounted")


def _handled(init: set[Atom], goal: list[Atom]) -> tuple[set[str], set[str], set[str]]:
    """The objects that must move, the containers that must be opened, those that must be closed."""
    pos = {a[1][0]: a for a in init if a[0] in POSITION_PREDICATES}
    below = {a[1][0]: a[1][1] for a in init if a[0] == "on"}
    move = {a[1][0] for a in goal if a[0] in POSITION_PREDICATES and a not in init}
    move |= {a[1][0] for a in goal if a[0] == "assembled" and a not in init}
    changed = {a[1][1] for a in goal if a[0] == "in" and a not in init}
    changed |= {pos[x][1][1] for x in move if x in pos and pos[x][0] == "in"}
    opens = {c for c in changed if ("closed", (c,)) in init}
    closes = {c for c in changed if ("closed", (c,)) in goal}
    closes |= {c for c in move if ("open", (c,)) in init}
    closes |= {a[1][0] for a in goal if a[0] == "closed" and ("open", a[1]) in init}
    grow = True
    while grow:  # whatever lies on an object that moves or a container to open must move first
        extra = {x for x, y in below.items() if (y in move or y in opens) and x not in move}
        move |= extra
        grow = bool(extra)
    return move, opens, closes


def trivial_bound(init: Iterable[Atom], goal: Iterable[Atom]) -> int:
    """The length a plan has when nothing interacts: every object that must move moves exactly once.

    An object must move when the goal puts it elsewhere (``on-furniture``, ``on``, ``in``) or asks it
    ``assembled``, or when it lies (in the initial piles) on an object that must move or on a container
    that must be opened. Each costs two steps (take it, place or mount it). A container whose contents
    change costs an ``open-container`` if it starts closed and a ``close-container`` if the goal wants it
    closed (or it starts open and must move). Every plan is at least this long; a problem whose optimal
    length equals it needs no put-aside, no second handling and no detour: it is trivial.
    """
    move, opens, closes = _handled(set(init), list(goal))
    return 2 * len(move) + len(opens) + len(closes)


def handled_twice(init: Iterable[Atom], goal: Iterable[Atom]) -> set[str]:
    """Objects that every plan takes at least twice: their first move cannot be to their final place.

    ``x`` lies (in the initial piles) above ``u``, and ``x`` can only be final after ``u`` has moved or
    been opened, which cannot happen before ``x`` leaves: ``u`` is in the tower ``x`` must end on and
    must move; or ``u`` is the container ``x`` goes into, or whose lid ``x`` ends on, and it must be
    opened; or ``u`` is a part mounted before ``x`` (``next-part``). Also when ``x`` must end on an
    object below it with something in between, which cannot leave before ``x``; and when ``x`` starts
    packed in a container it must end on (it leaves in hand with the lid open, and a lid closes
    hand-empty).
    """
    init, goal = set(init), list(goal)
    move, opens, _ = _handled(init, goal)
    below = {a[1][0]: a[1][1] for a in init if a[0] == "on"}
    final = {a[1][0]: a for a in goal if a[0] in POSITION_PREDICATES}
    prev = {a[1][1]: a[1][0] for a in init if a[0] == "next-part"}
    packed = {a[1][0]: a[1][1] for a in init if a[0] == "in"}
    twice = set()
    for x in move:
        beneath, y = [], below.get(x)
        while y is not None:
            beneath.append(y)
            y = below.get(y)
        needs, a = [], final.get(x)
        while a is not None and a[0] in ("on", "in"):
            needs.append(a[1][1])
            a = final.get(a[1][1]) if a[0] == "on" else None
        p = prev.get(x)
        while p is not None:
            needs.append(p)
            p = prev.get(p)
        waits = any(u in beneath and (u in move or u in opens) for u in needs)
        waits = waits or packed.get(x) in needs  # it leaves an open container it must end on: hand full, lid open
        covered = x in final and final[x][0] == "on" and final[x][1][1] in beneath[1:]
        if waits or covered:
            twice.add(x)
    return twice


def lower_bound(init: Iterable[Atom], goal: Iterable[Atom]) -> int:
    """A lower bound on every plan's length: the trivial bound plus two steps per object handled twice."""
    init, goal = list(init), list(goal)
    return trivial_bound(init, goal) + 2 * len(handled_twice(init, goal))


# ---- a plan by construction -----------------------------------------------------------------
def constructive_plan(init: Iterable[Atom], goal: Iterable[Atom], max_steps: int = 400) -> list[str] | None:
    """A plan for the three domains in the manner of Gupta & Nau: whenever an object can go straight to
    its final place, it goes; containers are opened when their contents must change and closed when
    done; otherwise an object that is in the way goes aside (first those handled twice anyway).

    Not optimal in general, but when its length equals :func:`lower_bound` it is, which certifies the
    optimal length of problems far beyond A* with LM-cut. None when it gets stuck.
    """
    return _Construction(init, goal, max_steps).run()


class _Construction:
    """The state of :func:`constructive_plan` as it builds its plan: where each object is, the lids, the
    steps so far; the tests on that state, and one method per kind of step."""

    def __init__(self, init: Iterable[Atom], goal: Iterable[Atom], max_steps: int) -> None:
        # The atoms in the order given, not a set's: a set of strings iterates in an order that changes with
        # PYTHONHASHSEED, and the first table (where objects go aside) would change with it from run to run.
        ordered, goal = list(dict.fromkeys(init)), list(goal)
        init = set(ordered)
        self.max_steps = max_steps
        self.twice = handled_twice(init, goal)
        self.pos: dict[str, tuple[str, str]] = {
            a[1][0]: (a[0], a[1][1]) for a in ordered if a[0] in POSITION_PREDICATES
        }
        self.final = {a[1][0]: (a[0], a[1][1]) for a in goal if a[0] in POSITION_PREDICATES}
        self.assemble = {a[1][0] for a in goal if a[0] == "assembled" and a not in init}
        self.base = {a[1][0]: a[1][1] for a in ordered if a[0] == "base-part"}
        self.prev = {a[1][1]: a[1][0] for a in ordered if a[0] == "next-part"}
        self.lid = {a[1][0]: a[0] for a in ordered if a[0] in ("open", "closed")}
        self.close_at_end = {a[1][0] for a in goal if a[0] == "closed"}
        tables = list(dict.fromkeys(f for kind, f in self.pos.values() if kind == "on-furniture"))
        self.aside = tables[0] if tables else None
        self.plan: list[str] = []

    def run(self) -> list[str] | None:
        while len(self.plan) < self.max_steps:
            objects = sorted(self.pos, key=lambda o: (o not in self.twice, o))
            # 1. Straight to the final place; 2. lids; then, unless all is done, 3. out of the way.
            if self.move_to_final(objects) or self.open_lid() or self.close_lid():
                continue
            if self.finished():
                return self.plan
            if not self.move_aside(objects):
                return None
        return None

    # ---- tests on the current state ----
    def on_top(self, x: str) -> str | None:
        return next((y for y, (k, s) in self.pos.items() if k == "on" and s == x), None)

    def clear(self, x: str) -> bool:
        return self.on_top(x) is None and self.lid.get(x) != "open"

    def placed(self, x: str) -> bool:  # in its final place, on objects in theirs
        if x in self.assemble:
            return self.pos.get(x, ("",))[0] == "mounted"
        if x not in self.final:
            return True
        if self.pos.get(x) != self.final[x]:
            return False
        return self.final[x][0] != "on" or self.done(self.final[x][1])

    def done(self, x: str) -> bool:  # placed, and a container packed and closed
        lid = self.lid
        return self.placed(x) and not (x in lid and (self.pending(x) or x in self.close_at_end and lid[x] == "open"))

    def pending(self, c: str) -> bool:  # a container whose contents must still change
        pos, final = self.pos, self.final
        return any((final.get(t) == ("in", c)) != (pos.get(t) == ("in", c)) for t in pos if t != c)

    def blocks(self, x: str) -> bool:  # lies above something that must move, be mounted or be opened
        k, s = self.pos.get(x, ("", ""))
        while k == "on":
            if not self.done(s) or (s in self.lid and self.lid[s] == "closed" and self.pending(s)):
                return True
            k, s = self.pos.get(s, ("", ""))
        return False

    def wanted(self, y: str) -> bool:  # could go final (or be opened) at once if it were uncovered
        if y in self.lid and self.lid[y] == "closed" and self.pending(y):
            return True
        return not self.done(y) and (y in self.final or y in self.assemble) and self.ready(y) is not None

    def depth_to_wanted(self, x: str) -> int:  # how many objects lie between x and the nearest wanted one below
        depth, (k, s) = 0, self.pos[x]
        while k == "on":
            if self.wanted(s):
                return depth
            depth, (k, s) = depth + 1, self.pos.get(s, ("", ""))
        return self.max_steps

    def takeable(self, x: str) -> bool:
        k, s = self.pos[x]
        return k in ("on-furniture", "on") and self.clear(x) or k == "in" and self.lid.get(s) == "open"

    def ready(self, x: str) -> str | None:  # the step that puts the held x in its final place now, if any
        if x in self.assemble:
            return self._assembly_step(x)
        k, s = self.final.get(x, ("on-furniture", self.aside))
        if k == "on-furniture":
            return f"(put-down {x} {s})"
        if k == "on" and self.done(s) and self.clear(s):
            return f"(stack {x} {s})"
        if k == "in" and self.lid.get(s) == "open":
            return f"(pack {x} {s})"
        return None

    def _assembly_step(self, x: str) -> str | None:  # the step that mounts the held part x now, if any
        if self.base.get(x):
            return f"(assemble-base {x} {self.base[x]})"
        p = self.prev.get(x)
        if p is not None and self.pos.get(p, ("",))[0] == "mounted":
            return f"(assemble {x} {p} {self.pos[p][1]})"
        return None

    # ---- steps ----
    def take(self, x: str) -> None:
        k, s = self.pos.pop(x)
        self.plan.append(
            {"on-furniture": "(pick-up {} {})", "on": "(unstack {} {})", "in": "(unpack {} {})"}[k].format(x, s)
        )

    def place(self, x: str, step: str) -> None:
        self.plan.append(step)
        words = step.strip("()").split()
        kind = {"put-down": "on-furniture", "stack": "on", "pack": "in"}.get(words[0], "mounted")
        self.pos[x] = (kind, words[-1])

    def move_to_final(self, objects: list[str]) -> bool:
        """Take the first object that can go straight to its final place and put it there."""
        return any(
            not self.placed(x)
            and (x in self.final or x in self.assemble)
            and self.takeable(x)
            and (self.lid.get(x) != "open")
            and self._ready_after_take(x)
            for x in objects
        )

    def _ready_after_take(self, x: str) -> bool:
        """Take ``x`` and put it in its final place when that is possible now (checked before taking)."""
        saved = self.pos[x]
        del self.pos[x]  # the held x no longer covers anything
        step = self.ready(x)
        self.pos[x] = saved
        if step is None:
            return False
        self.take(x)
        self.place(x, step)
        return True

    def open_lid(self) -> bool:
        """Open a closed container whose contents must change, once it is clear."""
        lid = self.lid
        c = next((c for c in sorted(lid) if lid[c] == "closed" and self.pending(c) and self.clear(c)), None)
        if c is None:
            return False
        lid[c] = "open"
        self.plan.append(f"(open-container {c})")
        return True

    def close_lid(self) -> bool:
        """Close an open container whose contents are final, if it must end closed or is still to move."""
        lid = self.lid
        c = next(
            (
                c
                for c in sorted(lid)
                if lid[c] == "open"
                and not self.pending(c)
                and (c in self.close_at_end or self.pos.get(c) != self.final.get(c))
            ),
            None,
        )
        if c is None:
            return False
        lid[c] = "closed"
        self.plan.append(f"(close-container {c})")
        return True

    def finished(self) -> bool:
        return (
            all(self.done(x) for x in self.pos)
            and not any(self.lid[c] == "open" for c in self.close_at_end)
            and not any(x not in self.pos for x in self.assemble)
        )

    def move_aside(self, objects: list[str]) -> bool:
        """The top of a pile that covers unfinished work, or what must leave an open container but has
        nowhere to go yet, goes aside (to its final place if that has become possible). False when stuck."""
        pos = self.pos
        cands = [
            x
            for x in objects
            if self.takeable(x)
            and (pos[x][0] == "on" and self.blocks(x) or pos[x][0] == "in" and self.final.get(x) != pos[x])
        ]
        x = min(cands, key=lambda o: (self.depth_to_wanted(o), cands.index(o)), default=None)
        if x is None or self.aside is None:
            return False
        self.take(x)
        self.place(x, self.ready(x) or f"(put-down {x} {self.aside})")
        return True
