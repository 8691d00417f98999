"""Solve a PDDL problem with a symbolic planner and print the plan.

usage: python -m pipeline.solve DOMAIN PROBLEM [--mode ff|lama|optimal|pyperplan] [--timeout S] [--json]

Prints one ``(action arg ...)`` a line (with --json: status, plan, length,
seconds, stats). Exit status: 0 plan found, 1 unsolvable or not found in time,
2 bad input.
"""

from __future__ import annotations

import argparse
import json
import sys

from pipeline.cli import run_tool
from pipeline.pddl import format_plan, load_task
from pipeline.planners import MODES, SolveStatus, solve

EXAMPLES = """examples:
  python -m pipeline.solve domains/blocksworld/domain.pddl domains/blocksworld/problems/p03.pddl
  python -m pipeline.solve domains/blocksworld/domain.pddl domains/blocksworld/problems/p03.pddl --mode optimal --json

modes:
""" + "".join(f"  {m.name:<18} {m.description}\n" for m in MODES.values())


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
    p.add_argument("--timeout", type=float, default=60.0, help="seconds (default 60)")
    p.add_argument("--memory", type=int, default=4096, help="memory limit in MB (default 4096)")
    p.add_argument("--json", action="store_true", help="print status, plan, length, seconds and stats as JSON")
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.timeout <= 0:
        build_parser().error("--timeout must be positive")
    task = load_task(args.domain, args.problem)
    result = solve(task, mode=args.mode, timeout=args.timeout, memory_mb=args.memory)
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


if __name__ == "__main__":
    sys.exit(run_tool(main))
