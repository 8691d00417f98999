"""solve for grid episodes: the oracle plays the episode on the agent's own map; every step's Turn is kept.

The oracle (:func:`pipeline.kinds.grid.oracle.oracle_move`) follows shortest paths to the
target once the agent has seen it and explores the nearest frontier before
(:func:`pipeline.kinds.grid.session.run_oracle`). The Solution's ``plan`` is the cells
moved to (``[x, y]``), its ``data["steps"]`` every step's Turn (board, position,
subgoal, history) and the move chosen: make_cot builds and checks each record from
these alone. An episode the oracle cannot finish (unsolvable, out of steps) is
rejected with the reason, never looped on.
"""

from __future__ import annotations

import time

from pipeline.kinds.grid.schema import Grid
from pipeline.kinds.grid.session import run_oracle
from pipeline.records import Problem, Reason, Rejection, Solution
from pipeline.work import Outcome


def solve_episode(problem: Problem, grid: Grid) -> Outcome:
    t0 = time.perf_counter()
    oracle = run_oracle(problem.data, grid)
    if oracle.get("unsolvable") or not oracle.get("success"):
        why = (
            "no path to the target on the full map"
            if oracle.get("unsolvable")
            else "the oracle did not finish the episode within T steps and F failures"
        )
        return Outcome.reject(Rejection(Reason.UNSOLVED, why, family=problem.family, problem_id=problem.id))
    plan = [f"[{x}, {y}]" for x, y in oracle["moves"]]
    steps = [{"turn": s["turn"], "move": list(s["move"])} for s in oracle["steps"]]
    return Outcome.keep(
        Solution(
            problem.id,
            problem.family,
            problem.split,
            problem.length_bin,
            problem.reference_length,
            "oracle",
            plan,
            len(plan),
            [],
            "grid-oracle",
            round(time.perf_counter() - t0, 4),
            data={"steps": steps},
        )
    )
