"""Blocksworld problems: uniformly random states, the paper's task types, PDDL text.

Uniform states follow the counting argument behind Slaney & Thiebaux's
bwstates: a state of n labelled blocks is a set of towers (a set of non-empty
lists), and there are L(n, k) = C(n-1, k-1) n!/k! states with k towers (Lah
numbers). Draw k with probability L(n, k) / sum_k L(n, k), then a random
permutation cut at k-1 distinct random gaps: every set of k towers arises from
exactly k! (permutation, cuts) pairs, so the state is uniform. Naive random
towers (put each block on a random tower or the table) favour few tall towers.

Task types (the paper's B.2.1):
- ``stack``: every block starts on the table; the goal is a random state with a tower;
- ``unstack``: a random state; the goal is every block on the table;
- ``reorder``: a random state to another random state.

Goals list the full target configuration (``on`` and ``on-table`` atoms).
``bw_align`` adds orientations: every block faces north, east, south or west;
goals ask some blocks to face a given way, and ``rotate`` turns a held block by
a quarter.

The target state (``Draft.target``; the paper's X^(goal) of eqs. 9-10, which
compare the final state with it) is the full state the goal towers describe,
minus static atoms: every block's place (``on-table``/``on``), the ``clear``
top of every tower, ``(arm-empty)`` (no block is held), and in bw_align every
block's ``facing``. The paper's eq. 9 asks for state equality, and a state is
every atom that holds; ``quarter-turn`` holds in every state, so it says
nothing of a plan and would only raise every Jaccard. A block the goal gives
no facing keeps its initial facing in the target: the generator's world turns
only the blocks it asks to turn, so a plan that turns another block reaches
the goal (``goal_reached``) but not the target state (``success``). For
classic blocksworld the goal names every block's place, so goal and target
agree on success; their Jaccards differ (the target adds clear/arm-empty).
"""

from __future__ import annotations

import itertools
import math
import random
from functools import cache

from pipeline.generators import Draft, accepts
from pipeline.pddl.write import problem_text as write_problem

Towers = list[list[str]]  # each tower bottom to top
ORIENTATIONS = ("north", "east", "south", "west")  # clockwise; a quarter turn moves one step either way


@cache
def lah_weights(n: int) -> tuple[int, ...]:
    """L(n, k) for k = 1..n: the number of states of n blocks with k towers."""
    return tuple(math.comb(n - 1, k - 1) * math.factorial(n) // math.factorial(k) for k in range(1, n + 1))


def state_count(n: int) -> int:
    return sum(lah_weights(n)) if n else 1


def uniform_towers(blocks: list[str], rng: random.Random) -> Towers:
    """A state drawn uniformly from all states of these blocks."""
    n = len(blocks)
    if n == 0:
        return []
    weights = lah_weights(n)
    # Exact integer draw: rng.choices with float weights loses precision for large n.
    r = rng.randrange(sum(weights))
    k = 1
    for w in weights:
        if r < w:
            break
        r -= w
        k += 1
    order = list(blocks)
    rng.shuffle(order)
    cuts = sorted(rng.sample(range(1, n), k - 1))
    bounds = [0, *cuts, n]
    return [order[a:b] for a, b in itertools.pairwise(bounds)]


def random_towers(blocks: list[str], rng: random.Random) -> Towers:
    """Naive random towers (not uniform): shuffle and cut at random. Kept for benchmarks and tests."""
    order = list(blocks)
    rng.shuffle(order)
    towers: Towers = [[]]
    for b in order:
        if towers[-1] and rng.random() < 0.35:
            towers.append([])
        towers[-1].append(b)
    return towers


def canonical(towers: Towers) -> tuple[tuple[str, ...], ...]:
    return tuple(sorted(tuple(t) for t in towers))


def _atom(text: str):
    parts = text.strip("()").split()
    return parts[0], tuple(parts[1:])


def state_atoms(towers: Towers, orientation: dict[str, str] | None = None) -> list[str]:
    atoms = ["(arm-empty)"]
    for tower in towers:
        atoms.append(f"(on-table {tower[0]})")
        atoms += [f"(on {up} {down})" for down, up in itertools.pairwise(tower)]
        atoms.append(f"(clear {tower[-1]})")
    if orientation:
        atoms += [f"(facing {b} {o})" for b, o in sorted(orientation.items())]
        atoms += [
            f"(quarter-turn {a} {b})"
            for i, a in enumerate(ORIENTATIONS)
            for b in (ORIENTATIONS[(i + 1) % 4], ORIENTATIONS[(i - 1) % 4])
        ]
    return atoms


def goal_atoms(towers: Towers, orientation: dict[str, str] | None = None) -> list[str]:
    """The full target configuration: every (on-table x) and (on x y), plus orientation goals."""
    atoms = []
    for tower in towers:
        atoms.append(f"(on-table {tower[0]})")
        atoms += [f"(on {up} {down})" for down, up in itertools.pairwise(tower)]
    if orientation:
        atoms += [f"(facing {b} {o})" for b, o in sorted(orientation.items())]
    return atoms


def target_atoms(towers: Towers, facing: dict[str, str] | None = None) -> list[str]:
    """The full target state of these towers: ``state_atoms`` without the static ``quarter-turn`` atoms."""
    return [a for a in state_atoms(towers, facing) if not a.startswith("(quarter-turn ")]


def make_draft(
    name: str,
    task_type: str,
    init: Towers,
    goal: Towers,
    domain: str = "blocksworld",
    init_facing: dict[str, str] | None = None,
    goal_facing: dict[str, str] | None = None,
) -> Draft:
    blocks = sorted(b for t in init for b in t)
    objects = {b: ("block" if init_facing is not None else "object") for b in blocks}
    init_atoms = [_atom(a) for a in state_atoms(init, init_facing)]
    goal_list = [_atom(a) for a in goal_atoms(goal, goal_facing)]
    text = write_problem(name, domain, objects, init_atoms, goal_list, typed=init_facing is not None)
    meta = {"init_towers": init, "goal_towers": goal}
    # Blocks the goal gives no facing keep their initial one (see the module docstring).
    target_facing = None if init_facing is None else {**init_facing, **(goal_facing or {})}
    target = [_atom(a) for a in target_atoms(goal, target_facing)]
    return Draft(text, task_type, len(blocks), meta, objects, init_atoms, goal_list, target=target)


def problem_text(name: str, init: Towers, goal: Towers, domain: str = "blocksworld") -> str:
    return make_draft(name, "", init, goal, domain).problem


def random_problem(n: int, seed: int, name: str | None = None) -> str:
    """A reorder problem between two naive random states (for benchmarks and tests)."""
    rng = random.Random(seed)
    blocks = [f"b{i}" for i in range(1, n + 1)]
    return problem_text(name or f"bw-{n}-{seed}", random_towers(blocks, rng), random_towers(blocks, rng))


def block_names(n: int) -> list[str]:
    return [f"b{i}" for i in range(1, n + 1)]


TASK_TYPES = ("stack", "unstack", "reorder")


def sample_task(rng: random.Random, n: int, task_type: str) -> tuple[Towers, Towers]:
    """Initial and goal towers of one task of the given type; the goal never equals the start."""
    blocks = block_names(n)
    if n < 2:
        raise ValueError("blocksworld tasks need at least 2 blocks")
    for _ in range(1000):
        if task_type == "stack":
            init, goal = [[b] for b in blocks], uniform_towers(blocks, rng)
        elif task_type == "unstack":
            init, goal = uniform_towers(blocks, rng), [[b] for b in blocks]
        elif task_type == "reorder":
            init, goal = uniform_towers(blocks, rng), uniform_towers(blocks, rng)
        else:
            raise ValueError(f"unknown blocksworld task type '{task_type}' ({', '.join(TASK_TYPES)})")
        if canonical(init) != canonical(goal):
            return init, goal
    raise RuntimeError("could not draw a non-trivial task")  # pragma: no cover - needs n < 2


def move_block(towers: Towers, rng: random.Random) -> Towers:
    """The state after one random block move: a clear block onto another clear block or the table.

    One move is at most two actions (pick up or unstack, then stack or put down), so k moves make a plan of at
    most 2k steps. A block alone on the table only goes onto another tower (it is on the table already).
    """
    state = [list(t) for t in towers]
    tops = [i for i, t in enumerate(state) if len(t) > 1 or len(state) > 1]
    src = rng.choice(tops)
    block = state[src].pop()
    dests = [i for i in range(len(state)) if i != src and state[i]]
    to_table = bool(state[src])  # the block was on another block: the table is a place it can go
    pick = rng.randrange(len(dests) + to_table)
    if pick < len(dests):
        state[dests[pick]].append(block)
    else:
        state.append([block])
    return [t for t in state if t]


def moved(towers: Towers, moves: int, rng: random.Random) -> Towers:
    for _ in range(moves):
        towers = move_block(towers, rng)
    return towers


def sample_near_task(rng: random.Random, n: int, task_type: str, moves: int) -> tuple[Towers, Towers]:
    """A task whose two states are ``moves`` random block moves apart (so its optimal plan has at most 2 *
    moves steps), of the given type: stack builds towers from blocks on the table, unstack takes towers built
    so down, reorder moves blocks of a uniform state. Ours: the paper says only that problems are sampled
    (B.3.1); uniform states of many blocks almost never give short plans, and few blocks have few short
    problems up to renaming (stack and unstack: one per shape of towers), so short bins ran dry."""
    blocks = block_names(n)
    if n < 2:
        raise ValueError("blocksworld tasks need at least 2 blocks")
    for _ in range(1000):
        if task_type == "stack":
            init = [[b] for b in blocks]
            goal = moved(init, moves, rng)
        elif task_type == "unstack":
            goal = [[b] for b in blocks]
            init = moved(goal, moves, rng)
        elif task_type == "reorder":
            init = uniform_towers(blocks, rng)
            goal = moved(init, moves, rng)
        else:
            raise ValueError(f"unknown blocksworld task type '{task_type}' (stack, unstack, reorder)")
        if canonical(init) != canonical(goal):
            return init, goal
    raise RuntimeError("could not draw a non-trivial task")  # pragma: no cover - moves undo each other 1000 times


GOAL_MOVES_KEYS = {"share", "max"}


def check_args(args: dict) -> list[str]:
    """What is wrong with family.yaml's ``generator_args`` for these generators (``goal_moves`` only)."""
    out = [f"generator_args.{k}: unknown key; known: goal_moves" for k in args if k != "goal_moves"]
    near = args.get("goal_moves")
    if near is None:
        return out
    if not isinstance(near, dict) or set(near) != GOAL_MOVES_KEYS:
        return [*out, f"generator_args.goal_moves={near!r}: expected {{share: 0..1, max: moves >= 1}}"]
    share, most = near["share"], near["max"]
    if not (isinstance(share, int | float) and not isinstance(share, bool) and 0 <= share <= 1):
        out.append(f"generator_args.goal_moves.share={share!r}: expected a number from 0 to 1")
    if not (isinstance(most, int) and not isinstance(most, bool) and most >= 1):
        out.append(f"generator_args.goal_moves.max={most!r}: expected a whole number of moves >= 1")
    return out


def draw_task(rng: random.Random, size: int, task_type: str, family) -> tuple[Towers, Towers]:
    """The task's two states: with family.yaml's ``generator_args.goal_moves`` (share, max), that share of the
    draws puts the two states 1..max random moves apart (:func:`sample_near_task`); the rest, and every draw
    without it, are the uniform states of :func:`sample_task`. Without it the draws are unchanged."""
    near = (getattr(family, "generator_args", None) or {}).get("goal_moves")
    if near and rng.random() < near["share"]:
        return sample_near_task(rng, size, task_type, rng.randint(1, near["max"]))
    return sample_task(rng, size, task_type)


@accepts(*TASK_TYPES)
def generate(rng: random.Random, size: int, task_type: str, family) -> Draft:
    """Generator for bw_classic and bw_hard (family.yaml names it)."""
    task_type = task_type or "reorder"
    init, goal = draw_task(rng, size, task_type, family)
    return make_draft(f"{family.name}-{task_type}-{size}", task_type, init, goal)


@accepts(*TASK_TYPES)
def generate_align(rng: random.Random, size: int, task_type: str, family) -> Draft:
    """Generator for bw_align: a blocksworld task plus orientation goals for some blocks."""
    task_type = task_type or "reorder"
    init, goal = draw_task(rng, size, task_type, family)
    blocks = block_names(size)
    init_facing = {b: rng.choice(ORIENTATIONS) for b in blocks}
    chosen = rng.sample(blocks, rng.randint(1, size))
    goal_facing = {b: rng.choice(ORIENTATIONS) for b in chosen}
    name = f"{family.name}-{task_type}-{size}"
    return make_draft(name, task_type, init, goal, "bw-align", init_facing, goal_facing)
