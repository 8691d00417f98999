"""Rejected answers for preference pairs, each checked to be worse than the chosen one by the validator.

- ``corrupt``: the chosen answer with one step replaced, in its paragraph and
  in the final plan, by an action whose preconditions do not hold there;
- ``longer``: a verified answer for a longer valid plan of the same problem;
- ``short``: the chosen answer cut before step m, with the plan prefix as the
  final plan (it does not reach the goal).
"""

from __future__ import annotations

import random

from pipeline.cot.checks import step_starts
from pipeline.cot.template import assemble
from pipeline.pddl.ground import StripsTask, parse_atom
from pipeline.pddl.plan_text import extract_final, strip_final
from pipeline.pddl.validate import simulate, validate_plan_text

KINDS = ("corrupt", "longer", "short")


def _split_answer(plan: list[str], answer: str) -> tuple[str, list[int]] | None:
    """The reasoning of an answer and where each step's paragraph starts (None when that cannot be told).

    A plan-only answer (cot.style=plan) has no reasoning: every step "starts" at 0, so a rejected answer is
    the changed plan alone."""
    if not plan:
        return None
    reasoning = strip_final(answer).rstrip()
    if not reasoning.strip():
        return "", [0] * len(plan)
    bounds = step_starts(reasoning, plan)
    return None if bounds is None else (reasoning, bounds)


def corrupt(task: StripsTask, plan: list[str], answer: str, rng: random.Random) -> tuple[str, dict] | None:
    split = _split_answer(plan, answer)
    if split is None:
        return None
    reasoning, bounds = split
    states = simulate(task, plan)
    k = rng.randrange(len(plan))
    chosen = task.instantiate(*parse_atom(plan[k]))
    bad = [a for a in task.ground_actions() if not a.applicable(states[k])]
    same = [a for a in bad if a.name == chosen.name]
    if not (same or bad):
        return None
    wrong = rng.choice(same or bad).text
    end = bounds[k + 1] if k + 1 < len(bounds) else len(reasoning)
    text = reasoning[: bounds[k]] + reasoning[bounds[k] : end].replace(plan[k], wrong) + reasoning[end:]
    new_plan = plan[:k] + [wrong] + plan[k + 1 :]
    return _answer(text, new_plan), {"step": k, "action": wrong}


def short(task: StripsTask, plan: list[str], answer: str, rng: random.Random) -> tuple[str, dict] | None:
    split = _split_answer(plan, answer)
    if split is None:
        return None
    reasoning, bounds = split
    m = rng.randrange(1, len(plan)) if len(plan) > 1 else 0
    return _answer(reasoning[: bounds[m]], plan[:m]), {"steps_kept": m}


def _answer(reasoning: str, plan: list[str]) -> str:
    """An answer as the chosen one is written: reasoning and plan, or the plan alone when it had none."""
    return assemble(reasoning, plan) if reasoning.strip() else assemble("", plan).lstrip()


def is_worse(task: StripsTask, kind: str, answer: str, chosen_length: int) -> bool:
    """The validator's word that a rejected answer is worse: invalid, short of the goal, or longer."""
    verdict = validate_plan_text(task, extract_final(answer) or "")
    if kind == "corrupt":
        return not verdict.valid
    if kind == "short":
        return not verdict.success
    return verdict.success and verdict.plan_length > chosen_length
