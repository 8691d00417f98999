"""Helpers for the tests of pipeline.learn: problem generators and a direct safety check."""

from __future__ import annotations

import random
from collections import deque

from pipeline.families import load_family
from pipeline.generators.blocksworld import generate, generate_align
from pipeline.pddl import parse_task
from pipeline.pddl.write import problem_text

TASK_TYPES = ["stack", "unstack", "reorder"]


def bw_problems(n: int, seed: int, sizes=(3, 7), family: str = "bw_hard") -> list[str]:
    fam = load_family(family)
    gen = generate_align if family == "bw_align" else generate
    rng = random.Random(seed)
    return [gen(rng, rng.randint(*sizes), rng.choice(TASK_TYPES), fam).problem for _ in range(n)]


def logistics_problem(rng: random.Random, name: str) -> str:
    """A random typed-logistics problem: 2-3 cities, an airport and 1-2 locations each, 1-4 packages."""
    objects: dict[str, str] = {}
    init, places, airports = [], {}, []
    for c in range(1, rng.randint(2, 3) + 1):
        city = f"cit{c}"
        objects[city] = "city"
        apt = f"apt{c}"
        objects[apt] = "airport"
        airports.append(apt)
        places[city] = [apt]
        for j in range(1, rng.randint(1, 2) + 1):
            pos = f"pos{c}{j}"
            objects[pos] = "location"
            places[city].append(pos)
        for p in places[city]:
            init.append(("in-city", (p, city)))
        truck = f"tru{c}"
        objects[truck] = "truck"
        init.append(("at", (truck, rng.choice(places[city]))))
    for k in range(1, rng.randint(1, 2) + 1):
        objects[f"apn{k}"] = "airplane"
        init.append(("at", (f"apn{k}", rng.choice(airports))))
    all_places = [p for ps in places.values() for p in ps]
    goal = []
    for k in range(1, rng.randint(1, 4) + 1):
        pkg = f"obj{k}"
        objects[pkg] = "package"
        start = rng.choice(all_places)
        init.append(("at", (pkg, start)))
        if rng.random() < 0.8 or not goal:
            goal.append(("at", (pkg, rng.choice([p for p in all_places if p != start]))))
    return problem_text(name, "logistics-typed", objects, sorted(init), goal)


def logistics_problems(n: int, seed: int) -> list[str]:
    rng = random.Random(seed)
    return [logistics_problem(rng, f"log-{seed}-{i}") for i in range(n)]


def check_safe(
    learned_text: str, true_text: str, problem: str, exact: bool = False, max_states: int = 5000
) -> list[str]:
    """Explore the learned model's reachable states and compare every step with the true model.

    Returns the violations found (empty when safe on this problem): a learned
    action that the true model cannot apply, or a learned successor that is
    not a subset of (``exact``: not equal to) the true successor.
    """
    learned = parse_task(learned_text, problem).strips
    true = parse_task(true_text, problem).strips
    start = (frozenset(true.init_atoms), frozenset(true.init_atoms))
    seen, queue, violations = {start}, deque([start]), []
    while queue and len(seen) < max_states:
        lset, tset = queue.popleft()
        lstate, tstate = learned.mask(lset), true.mask(tset)
        for act in learned.applicable(lstate):
            if act.name not in true.schemas:
                violations.append(f"{act.text}: unknown to the true model")
                continue
            tact = true.instantiate(act.name, act.args)
            if not tact.applicable(tstate):
                violations.append(f"{act.text} applicable in the learned model only, in {sorted(tset)}")
                continue
            lnext = frozenset(learned.state_atoms(act.apply(lstate)))
            tnext = frozenset(true.state_atoms(tact.apply(tstate)))
            if (lnext != tnext) if exact else not lnext <= tnext:
                violations.append(f"{act.text}: learned successor differs: {sorted(lnext ^ tnext)}")
                continue
            if (lnext, tnext) not in seen:
                seen.add((lnext, tnext))
                queue.append((lnext, tnext))
    return violations
