"""Fast Downward (the prebuilt one that up-fast-downward installs), driven as a subprocess."""

from __future__ import annotations

import importlib.resources
import re
import sys
import tempfile
import time
from pathlib import Path

from pipeline.errors import PlannerError
from pipeline.pddl import PlanningTask, parse_plan
from pipeline.planners import SolveResult, SolveStatus
from pipeline.planners.procgroup import run_in_group

# Search configurations, as Fast Downward's own aliases keep them: data, not code.
FF_EHC = ["--evaluator", "h=ff()", "--search", "ehc(h, preferred=[h])"]
FF_GBFS = ["--evaluator", "h=ff()", "--search", "lazy_greedy([h], preferred=[h])"]
CONFIGS = {
    "ff": FF_EHC,
    "lama": ["--alias", "seq-sat-lama-2011"],
    "optimal": ["--search", "astar(lmcut())"],
}

# Fast Downward's exit codes (driver/returncodes.py), grouped by what a caller does with them.
FOUND = {0, 1, 2, 3}  # 1-3: a plan was found before running out of memory or time (anytime search)
UNSOLVABLE = {10, 11}
INCOMPLETE = {12}
OUT_OF_MEMORY = {20, 22, 24}
OUT_OF_TIME = {21, 23}

# Seconds beyond Fast Downward's own limit before we kill its process group ourselves.
GRACE_SECONDS = 2.0

_STATS = {
    "expanded": re.compile(r"Expanded (\d+) state"),
    "generated": re.compile(r"Generated (\d+) state"),
    "evaluated": re.compile(r"Evaluated (\d+) state"),
    "search_seconds": re.compile(r"Search time: ([\d.]+)s"),
    "total_seconds": re.compile(r"Total time: ([\d.]+)s"),
}


def driver_path() -> Path:
    res = importlib.resources.files("up_fast_downward").joinpath("downward/fast-downward.py")
    path = Path(str(res))
    if not path.exists():
        raise PlannerError(f"Fast Downward driver not found at {path}: reinstall up-fast-downward")
    return path


def _stats(log: str) -> dict:
    out = {}
    for key, rx in _STATS.items():
        found = rx.findall(log)
        if found:
            out[key] = float(found[-1]) if "seconds" in key else int(found[-1])
    return out


def _read_plan(path: Path) -> list[str]:
    # parse_plan normalises spacing: Fast Downward writes "(move )" for an action without arguments.
    return [step.text for step in parse_plan(path.read_text(), strict=True)]


def _best_plan(workdir: Path) -> list[str] | None:
    """The last plan written: anytime search writes sas_plan.1, sas_plan.2, ... each better than before."""
    single = workdir / "sas_plan"
    if single.exists():
        return _read_plan(single)
    numbered = sorted(workdir.glob("sas_plan.*"), key=lambda p: int(p.suffix[1:]))
    return _read_plan(numbered[-1]) if numbered else None


def _call(args: list[str], workdir: Path, timeout: float, memory_mb: int):
    cmd = [
        sys.executable,
        str(driver_path()),
        "--overall-time-limit",
        f"{max(1, int(timeout + 0.999))}s",
        "--overall-memory-limit",
        f"{memory_mb}M",
        *args,
    ]
    # Fast Downward enforces the memory limit itself; our wall-clock limit is the backstop.
    return run_in_group(cmd, timeout=timeout + GRACE_SECONDS, cwd=str(workdir))


def run_fast_downward(task: PlanningTask, mode: str, timeout: float, memory_mb: int) -> SolveResult:
    start = time.monotonic()
    result = SolveResult(status=SolveStatus.ERROR, mode=mode, planner=f"fast-downward:{mode}")
    with tempfile.TemporaryDirectory(prefix="p2e-fd-") as tmp:
        workdir = Path(tmp)
        (workdir / "domain.pddl").write_text(task.domain_text)
        (workdir / "problem.pddl").write_text(task.problem_text)
        inputs = ["domain.pddl", "problem.pddl"]
        config = CONFIGS[mode]
        if config[0] == "--alias":  # driver options go before the input files
            args = config + inputs
        else:
            args = (["--keep-sas-file"] if mode == "ff" else []) + inputs + config
        proc = _call(args, workdir, timeout, memory_mb)
        log = proc.stdout + proc.stderr
        code = proc.returncode
        if mode == "ff" and code in INCOMPLETE:
            # Enforced hill-climbing hit a dead end: FF falls back to a complete best-first search.
            left = timeout - (time.monotonic() - start)
            if left > 0.5 and (workdir / "output.sas").exists():
                proc = _call(["output.sas"] + FF_GBFS, workdir, left, memory_mb)
                log += proc.stdout + proc.stderr
                code = proc.returncode
                result.stats["fallback"] = "lazy_greedy"
            else:
                code = None  # out of time
        result.stats.update(_stats(log))
        result.seconds = time.monotonic() - start
        # Anytime search (LAMA) ends with an out-of-time code after writing its plans: take the best.
        plan = _best_plan(workdir) if code in FOUND | OUT_OF_TIME | OUT_OF_MEMORY or code is None else None
    if plan is not None:
        result.status, result.plan = SolveStatus.SOLVED, plan
        if code != 0:
            result.message = "best plan found before the time or memory limit"
    elif code in UNSOLVABLE:
        result.status, result.message = SolveStatus.UNSOLVABLE, "proved unsolvable"
    elif code in INCOMPLETE:
        result.status, result.message = SolveStatus.NOT_FOUND, "incomplete search found no plan"
    elif code in OUT_OF_MEMORY:
        result.status, result.message = SolveStatus.MEMOUT, f"out of memory ({memory_mb} MB)"
    elif code in OUT_OF_TIME or code is None:
        result.status, result.message = SolveStatus.TIMEOUT, f"no plan within {timeout:g}s"
    else:
        tail = "\n".join(log.strip().splitlines()[-5:])
        result.status, result.message = SolveStatus.ERROR, f"fast downward exit code {code}: {tail}"
    return result
