"""Problem generators for task families.

A family's ``family.yaml`` may name a generator as ``module:function`` with the signature::

    generate(rng: random.Random, size: int, task_type: str, family: Family) -> Draft

``size`` is the family's size knob (within ``family.sizes``); ``task_type`` is
one of ``family.task_types`` (or "" when the family lists none). The sampler
labels each draft with its optimal plan length, bins it and deduplicates it;
generators only have to produce valid, solvable problems with varied sizes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field


@dataclass
class Draft:
    """A generated problem: PDDL text, and optionally its objects and atoms.

    Generators that also fill ``objects``/``init``/``goal_pos`` (atoms as
    ``(predicate, args)`` tuples) spare the sampler a parse of the text, which
    dominates the cost of cheap-to-solve families.
    """

    problem: str  # PDDL problem text, for the family's domain.pddl
    task_type: str
    size: int
    meta: dict = field(default_factory=dict)
    objects: dict[str, str] | None = None  # problem objects (not domain constants) -> type
    init: list | None = None
    goal_pos: list | None = None
    goal_neg: list = field(default_factory=list)
    # The full target state (the paper's s_g of eqs. 9-10) as atoms, when the generator knows it: the goal
    # is often partial (bw_align asks some blocks to face a way), the target says where everything ends.
    target: list | None = None


def accepts(*task_types: str) -> Callable[[Callable], Callable]:
    """Declare the task types a generator draws (``@accepts("stack", "unstack")``): family.yaml's ``task_types``
    are checked against them before any draw (:func:`pipeline.families.generator_problems`), where an unknown one
    would otherwise fail every draw, or be drawn as some other type without a word."""

    def mark(fn: Callable) -> Callable:
        fn.task_types = task_types
        return fn

    return mark


def pddl_name(text: str) -> str:
    """A vocabulary entry as a PDDL name: lower case, spaces and odd characters become '-'."""
    out = "".join(c if c.isalnum() else "-" for c in text.strip().lower())
    out = "-".join(part for part in out.split("-") if part)
    if not out or not out[0].isalpha():
        out = "o-" + out
    return out
