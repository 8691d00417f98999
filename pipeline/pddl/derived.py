"""Derived predicates (``:derived``, PDDL 2.2): read through unified-planning, evaluated as VAL does.

unified-planning 1.3's PDDL reader has no ``:derived``. Its body is a goal
description like any precondition, so :func:`axioms_as_actions` rewrites each
``(:derived (p ?x - t) BODY)`` into ``(:action derived--axiom-N :parameters (?x - t)
:precondition BODY :effect (p ?x))`` before the text is read: the reader parses
BODY with its own grammar (quantifiers, types, constants) and reports errors in it
at the right line (newlines are kept; only columns on the header's line shift).
:meth:`StripsTask.from_up` takes such actions back out as :class:`Axiom` s; they
never reach the schemas. The unified-planning Problem itself still holds them, so
code that hands that Problem to unified-planning's engines sees actions that are not
the domain's: this pipeline's planners read the PDDL text instead.

The ``:derived-predicates`` requirement, which the reader does not know, is blanked
out the same way.

Semantics (PDDL 2.2, VAL): derived atoms are false unless an axiom derives them;
after the initial state and after every step, the strata are evaluated in order,
each to its fixpoint; a predicate used negatively sits in a higher stratum than the
ones it negates, and a domain where that is impossible is refused.
"""

from __future__ import annotations

import itertools
import re
from typing import TYPE_CHECKING

from pipeline.errors import SchemaError
from pipeline.pddl import formula as fml
from pipeline.pddl.normalise import closing, strip_comments

if TYPE_CHECKING:
    from pipeline.pddl.formula import Conj
    from pipeline.pddl.ground import Axiom, StripsTask

AXIOM_PREFIX = "derived--axiom-"
_DERIVED = re.compile(r"\(\s*:derived\b", re.IGNORECASE)
_HEAD = re.compile(r"\s*\(\s*([^\s()]+)([^()]*)\)")
_REQUIREMENT = re.compile(r":derived-predicates\b", re.IGNORECASE)


def axioms_as_actions(domain_text: str) -> str:
    """The domain with every ``(:derived ...)`` written as an action unified-planning reads (see module doc)."""
    clean = strip_comments(domain_text)
    # unified-planning's grammar knows no :derived-predicates requirement: blank it (positions stay).
    for m in _REQUIREMENT.finditer(clean):
        domain_text = domain_text[: m.start()] + " " * len(m.group(0)) + domain_text[m.end() :]
    if not _DERIVED.search(clean):
        return domain_text
    out, pos = [], 0
    for n, m in enumerate(_DERIVED.finditer(clean)):
        past = closing(clean, m.start())
        head = _HEAD.match(clean, m.end())
        if past is None or head is None or head.end() >= past:
            continue  # malformed: leave it for the reader to report where it is
        variables = re.findall(r"\?[^\s()]+", head.group(2))
        end = past - 1  # the closing parenthesis
        body = domain_text[head.end() : end]
        out.append(domain_text[pos : m.start()])
        out.append(
            f"(:action {AXIOM_PREFIX}{n} :parameters ({domain_text[head.start(2) : head.end(2)]}) "
            f":precondition {body} :effect ({head.group(1)} {' '.join(variables)}))"
        )
        pos = end + 1
    out.append(domain_text[pos:])
    return "".join(out)


def axiom_from_up(action) -> Axiom:
    """The Axiom an action made by :func:`axioms_as_actions` stands for."""
    from pipeline.pddl.atoms import Axiom, LiftedAtom

    params = {p.name: i for i, p in enumerate(action.parameters)}
    (effect,) = action.effects
    head = LiftedAtom(effect.fluent.fluent().name, tuple(params[a.parameter().name] for a in effect.fluent.args))
    parts = tuple(fml.from_up(p, params) for p in action.preconditions)
    return Axiom(
        head=head,
        params=tuple(params),
        param_types=tuple(p.type.name for p in action.parameters),
        body=parts[0] if len(parts) == 1 else ("and", parts),
    )


def strata(axioms: tuple[Axiom, ...]) -> dict[str, int]:
    """Stratum per derived predicate: not below any it uses, above any it uses negatively."""
    derived = {ax.head.predicate for ax in axioms}
    level = dict.fromkeys(derived, 0)
    deps = [
        (ax.head.predicate, q, positive) for ax in axioms for q, positive in fml.predicates(ax.body) if q in derived
    ]
    changed = True
    while changed:
        changed = False
        for p, q, positive in deps:
            need = level[q] + (0 if positive else 1)
            if level[p] < need:
                if need > len(derived):
                    raise SchemaError(
                        f"derived predicate {p} depends on the negation of itself (through {q}): not stratifiable"
                    )
                level[p], changed = need, True
    return level


def ground_axioms(task: StripsTask) -> tuple[int, list[list[tuple[Conj, int]]]]:
    """(mask of every derived atom, per stratum the ground rules (body, head bit)) of a task."""
    level = strata(task.axioms)
    g = task._grounder()
    derived = set(level)
    mask = task.mask(a for a in task.init_atoms if a[0] in derived)  # not derived: false until an axiom says so
    rules: list[list[tuple[Conj, int]]] = [[] for _ in range(max(level.values(), default=0) + 1)]
    for ax in task.axioms:
        domains = [g.objects_of_type(t) for t in ax.param_types]
        for binding in itertools.product(*domains):
            body = g.ground(ax.body, binding)
            if body is fml.FALSE:
                continue
            bit = 1 << task.atom_id(ax.head.bind(binding))
            mask |= bit
            rules[level[ax.head.predicate]].append((body, bit))
    return mask, rules
