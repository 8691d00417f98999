"""Plan validation on the grounded task: a fast equivalent of VAL / unified-planning's validator.

Verdict fields:
- ``valid``: every step is a known, well-formed action whose preconditions hold;
- ``goal_reached``: the goal holds after the last step (only meaningful when valid);
- ``success``: valid and goal reached (standard PDDL semantics: goal atoms hold;
  the paper's eq. 9 asks for state equality, which is stricter);
- ``first_invalid_step``: 0-based index of the first bad step, or None;
- ``reason``: why that step is bad (unmet preconditions or an unknown name), or
  why the goal is not reached;
- ``final_state``: the state after the last valid step;
- ``goal_fraction``: share of goal literals true in that state;
- ``progress_score``: the paper's eq. 10, the Jaccard similarity between that
  state and the goal, both restricted to atoms of predicates that occur in the
  goal. A negative goal literal ``(not p)`` is the element ``not p`` of the goal
  set; the state set holds ``not p`` exactly when ``p`` is false.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

from pipeline.pddl.ground import Atom, StripsTask, format_atom
from pipeline.pddl.plan_text import PlanStep, parse_plan


@dataclass
class Verdict:
    valid: bool
    goal_reached: bool
    success: bool
    first_invalid_step: int | None
    reason: str | None
    unmet_preconditions: list[str]
    plan_length: int
    steps_applied: int
    goal_fraction: float
    progress_score: float
    final_state: list[str] = field(default_factory=list)
    unsatisfied_goals: list[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        return asdict(self)


def check_step(task: StripsTask, step: PlanStep) -> str | None:
    """Why the step names no existing ground action, or None if it does."""
    if step.error:
        return step.error
    schema = task.schemas.get(step.name)
    if schema is None:
        return f"unknown action '{step.name}'"
    if len(step.args) != len(schema.params):
        sig = " ".join("?" + p for p in schema.params)
        return f"action '{step.name}' takes {len(schema.params)} argument(s) ({sig}), got {len(step.args)}"
    for arg, pname, ptype in zip(step.args, schema.params, schema.param_types):
        if arg not in task.objects:
            return f"unknown object '{arg}'"
        if not task.is_of_type(arg, ptype):
            return f"object '{arg}' is of type '{task.objects[arg]}', but ?{pname} of '{step.name}' needs '{ptype}'"
    return None


def _scores(task: StripsTask, state: int) -> tuple[float, float, list[str]]:
    goal_preds = {p for p, _ in task.goal_pos} | {p for p, _ in task.goal_neg}
    unsatisfied = [format_atom(a) for a in task.goal_pos if not task.holds(state, a)]
    unsatisfied += [f"(not {format_atom(a)})" for a in task.goal_neg if task.holds(state, a)]
    n_goal = len(task.goal_pos) + len(task.goal_neg)
    goal_fraction = 1.0 if n_goal == 0 else (n_goal - len(unsatisfied)) / n_goal

    goal_set: set[tuple[bool, Atom]] = {(True, a) for a in task.goal_pos} | {(False, a) for a in task.goal_neg}
    state_set: set[tuple[bool, Atom]] = {(True, a) for a in task.state_atoms(state) if a[0] in goal_preds}
    state_set |= {(False, a) for a in task.goal_neg if not task.holds(state, a)}
    union = goal_set | state_set
    progress = 1.0 if not union else len(goal_set & state_set) / len(union)
    return goal_fraction, progress, unsatisfied


def validate_steps(task: StripsTask, steps: list[PlanStep]) -> Verdict:
    state = task.init
    first_invalid, reason, unmet = None, None, []
    applied = 0
    for step in steps:
        problem = check_step(task, step)
        if problem is None:
            action = task.instantiate(step.name, step.args)
            if action.applicable(state):
                state = action.apply(state)
                applied += 1
                continue
            unmet = task.unmet_preconditions(action, state)
            problem = f"step {step.index} {action.text}: unmet precondition(s) " + " ".join(unmet)
        else:
            problem = f"step {step.index} {step.raw!r}: {problem}"
        first_invalid, reason = step.index, problem
        break
    valid = first_invalid is None
    goal_fraction, progress, unsatisfied = _scores(task, state)
    goal_reached = valid and not unsatisfied
    if valid and not goal_reached:
        reason = "goal not reached: " + " ".join(unsatisfied)
    return Verdict(
        valid=valid,
        goal_reached=goal_reached,
        success=goal_reached,
        first_invalid_step=first_invalid,
        reason=reason,
        unmet_preconditions=unmet,
        plan_length=len(steps),
        steps_applied=applied,
        goal_fraction=goal_fraction,
        progress_score=progress,
        final_state=task.state_strings(state),
        unsatisfied_goals=unsatisfied,
    )


def validate_plan_text(task: StripsTask, text: str, strict: bool = False) -> Verdict:
    return validate_steps(task, parse_plan(text, strict=strict))


def validate_actions(task: StripsTask, actions: list[str]) -> Verdict:
    """Validate a plan given as a list of ``(action arg ...)`` strings (the solution record format)."""
    return validate_steps(task, parse_plan("\n".join(actions), strict=True))


def simulate(task: StripsTask, actions: list[str]) -> list[int]:
    """The states (bit sets) a plan passes through, initial state first; ValueError at a bad step."""
    state = task.init
    states = [state]
    for step in parse_plan("\n".join(actions), strict=True):
        problem = check_step(task, step)
        if problem is not None:
            raise ValueError(f"step {step.index}: {problem}")
        action = task.instantiate(step.name, step.args)
        if not action.applicable(state):
            unmet = " ".join(task.unmet_preconditions(action, state))
            raise ValueError(f"step {step.index} {action.text}: unmet precondition(s) {unmet}")
        state = action.apply(state)
        states.append(state)
    return states


def trace(task: StripsTask, actions: list[str]) -> list[list[str]]:
    """The states a valid plan passes through as sorted atom strings (len(actions) + 1 states)."""
    return [task.state_strings(s) for s in simulate(task, actions)]
