"""One interface to the symbolic planners: ``solve(task, mode, timeout) -> SolveResult``.

Modes are named configurations kept as data (``MODES``), in the manner of Fast
Downward's aliases:

- ``ff``: FF-style search in Fast Downward: enforced hill-climbing with the FF
  heuristic and helpful actions (preferred operators), falling back to greedy
  best-first search with the same heuristic when hill-climbing gets stuck;
- ``lama``: LAMA 2011 (anytime), returns the best plan found within the time limit;
- ``lama-first``: LAMA 2011's first iteration only (Fast Downward's ``lama-first``
  alias), which stops at its first plan;
- ``optimal``: A* with LM-cut (admissible, so the plan is optimal);
- ``wastar``, ``gbfs-add``, ``gbfs-cg``: other satisficing searches, which
  give other plans (the solve stage's suboptimal variants);
- ``pyperplan``: the pure-Python fallback, pyperplan's enforced hill-climbing
  with hFF and helpful actions, falling back to greedy best-first;
- ``pyperplan-optimal``: pyperplan's A* with LM-cut (the baseline for benchmarks);
- ``bw-optimal``: blocksworld and bw_align only, an optimal search over block
  moves that reaches 30+ blocks (see ``blocksworld_optimal``).

``eliminate=True`` passes a found plan through greedy action elimination
(:mod:`pipeline.planners.eliminate`): the result's ``plan`` is the shortened one,
``length_raw`` the planner's own length, and ``seconds`` includes the pass.

Every call runs in its own process group with a time and memory limit; on
timeout the whole group is killed. No planner outlives its caller, whether the
caller exits, is sent SIGTERM or is SIGKILLed, and no ``p2e-*`` folder is left
(see ``procgroup``). Found plans are re-validated by the
pipeline's validator, which also produces the state trace.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Self

from pipeline.pddl import PlanningTask, load_task
from pipeline.planners.eliminate import eliminate as eliminate_steps
from pipeline.planners.types import SolveResult, SolveStatus


@dataclass(frozen=True)
class Mode:
    name: str
    backend: str  # "fast_downward" or "pyperplan"
    optimal: bool  # a found plan is guaranteed optimal
    description: str


MODES: dict[str, Mode] = {
    m.name: m
    for m in (
        Mode(
            "ff", "fast_downward", False, "Fast Downward: enforced hill-climbing, hFF, helpful actions; GBFS fallback"
        ),
        Mode("lama", "fast_downward", False, "Fast Downward: LAMA 2011 anytime, best plan within the time limit"),
        Mode("lama-first", "fast_downward", False, "Fast Downward: LAMA 2011, first plan only (alias lama-first)"),
        Mode("optimal", "fast_downward", True, "Fast Downward: A* with LM-cut"),
        Mode("wastar", "fast_downward", False, "Fast Downward: lazy weighted A* (w=3), hFF, helpful actions"),
        Mode("gbfs-add", "fast_downward", False, "Fast Downward: eager greedy best-first with h_add"),
        Mode(
            "gbfs-cg", "fast_downward", False, "Fast Downward: lazy greedy best-first with the causal-graph heuristic"
        ),
        Mode("pyperplan", "pyperplan", False, "pyperplan: enforced hill-climbing with hFF; GBFS fallback"),
        Mode("pyperplan-optimal", "pyperplan", True, "pyperplan: A* with LM-cut"),
        Mode("bw-optimal", "blocksworld", True, "blocksworld only: A* over block moves (Gupta & Nau pruning)"),
    )
}


class Session:
    """Several planner calls on one task, sharing Fast Downward's translation.

    ``with Session(task) as s: s.solve("ff", 30); s.solve("wastar", 30)``
    """

    def __init__(self, task: PlanningTask | tuple[str | Path, str | Path], memory_mb: int = 4096):
        self.task = task if isinstance(task, PlanningTask) else load_task(*task)
        self.memory_mb = memory_mb
        self._fd = None

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc) -> None:
        if self._fd is not None:
            self._fd.__exit__(*exc)

    def solve(self, mode: str = "ff", timeout: float = 60.0, eliminate: bool = False) -> SolveResult:
        if mode not in MODES:
            raise ValueError(f"unknown planner mode '{mode}'; choose one of {', '.join(MODES)}")
        spec = MODES[mode]
        if spec.backend == "fast_downward":
            if self._fd is None:
                from pipeline.planners.fast_downward import FastDownwardSession

                self._fd = FastDownwardSession(self.task, self.memory_mb)
            result = self._fd.solve(mode, timeout)
        elif spec.backend == "pyperplan":
            from pipeline.planners.pyperplan import run_pyperplan

            result = run_pyperplan(self.task, mode, timeout, self.memory_mb)
        else:
            from pipeline.planners.blocksworld_optimal import run_blocksworld_optimal

            result = run_blocksworld_optimal(self.task, mode, timeout, self.memory_mb)
        if result.status.found:
            _attach_trace(self.task, result, spec, eliminate)
        return result


def solve(
    task: PlanningTask | tuple[str | Path, str | Path],
    mode: str = "ff",
    timeout: float = 60.0,
    memory_mb: int = 4096,
    eliminate: bool = False,
) -> SolveResult:
    """Solve a task (a parsed task, or a (domain file, problem file) pair)."""
    with Session(task, memory_mb) as session:
        return session.solve(mode, timeout, eliminate)


def _attach_trace(task: PlanningTask, result: SolveResult, spec: Mode, eliminate: bool = False) -> None:
    """Replay the plan in the pipeline's simulator: the trace, and a check that the planner was right.

    With ``eliminate``, the checked plan is then shortened and its own trace replaces the planner's.
    """
    from pipeline.pddl import simulate

    strips = task.strips
    try:
        states = simulate(strips, result.plan)
        if not strips.is_goal(states[-1]):
            raise ValueError("the plan does not reach the goal")
    except ValueError as exc:
        # The planner and our simulator disagree: never pass such a plan on.
        result.status = SolveStatus.ERROR
        result.message = f"planner returned a plan the validator rejects: {exc}"
        return
    if eliminate:
        t0 = time.monotonic()
        shorter = eliminate_steps(strips, result.plan, states)
        result.length_raw = len(result.plan)
        if len(shorter) < len(result.plan):
            result.plan, states = shorter, simulate(strips, shorter)
        spent = time.monotonic() - t0
        result.stats["eliminate_seconds"] = round(spent, 4)
        result.seconds += spent
    result.states = [strips.state_strings(s) for s in states]
    result.optimal = spec.optimal
    result.cost = plan_cost(strips, result.plan)


def plan_cost(strips, plan: list[str]) -> int | float:
    """A valid plan's total cost (its length when the domain has no :action-costs)."""
    from pipeline.pddl import parse_plan

    return strips.plan_cost(parse_plan("\n".join(plan), strict=True)) if strips.has_costs else len(plan)


__all__ = ["MODES", "Mode", "Session", "SolveResult", "SolveStatus", "plan_cost", "solve"]
