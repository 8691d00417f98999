"""Greedy action elimination: drop the steps of a valid plan that the goal does not need.

The pass of Fink & Yang (1992), as Nakhost & Müller (ICAPS 2010) use it to post-process
satisficing plans: for each step i, remove it together with every later step that the
removal makes inapplicable; if what is left still reaches the goal, keep the shorter plan
and try step i again, else put everything back and go on with step i + 1. Passes repeat
until one removes nothing. The result is a subsequence of the input, valid, never longer,
and without any step whose removal (with its dependants) keeps the plan valid.

Satisficing planners (the FF-style search above all) leave detours in their plans, such
as a block picked up and put straight back; those plans become training data, so the
detours would be taught as if they were planning.

Runs on the pipeline's grounded simulator (states are bit sets) through its public
functions only: :func:`pipeline.pddl.simulate`, ``StripsTask.instantiate`` and
``is_goal``, ``GroundAction.applicable`` and ``apply``.
"""

from __future__ import annotations

from pipeline.pddl import StripsTask, parse_plan, simulate


def eliminate(task: StripsTask, plan: list[str], states: list[int] | None = None) -> list[str]:
    """The plan without its redundant steps (a subsequence of ``plan``, same step texts).

    ``states``: the states ``simulate(task, plan)`` gives, when the caller has them already.
    Raises ValueError when the plan does not apply or does not reach the goal: there is
    nothing to shorten in a plan that is not a plan.
    """
    if states is None:
        states = simulate(task, plan)
    if len(states) != len(plan) + 1:
        raise ValueError(f"expected {len(plan) + 1} states for a plan of {len(plan)} steps, got {len(states)}")
    if not task.is_goal(states[-1]):
        raise ValueError("the plan does not reach the goal")
    actions = [task.instantiate(s.name, s.args) for s in parse_plan("\n".join(plan), strict=True)]
    texts = list(plan)
    while True:
        actions, texts, states, removed = _one_pass(task, actions, texts, states)
        if not removed:
            return texts


def _one_pass(task: StripsTask, actions: list, texts: list[str], states: list[int]):
    """One sweep over the steps; returns the shorter plan, its states and whether anything went."""
    removed_any = False
    i = 0
    while i < len(actions):
        kept = _without(task, actions, states, i)
        if kept is None:
            i += 1
            continue
        removed_any = True
        actions = [actions[j] for j in kept]
        texts = [texts[j] for j in kept]
        # The prefix before i is untouched, so its states stand; recompute the rest once.
        state = states[i]
        states = states[: i + 1]
        for a in actions[i:]:
            state = a.apply(state)
            states.append(state)
    return actions, texts, states, removed_any


def _without(task: StripsTask, actions: list, states: list[int], i: int) -> list[int] | None:
    """The indices kept when step i goes (and every later step that then fails), or None if the goal is lost."""
    kept = list(range(i))
    state = states[i]
    n = len(actions)
    for j in range(i + 1, n):
        a = actions[j]
        if not a.applicable(state):
            continue
        state = a.apply(state)
        kept.append(j)
        if state == states[j + 1]:
            # Back on the original trajectory: the rest applies as before and reaches the goal.
            kept.extend(range(j + 1, n))
            return kept
    return kept if task.is_goal(state) else None
