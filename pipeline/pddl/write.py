"""Write PDDL text: problems from objects and atoms, domains from schemas (the inverse of parsing).

The one PDDL writer: generated problems, pruned domains and learned (SAM) domains all go through it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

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


@dataclass
class ActionText:
    """One action schema as PDDL pieces: typed parameters (name without '?', type), literal texts."""

    name: str
    params: list[tuple[str, str]]
    pre: list[str]
    eff: list[str]


def _typed(items: Sequence[tuple[str, str]], typed: bool, prefix: str = "") -> str:
    if not typed:
        return " ".join(prefix + n for n, _ in items)
    return " ".join(f"{prefix}{n} - {t}" for n, t in items)


def _grouped(names_types: dict[str, str]) -> str:
    """``a b - t1 c - t2``: names grouped by their type (or parent type), both sorted."""
    by: dict[str, list[str]] = {}
    for n, t in names_types.items():
        by.setdefault(t, []).append(n)
    return " ".join(f"{' '.join(sorted(ns))} - {t}" for t, ns in sorted(by.items()))


def write_domain(
    name: str,
    types: dict[str, str],
    constants: dict[str, str],
    predicates: dict[str, list[tuple[str, str]]],
    actions: Sequence[ActionText],
    requirements: list[str] | None = None,
    comment: str | None = None,
) -> str:
    """PDDL for a STRIPS domain: ``types`` maps each type to its parent, ``constants`` each constant to its type,
    ``predicates`` each predicate to its typed parameters. Requirements follow from what is used unless given."""
    typed = bool(types)
    uses_neg = any(lit.startswith("(not (") and not lit.startswith("(not (= ") for a in actions for lit in a.pre)
    uses_eq = any(lit.startswith(("(= ", "(not (= ")) for a in actions for lit in a.pre)
    reqs = (
        requirements
        or [":strips"] + [":typing"] * typed + [":negative-preconditions"] * uses_neg + [":equality"] * uses_eq
    )
    lines = [f"; {comment}"] if comment else []
    lines += [f"(define (domain {name})", f"  (:requirements {' '.join(reqs)})"]
    if typed:
        lines.append(f"  (:types {_grouped(types)})")
    if constants:
        lines.append(f"  (:constants {_grouped(constants) if typed else ' '.join(sorted(constants))})")
    preds = " ".join(f"({p}{' ' if ps else ''}{_typed(ps, typed, '?')})" for p, ps in sorted(predicates.items()))
    lines.append(f"  (:predicates {preds})")
    for a in actions:
        lines += [
            f"  (:action {a.name}",
            f"    :parameters ({_typed(a.params, typed, '?')})",
            f"    :precondition (and {' '.join(a.pre)})",
            f"    :effect (and {' '.join(a.eff)}))",
        ]
    lines[-1] += ")"
    return "\n".join(lines) + "\n"


def _lifted(atom, params: tuple[str, ...]) -> str:
    args = " ".join(f"?{params[a]}" if isinstance(a, int) else a for a in atom.args)
    return f"({atom.predicate}{' ' + args if args else ''})"


def domain_text(task, name: str, requirements: list[str] | None = None) -> str:
    """PDDL for the domain of a grounded task (schemas, predicates, types, constants).

    Used to write domains the pipeline edits (pruning); the result parses back to the same schemas (tested).
    """
    typed = any(t != "object" for t in task.type_ancestors)
    types = (
        {t: (chain[1] if len(chain) > 1 else "object") for t, chain in task.type_ancestors.items() if t != "object"}
        if typed
        else {}
    )
    constants = {c: task.objects[c] for c in task.constants}
    predicates = {}
    for p in task.predicates:
        ptypes = task.predicate_types.get(p, ("object",) * task.predicates[p])
        predicates[p] = [(f"x{i}", t) for i, t in enumerate(ptypes)]
    actions = []
    for s in task.schemas.values():

        def ref(r, s=s):
            return f"?{s.params[r]}" if isinstance(r, int) else r

        pre = [_lifted(a, s.params) for a in s.pre_pos] + [f"(not {_lifted(a, s.params)})" for a in s.pre_neg]
        pre += [f"(= {ref(a)} {ref(b)})" for a, b in s.equal]
        pre += [f"(not (= {ref(a)} {ref(b)}))" for a, b in s.not_equal]
        eff = [_lifted(a, s.params) for a in s.add] + [f"(not {_lifted(a, s.params)})" for a in s.delete]
        actions.append(ActionText(s.name, list(zip(s.params, s.param_types, strict=False)), pre, eff))
    return write_domain(name, types, constants, predicates, actions, requirements)
