"""Plan validation on the grounded task: a fast equivalent of VAL / unified-planning's validator.

Two references a final state is scored against:

- the PDDL **goal** (standard PDDL semantics: its literals hold), which is often
  partial: bw_align asks only some blocks to face a way;
- the **target state** (the paper's X^(goal) of eqs. 9-10), the full state the
  problem's generator drew: a list of positive atoms, compared on the
  predicates it names. Atoms of those predicates that the target does not list
  are false in it (closed world), so a generator lists every true atom of each
  predicate it includes; static atoms (true in every state, like bw_align's
  ``quarter-turn``) are left out, they would only raise every Jaccard.
  Without a target (a folder without a generator, or a draw made before targets
  existed) the goal is the reference for every score.

Verdict fields:
- ``valid``: every step is a known, well-formed action whose preconditions hold;
- ``goal_reached``: valid and the goal holds after the last step;
- ``success``: the paper's eq. 9: valid and the final state equals the target on
  the target's predicates (without a target: ``goal_reached``). Callers that pass
  no target (CoT checks, domain suites, the CLI) get the PDDL meaning;
- ``scored_against``: ``"target"`` or ``"goal"``, which reference ``success`` and
  ``progress_score`` used;
- ``first_invalid_step``: 0-based index of the first bad step, or None;
- ``reason``: why that step is bad (unmet preconditions or an unknown name), or
  why the goal (or target) is not reached;
- ``cost``: the summed cost of the steps applied (with ``:action-costs`` each step's
  ``(increase (total-cost) N)``, else 1 per step): for a valid plan the metric value VAL
  reports as "Value"; after an invalid step, the cost of the valid prefix;
- ``final_state``: the state after the last valid step (the paper's X_m), derived atoms included;
- ``goal_fraction``: share of goal literals true in that state;
- ``progress_score``: the paper's eq. 10, the Jaccard similarity between that
  state and the target, both restricted to the target's predicates (without a
  target: ``goal_progress_score``); under the full-state reading (``reference_end``
  given: eval.progress=paper) see :func:`full_state_progress`;
- ``goal_progress_score``: the Jaccard similarity between that state and the
  goal, both restricted to atoms of predicates that occur in the goal (always
  computed; the score before targets existed). A negative goal literal
  ``(not p)`` is the element ``not p`` of the goal set; the state set holds
  ``not p`` exactly when ``p`` is false. A plan that reaches a partial goal
  scores below 1 here when the state holds goal-predicate atoms the goal does not
  ask for (every block faces some way).

A goal conjunct that is a formula (or, forall, ...) counts as one literal in
``goal_fraction`` and ``unsatisfied_goals`` (its PDDL text, grounded); the Jaccard
scores see only the goal's literals. A precondition formula that fails is listed in
``unmet_preconditions`` as its PDDL text with the step's arguments in place.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import asdict, dataclass, field

from pipeline.errors import AtomError
from pipeline.pddl.ground import Atom, StripsTask, format_atom, parse_literal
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
    goal_progress_score: float
    scored_against: str  # "target" or "goal"
    cost: int | float = 0
    final_state: list[str] = field(default_factory=list)
    unsatisfied_goals: list[str] = field(default_factory=list)
    target_differences: list[str] = field(default_factory=list)  # "+(atom)" missing, "-(atom)" extra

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
    for arg, pname, ptype in zip(step.args, schema.params, schema.param_types, strict=False):
        if arg not in task.objects:
            return f"unknown object '{arg}'"
        if not task.is_of_type(arg, ptype):
            return f"object '{arg}' is of type '{task.objects[arg]}', but ?{pname} of '{step.name}' needs '{ptype}'"
    return None


def _goal_scores(task: StripsTask, state: int) -> tuple[float, float, list[str]]:
    """(goal_fraction, goal_progress_score, unsatisfied goal literals) of a state."""
    goal_preds = {p for p, _ in task.goal_pos} | {p for p, _ in task.goal_neg}
    unsatisfied = [format_atom(a) for a in task.goal_pos if not task.holds(state, a)]
    unsatisfied += [f"(not {format_atom(a)})" for a in task.goal_neg if task.holds(state, a)]
    unsatisfied += [text for formula, text in task.goal_parts if not formula.holds(state)]
    n_goal = len(task.goal_pos) + len(task.goal_neg) + len(task.goal_parts)
    goal_fraction = 1.0 if n_goal == 0 else (n_goal - len(unsatisfied)) / n_goal

    goal_set: set[tuple[bool, Atom]] = {(True, a) for a in task.goal_pos} | {(False, a) for a in task.goal_neg}
    state_set: set[tuple[bool, Atom]] = {(True, a) for a in task.state_atoms(state) if a[0] in goal_preds}
    state_set |= {(False, a) for a in task.goal_neg if not task.holds(state, a)}
    union = goal_set | state_set
    progress = 1.0 if not union else len(goal_set & state_set) / len(union)
    return goal_fraction, progress, unsatisfied


def target_atoms(task: StripsTask, target: Iterable[str | Atom]) -> frozenset[Atom]:
    """The target state as atoms, each checked against the task (a typo would cap every score below 1).

    ``target`` holds ``"(on b1 b2)"`` strings (the Problem record's) or ``(predicate, args)`` tuples (a Draft's).
    """
    out: set[Atom] = set()
    for item in target:
        if isinstance(item, str):
            positive, atom = parse_literal(item)
            if not positive:
                raise AtomError(f"target atom {item!r}: a target state lists the atoms that hold, not negations")
        else:
            atom = (str(item[0]).lower(), tuple(str(a).lower() for a in item[1]))
        arity = task.predicates.get(atom[0])
        if arity is None:
            raise AtomError(f"target atom {format_atom(atom)}: the domain has no predicate '{atom[0]}'")
        if arity != len(atom[1]):
            raise AtomError(f"target atom {format_atom(atom)}: '{atom[0]}' takes {arity} argument(s)")
        unknown = [a for a in atom[1] if a not in task.objects]
        if unknown:
            raise AtomError(f"target atom {format_atom(atom)}: unknown object(s) {', '.join(unknown)}")
        for arg, want in zip(atom[1], task.predicate_types.get(atom[0], ()), strict=False):
            if not task.is_of_type(arg, want):
                raise AtomError(
                    f"target atom {format_atom(atom)}: '{arg}' is of type '{task.objects[arg]}', "
                    f"'{atom[0]}' needs '{want}' there"
                )
        out.add(atom)
    return frozenset(out)


def target_scores(task: StripsTask, state: int, target: frozenset[Atom]) -> tuple[bool, float, list[str]]:
    """(state equals target, Jaccard, differences) on the target's predicates: eqs. 9 and 10 for one state.

    Differences are ``+(atom)`` for a target atom the state lacks and ``-(atom)`` for a state atom the target
    lacks, sorted: the reason a valid plan misses the target.
    """
    preds = {p for p, _ in target}
    state_set = {a for a in task.state_atoms(state) if a[0] in preds}
    union = state_set | target
    jaccard = 1.0 if not union else len(state_set & target) / len(union)
    diffs = ["+" + format_atom(a) for a in sorted(target - state_set)]
    diffs += ["-" + format_atom(a) for a in sorted(state_set - target)]
    return state_set == target, jaccard, diffs


def target_conflicts(task: StripsTask, target: frozenset[Atom]) -> list[str]:
    """Goal literals the target contradicts, on the target's predicates: a generator bug when not empty.

    A goal atom of a predicate the target does not name cannot be checked (the target leaves it open).
    """
    preds = {p for p, _ in target}
    out = [format_atom(a) for a in task.goal_pos if a[0] in preds and a not in target]
    out += [f"(not {format_atom(a)})" for a in task.goal_neg if a in target]
    return out


def full_state_progress(task: StripsTask, state: int, target: frozenset[Atom], reference_end: int) -> float:
    """Eq. 10 on full states (eval.progress=paper): the Jaccard of every atom that holds, statics included.

    X_m is every atom of ``state``. X^(goal) is the target's atoms plus, on each predicate the target does not
    name (statics such as bw_align's ``quarter-turn``, ``holding``, the household domains' ``clear`` and
    ``hand-empty``, machine_parts_assembly's stock places), the atoms of ``reference_end``, the state the
    problem's reference plan ends in. Ours: the paper prints the sets as full states but not its generators'
    goal states, and where our target leaves a predicate open the reference plan's end is one goal state.
    """
    preds = {p for p, _ in target}
    goal = set(target) | {a for a in task.state_atoms(reference_end) if a[0] not in preds}
    mine = set(task.state_atoms(state))
    union = goal | mine
    return 1.0 if not union else len(goal & mine) / len(union)


def validate_steps(
    task: StripsTask,
    steps: list[PlanStep],
    target: Iterable[str | Atom] | None = None,
    reference_end: int | None = None,
) -> Verdict:
    """The verdict of a plan; ``target`` (the problem's full target state) makes eqs. 9-10 compare with it.

    An empty or missing ``target`` means "unknown": success and progress score use the PDDL goal.
    ``reference_end`` (the state the reference plan ends in) switches eq. 10 to full states
    (:func:`full_state_progress`); a plan that reaches the target scores 1 there, its end being a goal state
    (eq. 9's equality), whichever way it leaves what the target leaves open.
    """
    goal_target = target_atoms(task, target) if target else frozenset()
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
            if action.cost is None:  # never applicable: VAL too stops at a step whose cost it cannot read
                problem = f"step {step.index} {action.text}: its cost reads a function value :init does not give"
            else:
                unmet = task.unmet_preconditions(action, state)
                problem = f"step {step.index} {action.text}: unmet precondition(s) " + " ".join(unmet)
        else:
            problem = f"step {step.index} {step.raw!r}: {problem}"
        first_invalid, reason = step.index, problem
        break
    valid = first_invalid is None
    # Summed after the loop, so that the STRIPS loop is the one it was before costs (steps[:applied] ran).
    cost = task.plan_cost(steps[:applied]) if task.has_costs else applied
    goal_fraction, goal_progress, unsatisfied = _goal_scores(task, state)
    goal_reached = valid and not unsatisfied
    if goal_target:
        equal, progress, diffs = target_scores(task, state, goal_target)
        success, against = valid and equal, "target"
        if reference_end is not None:
            progress = 1.0 if success else full_state_progress(task, state, goal_target, reference_end)
    else:
        progress, diffs, success, against = goal_progress, [], goal_reached, "goal"
    if valid and not goal_reached:
        reason = "goal not reached: " + " ".join(unsatisfied)
    elif valid and not success:  # the goal holds, the state differs from the target elsewhere
        reason = "goal reached but not the target state: " + " ".join(diffs)
    return Verdict(
        valid=valid,
        goal_reached=goal_reached,
        success=success,
        first_invalid_step=first_invalid,
        reason=reason,
        unmet_preconditions=unmet,
        plan_length=len(steps),
        steps_applied=applied,
        goal_fraction=goal_fraction,
        progress_score=progress,
        goal_progress_score=goal_progress,
        scored_against=against,
        cost=cost,
        final_state=task.state_strings(state),
        unsatisfied_goals=unsatisfied,
        target_differences=diffs,
    )


def validate_plan_text(
    task: StripsTask, text: str, strict: bool = False, target: Iterable[str | Atom] | None = None
) -> Verdict:
    return validate_steps(task, parse_plan(text, strict=strict), target)


def validate_actions(task: StripsTask, actions: list[str], target: Iterable[str | Atom] | None = None) -> Verdict:
    """Validate a plan given as a list of ``(action arg ...)`` strings (the solution record format)."""
    return validate_steps(task, parse_plan("\n".join(actions), strict=True), target)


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
