"""Check a plan like VAL's Validate and print a JSON verdict.

usage: python -m pipeline.validate DOMAIN PROBLEM PLAN [--strict]

PLAN is a file (``-`` for standard input). Exit status: 0 when the plan is
valid and reaches the goal, 1 when it does not, 2 on bad input (unreadable or
malformed PDDL, unsupported requirements).
"""

from __future__ import annotations

import argparse
import json
import sys

from pipeline.cli import run_tool
from pipeline.pddl import load_task, validate_plan_text
from pipeline.pddl.parse import read_capped, read_text

EXAMPLES = """examples:
  python -m pipeline.validate domains/blocksworld/domain.pddl domains/blocksworld/problems/p01.pddl plan.txt
  python -m pipeline.solve domains/blocksworld/domain.pddl domains/blocksworld/problems/p01.pddl \\
      | python -m pipeline.validate domains/blocksworld/domain.pddl domains/blocksworld/problems/p01.pddl -
"""


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m pipeline.validate",
        description="Validate a plan against a PDDL domain and problem; prints a JSON verdict.",
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("domain")
    p.add_argument("problem")
    p.add_argument("plan", help="plan file, or - for standard input")
    p.add_argument("--strict", action="store_true", help="accept only PDDL action lines '(name arg ...)'")
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    task = load_task(args.domain, args.problem)
    if args.plan == "-":
        # Bytes, not sys.stdin's text layer: its decoding errors would be a traceback (or, in a C
        # locale, silently escaped), and it has no size cap.
        plan_text = read_capped(sys.stdin.buffer, "standard input")
    else:
        plan_text = read_text(args.plan)
    verdict = validate_plan_text(task.strips, plan_text, strict=args.strict)
    print(json.dumps(verdict.to_dict(), indent=2))
    return 0 if verdict.success else 1


if __name__ == "__main__":
    sys.exit(run_tool(main))
