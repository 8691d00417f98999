"""Hill-climbing pruning: drop actions, preconditions, effects and predicates while the suite still passes.

First-improvement hill climbing over single deletions, in a fixed order
(actions, then predicates, then each precondition and effect literal),
restarting after every accepted drop, until no single drop passes. The suite
used here includes the soundness check against the domain before pruning, so
a drop that lets the planner do something the validated domain forbids (say,
stacking onto a block that is not clear) is refused.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import replace

from pipeline.pddl import domain_task
from pipeline.pddl.ground import StripsTask
from pipeline.pddl.write import domain_text


def _variants(task: StripsTask) -> Iterator[tuple[str, StripsTask]]:
    """Every domain one deletion smaller, with a description of the deletion."""
    for name in list(task.schemas):
        rest = {k: v for k, v in task.schemas.items() if k != name}
        if rest:
            yield f"action {name}", replace(task, schemas=rest, _grounded=None, _instances={})
    for pred in sorted(task.predicates):
        schemas = {}
        for k, s in task.schemas.items():

            def keep(atoms, pred=pred):
                return tuple(a for a in atoms if a.predicate != pred)

            schemas[k] = replace(
                s, pre_pos=keep(s.pre_pos), pre_neg=keep(s.pre_neg), add=keep(s.add), delete=keep(s.delete)
            )
        preds = {p: n for p, n in task.predicates.items() if p != pred}
        types = {p: t for p, t in task.predicate_types.items() if p != pred}
        yield (
            f"predicate {pred}",
            replace(task, schemas=schemas, predicates=preds, predicate_types=types, _grounded=None, _instances={}),
        )
    for k, s in task.schemas.items():
        for field in ("pre_pos", "pre_neg", "add", "delete"):
            atoms = getattr(s, field)
            for i, atom in enumerate(atoms):
                smaller = replace(s, **{field: atoms[:i] + atoms[i + 1 :]})
                yield (
                    f"{k} {field} {atom.predicate}",
                    replace(task, schemas={**task.schemas, k: smaller}, _grounded=None, _instances={}),
                )


def prune(domain: str, name: str, passes: Callable[[str], bool], max_checks: int = 400) -> tuple[str, list[str]]:
    """The pruned domain text and the deletions made (in order)."""
    task = domain_task(domain)
    removed: list[str] = []
    checks = 0
    improved = True
    while improved and checks < max_checks:
        improved = False
        for what, smaller in _variants(task):
            checks += 1
            text = domain_text(smaller, name)
            if passes(text):
                task, improved = smaller, True
                removed.append(what)
                break
            if checks >= max_checks:
                break
    return domain_text(task, name), removed
