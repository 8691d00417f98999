"""ADL formulas: read from unified-planning's expressions into plain tuples, grounded into bit-mask tests.

Lifted formulas are nested tuples, so a Schema stays a plain value (hashable,
renamable, no unified-planning objects in it):

- ``("atom", LiftedAtom)``, ``("eq", ref, ref)``, ``("true",)``, ``("false",)``;
- ``("not", f)``, ``("and", (f, ...))``, ``("or", (f, ...))``, ``("imply", f, g)``;
- ``("forall" | "exists", ((name, type), ...), first, f)``: the variables are bound
  at ``binding[first:]``, after the action's parameters and the enclosing variables,
  so a LiftedAtom's integer references work for both.

Grounding expands the quantifiers over the objects of their types, pushes
negations inward and folds static atoms (of predicates no effect changes and no
axiom derives) to constants against the initial state, so what remains is a
:class:`Conj`: a conjunction of bit-mask literals and of disjunctions of further
Conj. A test is then a few integer operations per node.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from pipeline.errors import SchemaError

if TYPE_CHECKING:
    from unified_planning.model import FNode

    from pipeline.pddl.atoms import Atom

Lifted = tuple


@dataclass(frozen=True, slots=True)
class Conj:
    """Ground formula: every atom of ``pos`` true, every atom of ``neg`` false, one member of each ``alts`` true."""

    pos: int
    neg: int
    alts: tuple[tuple[Conj, ...], ...]

    def holds(self, state: int) -> bool:
        if state & self.pos != self.pos or state & self.neg:
            return False
        for alt in self.alts:
            for c in alt:
                if c.holds(state):
                    break
            else:
                return False
        return True


TRUE = Conj(0, 0, ())
FALSE = Conj(0, 0, ((),))  # an empty disjunction


def conj(parts: Sequence[Conj]) -> Conj:
    pos = neg = 0
    alts: list = []
    for p in parts:
        if p is FALSE:
            return FALSE
        pos |= p.pos
        neg |= p.neg
        alts.extend(p.alts)
    if pos & neg:
        return FALSE
    return Conj(pos, neg, tuple(alts)) if pos or neg or alts else TRUE


def disj(parts: Sequence[Conj]) -> Conj:
    kept = []
    for p in parts:
        if p is TRUE:
            return TRUE
        if p is not FALSE:
            kept.append(p)
    if not kept:
        return FALSE
    if len(kept) == 1:
        return kept[0]
    return Conj(0, 0, (tuple(kept),))


# ---- from unified-planning ------------------------------------------------------------------


def from_up(node: FNode, scope: dict[str, int], depth: int | None = None) -> Lifted:
    """A lifted formula of an expression; ``scope`` maps parameter (and variable) names to binding slots."""
    from pipeline.pddl.atoms import LiftedAtom

    depth = len(scope) if depth is None else depth
    if node.is_true():
        return ("true",)
    if node.is_false():
        return ("false",)
    if node.is_fluent_exp():
        return ("atom", LiftedAtom(node.fluent().name, tuple(_ref(a, scope) for a in node.args)))
    if node.is_equals():
        return ("eq", _ref(node.arg(0), scope), _ref(node.arg(1), scope))
    if node.is_not():
        return ("not", from_up(node.arg(0), scope, depth))
    if node.is_and() or node.is_or():
        return ("and" if node.is_and() else "or", tuple(from_up(a, scope, depth) for a in node.args))
    if node.is_implies():
        return ("imply", from_up(node.arg(0), scope, depth), from_up(node.arg(1), scope, depth))
    if node.is_iff():
        a, b = (from_up(x, scope, depth) for x in node.args)
        return ("and", (("imply", a, b), ("imply", b, a)))
    if node.is_forall() or node.is_exists():
        variables = tuple((v.name, v.type.name) for v in node.variables())
        inner = {**scope, **{name: depth + i for i, (name, _) in enumerate(variables)}}
        body = from_up(node.arg(0), inner, depth + len(variables))
        return ("forall" if node.is_forall() else "exists", variables, depth, body)
    raise SchemaError(f"unsupported expression {node} (only and, or, not, imply, forall, exists, = and atoms)")


def _ref(node: FNode, scope: dict[str, int]):
    if node.is_parameter_exp():
        return scope[node.parameter().name]
    if node.is_variable_exp():
        return scope[node.variable().name]
    if node.is_object_exp():
        return node.object().name
    raise SchemaError(f"unsupported argument {node}")


# ---- analysis -------------------------------------------------------------------------------


def predicates(f: Lifted, positive: bool = True) -> set[tuple[str, bool]]:
    """(predicate, occurs positively) for every atom of ``f``, polarity after pushing negations in."""
    kind = f[0]
    if kind == "atom":
        return {(f[1].predicate, positive)}
    if kind == "not":
        return predicates(f[1], not positive)
    if kind in ("and", "or"):
        return set().union(*(predicates(g, positive) for g in f[1]))
    if kind == "imply":
        return predicates(f[1], not positive) | predicates(f[2], positive)
    if kind in ("forall", "exists"):
        return predicates(f[3], positive)
    return set()


# ---- grounding ------------------------------------------------------------------------------


@dataclass
class Grounder:
    """Grounds lifted formulas for one task: object domains, static predicates, initial atoms, atom ids."""

    objects_of_type: Callable[[str], list[str]]
    static: set[str]
    init: frozenset
    atom_id: Callable[[Atom], int]

    def ground(self, f: Lifted, binding: Sequence[str], positive: bool = True) -> Conj:
        kind = f[0]
        if kind == "atom":
            atom = f[1].bind(binding)
            if atom[0] in self.static:
                return TRUE if (atom in self.init) == positive else FALSE
            bit = 1 << self.atom_id(atom)
            return Conj(bit, 0, ()) if positive else Conj(0, bit, ())
        if kind == "eq":
            a, b = (binding[r] if isinstance(r, int) else r for r in f[1:])
            return TRUE if (a == b) == positive else FALSE
        if kind == "not":
            return self.ground(f[1], binding, not positive)
        if kind == "true" or kind == "false":
            return TRUE if (kind == "true") == positive else FALSE
        if kind == "imply":  # a -> b is (not a) or b
            parts = [self.ground(f[1], binding, not positive), self.ground(f[2], binding, positive)]
            return disj(parts) if positive else conj(parts)
        if kind in ("and", "or"):
            parts = [self.ground(g, binding, positive) for g in f[1]]
        else:  # forall / exists
            _, variables, first, body = f
            domains = [self.objects_of_type(t) for _, t in variables]
            prefix = list(binding[:first])
            parts = []
            for objs in itertools.product(*domains):
                parts.append(self.ground(body, (*prefix, *objs), positive))
                # Stop at the first part that decides the whole (a false conjunct, a true disjunct).
                if parts[-1] is (FALSE if (kind == "forall") == positive else TRUE):
                    break
        conjunctive = (kind in ("and", "forall")) == positive
        return conj(parts) if conjunctive else disj(parts)


# ---- PDDL text ------------------------------------------------------------------------------


def format_formula(f: Lifted, binding: Sequence[str], names: dict[int, str] | None = None) -> str:
    """``f`` as PDDL with the binding's objects in place of the parameters (quantified variables stay ``?x``)."""
    names = names or {}

    def arg(r) -> str:
        if isinstance(r, str):
            return r
        return names[r] if r in names else binding[r]

    kind = f[0]
    if kind == "atom":
        la = f[1]
        return f"({la.predicate}{''.join(' ' + arg(r) for r in la.args)})"
    if kind == "eq":
        return f"(= {arg(f[1])} {arg(f[2])})"
    if kind in ("true", "false"):
        return "(and)" if kind == "true" else "(or)"
    if kind == "not":
        return f"(not {format_formula(f[1], binding, names)})"
    if kind in ("and", "or"):
        return f"({kind} {' '.join(format_formula(g, binding, names) for g in f[1])})"
    if kind == "imply":
        return f"(imply {format_formula(f[1], binding, names)} {format_formula(f[2], binding, names)})"
    _, variables, first, body = f
    inner = {**names, **{first + i: "?" + n for i, (n, _) in enumerate(variables)}}
    decl = " ".join(f"?{n} - {t}" for n, t in variables)
    return f"({kind} ({decl}) {format_formula(body, binding, inner)})"
