"""The grounded task's small types: atoms, lifted atoms and what actions and axioms are made of.

Their own module so that the formula grounder and the derived-predicate reader can use them without importing
the grounding (:mod:`pipeline.pddl.ground`), which imports both.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

Atom = tuple[str, tuple[str, ...]]


def format_atom(atom: Atom) -> str:
    pred, args = atom
    return f"({pred}{''.join(' ' + a for a in args)})"


# An argument reference in a lifted atom: a parameter index (int) or a constant name (str).
ArgRef = int | str


@dataclass(frozen=True)
class LiftedAtom:
    predicate: str
    args: tuple[ArgRef, ...]

    def __post_init__(self):
        # Hot path in validation: most atoms use parameters only, bound by a C-level map.
        object.__setattr__(self, "_params_only", all(isinstance(a, int) for a in self.args))

    def bind(self, binding: Sequence[str]) -> Atom:
        if self._params_only:
            return (self.predicate, tuple(map(binding.__getitem__, self.args)))
        return (self.predicate, tuple([binding[a] if isinstance(a, int) else a for a in self.args]))


@dataclass(frozen=True)
class CondEffect:
    """``(forall (vars) (when cond (and adds (not deletes))))``: variables bound after the parameters."""

    variables: tuple[tuple[str, str], ...]  # (name, type)
    condition: tuple  # a lifted formula (pipeline.pddl.formula)
    add: tuple[LiftedAtom, ...]
    delete: tuple[LiftedAtom, ...]


@dataclass(frozen=True)
class Axiom:
    """``(:derived (head ?params) body)``: head's arguments are the parameters 0..n-1."""

    head: LiftedAtom
    params: tuple[str, ...]
    param_types: tuple[str, ...]
    body: tuple  # a lifted formula
