"""Blocksworld problems as PDDL text (the 4-operator domain in domains/blocksworld)."""

from __future__ import annotations

import random

Towers = list[list[str]]  # each tower bottom to top


def random_towers(blocks: list[str], rng: random.Random) -> Towers:
    """Shuffle the blocks and cut them into towers at random points.

    Not uniform over states (it favours some tower counts); good enough for
    benchmarks and tests that only need varied, solvable problems.
    """
    order = list(blocks)
    rng.shuffle(order)
    towers: Towers = [[]]
    for b in order:
        if towers[-1] and rng.random() < 0.35:
            towers.append([])
        towers[-1].append(b)
    return towers


def state_atoms(towers: Towers) -> list[str]:
    atoms = ["(arm-empty)"]
    for tower in towers:
        atoms.append(f"(on-table {tower[0]})")
        atoms += [f"(on {up} {down})" for down, up in zip(tower, tower[1:])]
        atoms.append(f"(clear {tower[-1]})")
    return atoms


def goal_atoms(towers: Towers) -> list[str]:
    """The goal the paper uses: every (on x y) of the target configuration."""
    return [f"(on {up} {down})" for tower in towers for down, up in zip(tower, tower[1:])]


def problem_text(name: str, init: Towers, goal: Towers, domain: str = "blocksworld") -> str:
    blocks = sorted(b for t in init for b in t)
    goal_lits = goal_atoms(goal) or [f"(on-table {b})" for b in blocks]
    return (
        f"(define (problem {name})\n  (:domain {domain})\n  (:objects {' '.join(blocks)})\n"
        f"  (:init {' '.join(state_atoms(init))})\n  (:goal (and {' '.join(goal_lits)})))\n"
    )


def random_problem(n: int, seed: int, name: str | None = None) -> str:
    rng = random.Random(seed)
    blocks = [f"b{i}" for i in range(1, n + 1)]
    return problem_text(name or f"bw-{n}-{seed}", random_towers(blocks, rng), random_towers(blocks, rng))
