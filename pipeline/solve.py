"""Solve a PDDL problem with a symbolic planner and print the plan.

usage: python -m pipeline.solve DOMAIN PROBLEM [--mode MODE] [--timeout S] [--eliminate] [--unit-costs] [--json]

Prints one ``(action arg ...)`` a line (with --json: status, plan, length,
seconds, cost, stats). --eliminate drops the steps the plan does not need (greedy action
elimination); --json then gives the planner's own length as ``length_raw``. --unit-costs ignores
the domain's :action-costs.
Exit status: 0 plan found, 1 unsolvable or not found in time, 2 bad input.
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import sys
import time

from pipeline.cli import run_tool
from pipeline.pddl import format_plan, load_task
from pipeline.planners import MODES, SolveStatus, solve
from pipeline.planners.types import SolveResult
from pipeline.sampling.deadline import Overtime, deadline
from pipeline.schema.fields import MAX_SECONDS

EXAMPLES = """examples:
  python -m pipeline.solve domains/blocksworld/domain.pddl domains/blocksworld/problems/p03.pddl
  python -m pipeline.solve domains/blocksworld/domain.pddl domains/blocksworld/problems/p03.pddl --mode optimal --json
  python -m pipeline.solve domains/blocksworld/domain.pddl domains/blocksworld/problems/p03.pddl --eliminate --json

modes:
""" + "".join(f"  {m.name:<18} {m.description}\n" for m in MODES.values())


# Below this the planners' own Python processes cannot start (measured: 24 MB fails with a
# MemoryError inside Fast Downward's driver, 32 MB solves blocksworld), so a smaller limit is a typo.
MIN_MEMORY_MB = 64


def seconds(text: str) -> float:
    """--timeout: a finite, positive number of seconds (argparse turns the ValueError into exit 2)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") from None
    if not math.isfinite(value) or value <= 0 or value > MAX_SECONDS:
        raise argparse.ArgumentTypeError(
            f"expected a finite, positive number of seconds, at most {MAX_SECONDS} (a week), got {text!r}"
        )
    return value


def megabytes(text: str) -> int:
    """--memory: a whole number of MB, at least MIN_MEMORY_MB."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number of MB, got {text!r}") from None
    if value < MIN_MEMORY_MB:
        raise argparse.ArgumentTypeError(
            f"expected at least {MIN_MEMORY_MB} MB (the planners cannot start with less), got {text!r}"
        )
    return value


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m pipeline.solve",
        description="Find a plan for a PDDL problem.",
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("domain")
    p.add_argument("problem")
    p.add_argument("--mode", choices=list(MODES), default="ff")
    p.add_argument("--timeout", type=seconds, default=60.0, help="seconds (default 60)")
    p.add_argument(
        "--memory", type=megabytes, default=4096, help=f"memory limit in MB, at least {MIN_MEMORY_MB} (default 4096)"
    )
    p.add_argument(
        "--eliminate", action="store_true", help="drop the steps the plan does not need (greedy action elimination)"
    )
    p.add_argument("--unit-costs", action="store_true", help="ignore the domain's :action-costs (every step costs 1)")
    p.add_argument("--json", action="store_true", help="print status, plan, length, seconds and stats as JSON")
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    start = time.monotonic()
    try:
        # --timeout is the command's, reading included: unified-planning's reader took 50 s on 1,000 blocks,
        # and the planner's own limit started only after it (issue 30: --timeout 20 returned after 30.5 s).
        # The reader's libraries are imported before the clock starts: an alarm inside an import leaves a
        # half-made module behind (networkx's, in a caller that goes on, such as a test), and is no reading.
        import unified_planning.io  # noqa: F401
        import unified_planning.model  # noqa: F401

        with deadline(args.timeout):
            task = load_task(args.domain, args.problem)
            if args.unit_costs:
                task = task.without_costs()
    except Overtime:
        why = f"reading the problem took all of --timeout {args.timeout:g}s"
        result = SolveResult(SolveStatus.TIMEOUT, args.mode, "none", seconds=time.monotonic() - start, message=why)
    else:
        left = max(args.timeout - (time.monotonic() - start), 0.1)
        result = solve(task, mode=args.mode, timeout=left, memory_mb=args.memory, eliminate=args.eliminate)
    if result.status is SolveStatus.ERROR:
        print(f"error: {result.message}", file=sys.stderr)
    if args.json:
        print(json.dumps(result.to_dict(with_states=False), indent=2))
    elif result.status.found:
        sys.stdout.write(format_plan(result.plan))
    else:
        print(f"no plan: {result.status.value} ({result.message})", file=sys.stderr)
    if result.status is SolveStatus.ERROR:
        return 2
    return 0 if result.status.found else 1


def entry() -> None:
    """The console script (plan2evolve-solve), and ``python -m``."""
    code = run_tool(main)
    # A big problem is millions of parsed objects, and the interpreter's exit collects them: 2.5 s after
    # the answer on 1,000 blocks (benchmarks/big_problem.py). Frozen, the exit's collections skip them.
    gc.freeze()
    sys.exit(code)


if __name__ == "__main__":
    entry()
