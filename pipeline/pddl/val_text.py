"""Verdicts in VAL's words: what ``Validate [-v] DOMAIN PROBLEM PLAN...`` prints, for scripts that read it.

``python -m pipeline.validate --format val`` prints this instead of JSON. The
text is VAL's, line for line and blank for blank, for the three outcomes a
plan has: valid ("Plan valid", "Final value: N"), failed at a step ("Plan
failed to execute"; with ``-v``, the step and VAL's repair advice naming each
unsatisfied precondition) and executed without reaching the goal ("Goal not
satisfied", "Plan invalid"; with ``-v``, the unmet goal literals); then the
lists of successful and failed plans. ``-v`` adds VAL's plan listing and, for
each step, the atoms it deletes and adds. Where VAL has no fixed text (a step
that names no action, or is malformed) the failure names our reason. Checked
against VAL itself in tests/pddl/test_val_text.py.
"""

from __future__ import annotations

from pipeline.pddl.ground import StripsTask, format_atom
from pipeline.pddl.plan_text import PlanStep
from pipeline.pddl.validate import Verdict, check_step


def _value(x: float) -> str:
    return f"{x:g}"  # C++'s ostream default, as VAL prints numbers


def _set(literal: str) -> str:
    if literal.startswith("(not ") and literal.endswith(")"):
        return f"(Set {literal[5:-1]} to false)"
    return f"(Set {literal} to true)"


def _advice(literals: list[str]) -> str:
    if len(literals) == 1:
        return _set(literals[0]) + "\n"
    rest = "".join(f"    and {_set(x)}\n" for x in literals[1:])
    return f"(Follow each of:\n    {_set(literals[0])}\n{rest})\n"


def _effects(task: StripsTask, step: PlanStep, before: int, after: int) -> str:
    """VAL's -v lines for one step: the deleted atoms, then the added ones, in the action's effect order."""
    schema = task.schemas[step.name]
    if schema.cond_effects:  # which effects fire depends on the state: the atoms that changed
        deleted = task.state_strings(before & ~after)
        added = task.state_strings(after & ~before)
    else:
        deleted = [format_atom(la.bind(step.args)) for la in schema.delete]
        added = [format_atom(la.bind(step.args)) for la in schema.add]
    return "".join(f"Deleting {a}\n" for a in deleted) + "".join(f"Adding {a}\n" for a in added)


def _step_text(task: StripsTask, step: PlanStep) -> str:
    return step.raw if check_step(task, step) else task.instantiate(step.name, step.args).text


def _verbose_run(task: StripsTask, steps: list[PlanStep], verdict: Verdict) -> str:
    listing = "".join(f"{i}:\n{_step_text(task, s)}\n \n" for i, s in enumerate(steps, 1))
    out = f"Plan to validate:\n\nPlan size: {len(steps)}\n{listing}\nPlan Validation details\n-----------------------\n"
    state = task.init
    for step in steps[: verdict.steps_applied]:
        action = task.instantiate(step.name, step.args)
        after = action.apply(state)
        out += f"\nChecking next happening (time {step.index + 1})\n" + _effects(task, step, state, after)
        state = after
    if not verdict.valid:
        out += f"\nChecking next happening (time {verdict.first_invalid_step + 1})\n"
    return out


def plan_block(task: StripsTask, name: str, steps: list[PlanStep], verdict: Verdict, verbose: bool) -> str:
    """VAL's text for one plan, from "Checking plan:" to its verdict (and, with -v, the repair advice)."""
    out = f"Checking plan: {name}\n" + (_verbose_run(task, steps, verdict) if verbose else "")
    if not verdict.valid:
        bad = steps[verdict.first_invalid_step]
        text = _step_text(task, bad)
        if verbose and verdict.unmet_preconditions:
            out += f"Plan failed because of unsatisfied precondition in:\n{text}\n"
        elif verbose:  # no action of that name, or a malformed step: VAL has no verdict text for it
            out += f"Plan failed because of {verdict.reason}\n"
        out += "\nPlan failed to execute\n"
        if verbose and verdict.unmet_preconditions:
            time, advice = verdict.first_invalid_step + 1, _advice(verdict.unmet_preconditions)
            out += f"\nPlan Repair Advice:\n\n{text} has an unsatisfied precondition at time {time}\n{advice}"
        return out
    out += "Plan executed successfully - checking goal\n"
    if verdict.goal_reached:
        return out + f"Plan valid\nFinal value: {_value(verdict.cost)} \n"
    out += "Goal not satisfied\nPlan invalid\n"
    if verbose:
        out += "\nPlan Repair Advice:\n\nThe goal is not satisfied\n" + _advice(verdict.unsatisfied_goals)
    return out


def summary(results: list[tuple[str, Verdict]]) -> str:
    """VAL's closing lists: the successful plans with their values, then the failed ones."""
    good = [(n, v) for n, v in results if v.goal_reached]
    bad = [n for n, v in results if not v.goal_reached]
    out = ""
    if good:
        lines = "\n".join(f"{n} {_value(v.cost)} " for n, v in good)
        out += f"\nSuccessful plans:\nValue: {_value(good[0][1].cost)}\n {lines}\n\n"
    if bad:
        out += f"\n\nFailed plans:\n {' '.join(bad)} \n"
    return out
