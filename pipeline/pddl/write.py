"""Write PDDL problem text from objects and atoms (the inverse of parsing, for generated problems)."""

from __future__ import annotations

from pipeline.pddl.ground import Atom, format_atom


def problem_text(
    name: str,
    domain: str,
    objects: dict[str, str],
    init: list[Atom],
    goal_pos: list[Atom],
    goal_neg: list[Atom] = (),
    typed: bool = True,
) -> str:
    """PDDL for a problem. ``objects`` maps each object (not the domain's constants) to its type."""
    by_type: dict[str, list[str]] = {}
    for obj, t in objects.items():
        by_type.setdefault(t, []).append(obj)
    if typed:
        decl = " ".join(f"{' '.join(sorted(objs))} - {t}" for t, objs in sorted(by_type.items()))
    else:
        decl = " ".join(sorted(objects))
    goals = [format_atom(a) for a in goal_pos] + [f"(not {format_atom(a)})" for a in goal_neg]
    return (
        f"(define (problem {name})\n  (:domain {domain})\n  (:objects {decl})\n"
        f"  (:init {' '.join(format_atom(a) for a in init)})\n"
        f"  (:goal (and {' '.join(goals)})))\n"
    )
