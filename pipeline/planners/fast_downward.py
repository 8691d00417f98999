"""Fast Downward (the prebuilt one that up-fast-downward installs), driven as a subprocess."""

from __future__ import annotations

import importlib.util
import re
import signal
import sys
import time
from pathlib import Path
from typing import Self

from pipeline.errors import PlannerError
from pipeline.pddl import PlanningTask, parse_plan
from pipeline.pddl.parse import flatten_nested_and
from pipeline.planners.procgroup import TempDir, run_in_group
from pipeline.planners.types import SolveResult, SolveStatus

# Search configurations, as Fast Downward's own aliases keep them: data, not code.
FF_EHC = ["--evaluator", "h=ff()", "--search", "ehc(h, preferred=[h])"]
FF_GBFS = ["--evaluator", "h=ff()", "--search", "lazy_greedy([h], preferred=[h])"]
# Fast Downward's lama-first alias (driver/aliases.py of the installed build; a test keeps them equal), given to
# the search binary itself: through the driver every call would pay a second Python start-up.
LAMA_FIRST = [
    "--search",
    "let(hlm, eval_modify_costs(landmark_sum(lm_factory=lm_reasonable_orders_hps(lm_rhw()),pref=false),cost_type=one),"
    "let(hff, eval_modify_costs(ff(),cost_type=one),"
    """lazy_greedy([hff,hlm],preferred=[hff,hlm],
                               cost_type=one,reopen_closed=false)))""",
]
CONFIGS = {
    "ff": FF_EHC,
    "lama": ["--alias", "seq-sat-lama-2011"],
    "lama-first": LAMA_FIRST,
    "optimal": ["--search", "astar(lmcut())"],
    # Other satisficing searches: different plans for the same problem (the solve stage's variants).
    "wastar": ["--evaluator", "h=ff()", "--search", "lazy_wastar([h], preferred=[h], w=3)"],
    "gbfs-add": ["--evaluator", "h=add()", "--search", "eager_greedy([h])"],
    "gbfs-cg": ["--evaluator", "h=cg()", "--search", "lazy_greedy([h], preferred=[h])"],
}

# Fast Downward's exit codes (driver/returncodes.py), grouped by what a caller does with them.
FOUND = {0, 1, 2, 3}  # 1-3: a plan was found before running out of memory or time (anytime search)
UNSOLVABLE = {10, 11}
INCOMPLETE = {12}
OUT_OF_MEMORY = {20, 22, 24}
# The driver passes on a component killed by its CPU-time limit (RLIMIT_CPU, how --overall-time-limit binds) as
# the signal's exit status: translate killed by SIGXCPU is -24, which the driver exits with as 232. A short
# limit can end the translator before it reports code 21 itself.
OUT_OF_TIME = {21, 23, -signal.SIGXCPU, 256 - signal.SIGXCPU}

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
    # Found, not imported: importing up_fast_downward imports unified_planning.engines (and with it
    # ConfigSpace and scipy), over a second of start-up that driving the binaries does not need.
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or not spec.submodule_search_locations:
        raise PlannerError("the up_fast_downward package is not installed: pip install up-fast-downward")
    path = Path(next(iter(spec.submodule_search_locations))) / "downward" / "fast-downward.py"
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


def search_binary() -> Path:
    path = driver_path().parent / "builds" / "release" / "bin" / "downward"
    if not path.exists():
        raise PlannerError(f"Fast Downward search binary not found at {path}: reinstall up-fast-downward")
    return path


def _driver(args: list[str], workdir: Path, timeout: float, memory_mb: int):
    cmd = [
        sys.executable,
        str(driver_path()),
        "--overall-time-limit",
        f"{max(1, int(timeout + 0.999))}s",
        "--overall-memory-limit",
        f"{memory_mb}M",
        *args,
    ]
    # Fast Downward enforces its own limits; our wall-clock limit is the backstop.
    return run_in_group(cmd, timeout=timeout + GRACE_SECONDS, cwd=str(workdir))


class FastDownwardSession:
    """One task, translated once, searched with as many configurations as wanted.

    The translator (Python) costs far more than a search on small tasks, and the
    driver adds a Python start-up per call; so a session translates once and
    runs the search binary directly on ``output.sas`` for each configuration
    (LAMA, an alias of the driver, still goes through the driver). Each call has
    its own time and memory limit and runs in its own process group.
    """

    def __init__(self, task: PlanningTask, memory_mb: int):
        self.task, self.memory_mb = task, memory_mb
        self._tmp = TempDir("fd")
        self.dir = self._tmp.path
        self.translated: int | None = None  # exit code of the translator, once run
        self.translate_log = ""
        self.translate_seconds = 0.0

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc) -> None:
        self._tmp.cleanup()

    def _translate(self, timeout: float) -> int | None:
        if self.translated is None:
            # Nested (and (and ...)) flattened, as the reader reads them: Fast Downward's translator recurses on
            # them and a goal 500 levels deep ended in a RecursionError dump (issue 30).
            (self.dir / "domain.pddl").write_text(flatten_nested_and(self.task.domain_text))
            problem = _with_domain_name(self.task.problem_text, self.task.domain_name)
            (self.dir / "problem.pddl").write_text(flatten_nested_and(problem))
            t0 = time.monotonic()
            proc = _driver(["--translate", "domain.pddl", "problem.pddl"], self.dir, timeout, self.memory_mb)
            self.translate_seconds = time.monotonic() - t0
            self.translate_log = proc.stdout + proc.stderr
            self.translated = proc.returncode if proc.returncode is not None else 21  # out of time
        return self.translated

    def _search(self, args: list[str], timeout: float):
        for old in self.dir.glob("sas_plan*"):
            old.unlink()
        if args[0] == "--alias":
            return _driver(args + ["output.sas"], self.dir, timeout, self.memory_mb)
        return run_in_group(
            [str(search_binary()), *args],
            timeout=timeout,
            memory_mb=self.memory_mb,
            cwd=str(self.dir),
            stdin_path=str(self.dir / "output.sas"),
        )

    def solve(self, mode: str, timeout: float) -> SolveResult:
        start = time.monotonic()
        result = SolveResult(status=SolveStatus.ERROR, mode=mode, planner=f"fast-downward:{mode}")
        code = self._translate(timeout)
        log = self.translate_log
        if code == 0:
            left = timeout - (time.monotonic() - start)
            proc = self._search(CONFIGS[mode], max(left, 0.1))
            log += proc.stdout + proc.stderr
            code = proc.returncode
            if mode == "ff" and code in INCOMPLETE:
                # Enforced hill-climbing hit a dead end: FF falls back to a complete best-first search.
                left = timeout - (time.monotonic() - start)
                if left > 0.1:
                    proc = self._search(FF_GBFS, left)
                    log += proc.stdout + proc.stderr
                    code = proc.returncode
                    result.stats["fallback"] = "lazy_greedy"
                else:
                    code = None  # out of time
        result.stats.update(_stats(log))
        result.seconds = time.monotonic() - start
        # Anytime search (LAMA) ends with an out-of-time code after writing its plans: take the best.
        plan = _best_plan(self.dir) if code in FOUND | OUT_OF_TIME | OUT_OF_MEMORY or code is None else None
        return _result(result, code, plan, log, timeout, self.memory_mb)


_PROBLEM_DOMAIN = re.compile(r"\(\s*:domain\s+[^\s()]+\s*\)", re.IGNORECASE)


def _with_domain_name(problem_text: str, domain_name: str) -> str:
    """The problem naming the given domain: Fast Downward refuses a mismatch that PDDL readers ignore.

    Generated and pruned domains need not keep the name their example problems use.
    """
    return _PROBLEM_DOMAIN.sub(f"(:domain {domain_name})", problem_text, count=1)


def _result(result: SolveResult, code, plan, log: str, timeout: float, memory_mb: int) -> SolveResult:
    if plan is not None:
        result.status, result.plan = SolveStatus.SOLVED, plan
        if code != 0:
            result.message = "best plan found before the time or memory limit"
    elif code in UNSOLVABLE:
        result.status, result.message = SolveStatus.UNSOLVABLE, "proved unsolvable"
    elif code in INCOMPLETE:
        result.status, result.message = SolveStatus.NOT_FOUND, "incomplete search found no plan"
    elif code in OUT_OF_MEMORY or code == -9:
        result.status, result.message = SolveStatus.MEMOUT, f"out of memory ({memory_mb} MB)"
    elif code in OUT_OF_TIME or code is None:
        result.status, result.message = SolveStatus.TIMEOUT, f"no plan within {timeout:g}s"
    else:
        tail = "\n".join(log.strip().splitlines()[-5:])
        result.status, result.message = SolveStatus.ERROR, f"fast downward exit code {code}: {tail}"
    return result


def run_fast_downward(task: PlanningTask, mode: str, timeout: float, memory_mb: int) -> SolveResult:
    with FastDownwardSession(task, memory_mb) as session:
        return session.solve(mode, timeout)
