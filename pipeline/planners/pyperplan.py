"""pyperplan, the pure-Python planner, run in a subprocess so that a timeout can stop it."""

from __future__ import annotations

import json
import sys
import time

from pipeline.pddl import PlanningTask
from pipeline.planners.procgroup import TempDir, run_in_group
from pipeline.planners.types import SolveResult, SolveStatus

CONFIGS = {
    "pyperplan": ("ehs", "hff"),
    "pyperplan-optimal": ("astar", "lmcut"),
}


def run_pyperplan(task: PlanningTask, mode: str, timeout: float, memory_mb: int) -> SolveResult:
    search, heuristic = CONFIGS[mode]
    result = SolveResult(status=SolveStatus.ERROR, mode=mode, planner=f"pyperplan:{search}+{heuristic}")
    beyond = task.strips.adl_features()
    if beyond:  # pyperplan's parser reads STRIPS only: say so instead of quoting its parse error
        result.message = (
            f"pyperplan reads STRIPS only; this task uses {', '.join(beyond)}: use a Fast Downward mode "
            "(lama-first, ff, lama, optimal)"
        )
        return result
    start = time.monotonic()
    with TempDir("pyperplan") as tmp:
        domain, problem = tmp / "domain.pddl", tmp / "problem.pddl"
        # pyperplan's parser is case-sensitive; PDDL is not.
        domain.write_text(task.domain_text.lower())
        problem.write_text(task.problem_text.lower())
        cmd = [sys.executable, "-m", "pipeline.planners.pyperplan_worker", str(domain), str(problem), search, heuristic]
        proc = run_in_group(cmd, timeout=timeout, memory_mb=memory_mb, cwd=str(tmp))
    result.seconds = time.monotonic() - start
    if proc.timed_out:
        result.status, result.message = SolveStatus.TIMEOUT, f"no plan within {timeout:g}s"
        return result
    lines = proc.stdout.strip().splitlines()
    try:
        answer = json.loads(lines[-1])
    except (IndexError, json.JSONDecodeError):
        memory = "MemoryError" in proc.stderr
        result.status = SolveStatus.MEMOUT if memory else SolveStatus.ERROR
        tail = "\n".join(proc.stderr.strip().splitlines()[-3:])
        result.message = f"out of memory ({memory_mb} MB)" if memory else f"pyperplan failed: {tail}"
        return result
    if "search_seconds" in answer:
        result.stats["search_seconds"] = answer["search_seconds"]
    if answer["status"] == "solved":
        result.status, result.plan = SolveStatus.SOLVED, [f"({a.strip('()')})" for a in answer["plan"]]
    elif answer["status"] == "unsolvable":
        result.status, result.message = SolveStatus.UNSOLVABLE, "search space exhausted"
    else:
        result.message = answer.get("message", "pyperplan failed")
    return result
