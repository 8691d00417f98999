"""The PDDL kind's solver: the reference, FF-style and suboptimal plans of one problem, with state traces.

- ``optimal``: the plan sample_problems labelled the problem with, replayed here
  for its trace (plan kind ``optimal`` when the labeller proved it optimal;
  else ``suboptimal`` with ``best_known: true``);
- ``ff``: the satisficing plan of ``planner.mode`` (lama-first by default; the plan kind keeps
  the name of the FF-style search it once was), within ``planner.timeout``
  (``solve.ff=false`` skips it; with ``solve.variants=0`` too no planner runs at all);
- up to ``solve.variants`` further distinct plans from the satisficing searches
  in ``solve.variant_modes`` (plan kind ``suboptimal``).

With ``solve.eliminate`` every planner plan (not the labelled one) goes through greedy
action elimination first; its record keeps the planner's length in ``length_raw``.

The planner wrapper replays every plan it returns and gives its trace, so a
planner's plan is checked exactly once; the labelled plan is replayed once
here. Pure: runs in worker processes, never raises for planner trouble.
"""

from __future__ import annotations

import time
from pathlib import Path

from pipeline.pddl import PlanningTask, simulate
from pipeline.planners import Session, SolveResult, plan_cost
from pipeline.problems import problem_task
from pipeline.records import Problem, Reason, Rejection, Solution
from pipeline.work import Outcome


def _replay(task: PlanningTask, plan: list[str]) -> list[list[str]] | None:
    """The plan's state trace, or None when it does not apply or does not reach the goal."""
    try:
        states = simulate(task.strips, plan)
    except ValueError:
        return None
    if not task.strips.is_goal(states[-1]):
        return None
    return [task.strips.state_strings(s) for s in states]


class _Plans:
    """The plans of one problem being collected: no plan twice, failures kept with their reason."""

    def __init__(self, problem: Problem, task: PlanningTask):
        self.problem, self.task = problem, task
        self.solutions: list[Solution] = []
        self.failures: list[Rejection] = []
        self.seen: set[tuple[str, ...]] = set()

    def keep(self, plan_kind: str, plan: list[str], states, planner: str, seconds: float, **extra) -> None:
        p = self.problem
        self.seen.add(tuple(plan))
        self.solutions.append(
            Solution(
                problem_id=p.id,
                family=p.family,
                split=p.split,
                length_bin=p.length_bin,
                reference_length=p.reference_length,
                plan_kind=plan_kind,
                plan=plan,
                length=len(plan),
                states=states,
                planner=planner,
                seconds=round(seconds, 4),
                cost=plan_cost(self.task.strips, plan),
                **extra,
            )
        )

    def fail(self, plan_kind: str, reason: Reason, detail: str, status: str) -> None:
        p = self.problem
        info = {"plan_kind": plan_kind, "status": status}
        self.failures.append(Rejection(reason, detail, family=p.family, problem_id=p.id, info=info))

    def planner(self, plan_kind: str, mode: str, r: SolveResult, **extra) -> None:
        """Keep a planner's plan (its trace came with it), or say why there is none."""
        if not r.status.found:
            self.fail(plan_kind, r.status.reason, f"{mode}: {r.message}", r.status.value)
        else:
            self.keep(plan_kind, r.plan, r.states, r.planner, r.seconds, length_raw=r.length_raw, **extra)

    def variants(self) -> int:
        return sum(1 for s in self.solutions if s.plan_kind == "suboptimal" and not s.best_known)


def _reference(plans: _Plans, task: PlanningTask, problem: Problem) -> None:
    t0 = time.monotonic()
    states = _replay(task, problem.reference_plan)
    if states is None:
        plans.fail("optimal", Reason.INVALID_REFERENCE, "the sample stage's plan does not validate", "invalid")
    elif problem.optimal:
        plans.keep("optimal", problem.reference_plan, states, problem.labeler, time.monotonic() - t0)
    else:
        plans.keep(
            "suboptimal", problem.reference_plan, states, problem.labeler, time.monotonic() - t0, best_known=True
        )


def solve_problem(problem: Problem, files: Path, settings: dict) -> Outcome:
    """Every plan of one problem (Solution records) and every planner call that found none (rejections).

    ``settings``: ``{"solve": ctx.cfg.solve, "planner": ctx.cfg.planner}`` (their schemas' dataclasses); every
    planner call has ``planner.timeout`` seconds.
    """
    solve_cfg, planner_cfg = settings["solve"], settings["planner"]
    task = problem_task(problem, files)
    if solve_cfg.unit_costs:
        task = task.without_costs()
    plans = _Plans(problem, task)
    if problem.reference_plan:
        _reference(plans, task, problem)
    timeout = planner_cfg.timeout
    want_ff = solve_cfg.ff
    if not want_ff and solve_cfg.variants == 0:
        return Outcome(records=plans.solutions, rejections=plans.failures)  # the labelled plan only: no planner
    eliminate = solve_cfg.eliminate
    with Session(task, planner_cfg.memory_mb) as session:
        if want_ff:
            mode = planner_cfg.mode
            ff = session.solve(mode, timeout, eliminate)
            # The FF plan is often the optimal one: say so.
            plans.planner("ff", mode, ff, **({"same_as": "optimal"} if tuple(ff.plan) in plans.seen else {}))
        for mode in solve_cfg.variant_modes:
            if plans.variants() >= solve_cfg.variants:
                break
            r = session.solve(mode, timeout, eliminate)
            if not r.status.found or tuple(r.plan) not in plans.seen:
                plans.planner("suboptimal", mode, r)
    return Outcome(records=plans.solutions, rejections=plans.failures)
