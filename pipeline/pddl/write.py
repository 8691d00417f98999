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


def _lifted(atom, params: tuple[str, ...]) -> str:
    args = " ".join(f"?{params[a]}" if isinstance(a, int) else a for a in atom.args)
    return f"({atom.predicate}{' ' + args if args else ''})"


def _typed(names: list[str], types: list[str], typed: bool) -> str:
    if not typed:
        return " ".join(names)
    return " ".join(f"{n} - {t}" for n, t in zip(names, types))


def domain_text(task, name: str, requirements: list[str] | None = None) -> str:
    """PDDL for the domain of a grounded task (schemas, predicates, types, constants).

    Used to write domains the pipeline edits (pruning) or learns; the result
    parses back to the same schemas (tested).
    """
    typed = any(t != "object" for t in task.type_ancestors)
    uses_neg = any(s.pre_neg for s in task.schemas.values())
    uses_eq = any(s.equal or s.not_equal for s in task.schemas.values())
    reqs = requirements or [":strips"] + ([":typing"] if typed else []) + (
        [":negative-preconditions"] if uses_neg else []) + ([":equality"] if uses_eq else [])  # fmt: skip
    lines = [f"(define (domain {name})", f"  (:requirements {' '.join(reqs)})"]
    if typed:
        decl = []
        for t, chain in sorted(task.type_ancestors.items()):
            if t == "object":
                continue
            parent = chain[1] if len(chain) > 1 else "object"
            decl.append(f"{t} - {parent}")
        lines.append(f"  (:types {' '.join(decl)})")
    if task.constants:
        consts = sorted(task.constants)
        lines.append(f"  (:constants {_typed(consts, [task.objects[c] for c in consts], typed)})")
    preds = []
    for p in sorted(task.predicates):
        types = task.predicate_types.get(p, ("object",) * task.predicates[p])
        params = [f"?x{i}" for i in range(len(types))]
        preds.append(f"({p}{' ' + _typed(params, list(types), typed) if params else ''})")
    lines.append(f"  (:predicates {' '.join(preds)})")
    for s in task.schemas.values():
        pre = [_lifted(a, s.params) for a in s.pre_pos] + [f"(not {_lifted(a, s.params)})" for a in s.pre_neg]
        ref = lambda r: f"?{s.params[r]}" if isinstance(r, int) else r  # noqa: E731
        pre += [f"(= {ref(a)} {ref(b)})" for a, b in s.equal]
        pre += [f"(not (= {ref(a)} {ref(b)}))" for a, b in s.not_equal]
        eff = [_lifted(a, s.params) for a in s.add] + [f"(not {_lifted(a, s.params)})" for a in s.delete]
        lines.append(f"  (:action {s.name}")
        lines.append(f"    :parameters ({_typed(['?' + p for p in s.params], list(s.param_types), typed)})")
        lines.append(f"    :precondition (and {' '.join(pre)})")
        lines.append(f"    :effect (and {' '.join(eff)}))")
    lines.append(")")
    return "\n".join(lines) + "\n"
