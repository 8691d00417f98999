"""Whether a decomposition achieves its task: the high-level planner judged by what its subgoals do, not by text.

An instruction has more than one right decomposition ("open the red door" when its key is already carried; a GOTO
left out before a PICKUP, which the session walks to anyway), and a wrong one can look close to the reference
(the locked door opened without fetching its key first). So :func:`decomposition_problem` plays the model's
subgoals with the oracle on the whole house as if seen (no exploration, ground-truth perception, a generous move
budget) and reads the task's own goal conditions (:mod:`pipeline.kinds.grid.goals`, from the episode's true
subgoals) at the end: the decomposition is right when they all hold.
"""

from __future__ import annotations

from dataclasses import replace

from pipeline.kinds.grid.oracle import oracle_move
from pipeline.kinds.grid.schema import Grid

BUDGET_PER_CELL = 4  # moves allowed per cell of the house: no right decomposition needs more


def decomposition_problem(spec: dict, subgoals: list | None, grid: Grid) -> str | None:
    """None when ``subgoals`` achieve the task of ``spec`` (its goal conditions all hold after the oracle plays
    them on the full map), else why not, in a few words."""
    from pipeline.kinds.grid.session import GridSession

    if not subgoals:
        return "no subgoals could be read"
    width, height = (spec.get("size") or [16, 16])[:2]
    full = replace(
        grid,
        look_around=False,
        perception="gt",
        board=replace(grid.board, map="full"),
        rules=replace(grid.rules, max_steps=BUDGET_PER_CELL * int(width) * int(height), max_failures=1),
    )
    trial = {**spec, "subgoals": [list(s) for s in subgoals]}
    try:
        session = GridSession(trial, full, reference=False, task=spec.get("subgoals"))
    except ValueError as exc:  # an action the game does not have
        return str(exc)
    # A subgoal not done after as many moves as the house has cells will not be: the oracle has been next to its
    # object (a locked door without its key), so the loop stops there rather than at the whole budget.
    since, done = 0, session.subgoals_done
    while not session.done and since <= int(width) * int(height):
        move = oracle_move(session.turn())
        if move is None:
            action, obj = session.subgoal
            return f"subgoal {session.subgoals_done + 1} ({action} {obj}) cannot be done in this house"
        session.move(move)
        since = 0 if session.subgoals_done != done else since + 1
        done = session.subgoals_done
    if not session.success:
        action, obj = session.subgoal or ("", "")
        return f"subgoal {session.subgoals_done + 1} ({action} {obj}) was not done".replace(" ()", "")
    unmet = [c.text for c in session.conditions() if not c.holds]
    return None if not unmet else f"its subgoals do not achieve the task: not {unmet[0]}"
