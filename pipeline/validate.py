"""Check plans like VAL's Validate and print JSON verdicts.

usage: python -m pipeline.validate DOMAIN PROBLEM PLAN [PLAN ...] [--strict] [--format json|val [-v]]
       python -m pipeline.validate DOMAIN PROBLEM --jsonl PLANS.jsonl [--strict]
       python -m pipeline.validate DOMAIN PROBLEM --answers ANSWERS.jsonl [--extract lenient|strict]

PLAN is a file (``-`` for standard input). One plan: its verdict as an indented
JSON object. Several plans, or ``--jsonl`` (one JSON object a line with a
``plan``: a list of action strings or the plan's text, and an optional ``id``):
one verdict a line, in input order, and a count on standard error. The domain
and problem are parsed once for all plans, so a batch costs what validation
costs. Exit status: 0 when every plan is valid and reaches the goal, 1 when one
does not, 2 on bad input (unreadable or malformed PDDL or JSONL, unsupported
requirements); bad input stops before any verdict is printed.

``--format val`` prints VAL's text instead (pipeline/pddl/val_text.py: "Plan
valid", "Plan failed to execute", "Goal not satisfied", the lists of successful
and failed plans), ``-v`` VAL's verbose form (each step's effects, the failing
step and its unsatisfied preconditions), with the exit status above.

``--answers`` scores a model's answers as evaluate scores them
(``pipeline.evaluation.scoring.score``: the answer's last <FINAL> block, read
by ``--extract``, eval.extract's reader): one JSON object a line with an
``answer`` (its whole text) and an optional ``id``. One line a verdict (id,
success, valid, length, first invalid step, reason, the lines the lenient
reader skipped) and the total on standard error; exit status 0 once the file
is read, whatever the verdicts, 2 on bad input.
"""

from __future__ import annotations

import argparse
import gc
import json
import sys
from dataclasses import dataclass

from pipeline.cli import run_tool
from pipeline.errors import InputFileError
from pipeline.evaluation.scoring import score
from pipeline.pddl import StripsTask, load_task, validate_plan_text
from pipeline.pddl.parse import read_capped, read_text
from pipeline.pddl.plan_text import EXTRACTORS, parse_plan
from pipeline.pddl.val_text import plan_block, summary
from pipeline.pddl.validate import validate_steps

EXAMPLES = """examples:
  python -m pipeline.validate domains/blocksworld/domain.pddl domains/blocksworld/problems/p01.pddl plan.txt
  python -m pipeline.solve domains/blocksworld/domain.pddl domains/blocksworld/problems/p01.pddl \\
      | python -m pipeline.validate domains/blocksworld/domain.pddl domains/blocksworld/problems/p01.pddl -
  python -m pipeline.validate domain.pddl problem.pddl plans/*.txt            # one verdict a line
  python -m pipeline.validate domain.pddl problem.pddl --jsonl plans.jsonl    # {"id": ..., "plan": [...]} a line
  python -m pipeline.validate domain.pddl problem.pddl --answers answers.jsonl  # {"id": ..., "answer": "..."}
"""


@dataclass(frozen=True)
class PlanInput:
    """One plan to check: where it came from (echoed with its verdict) and its text."""

    source: dict
    text: str


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m pipeline.validate",
        description="Validate plans against a PDDL domain and problem; prints JSON verdicts.",
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("domain")
    p.add_argument("problem")
    p.add_argument("plans", nargs="*", metavar="plan", help="plan files, or - for standard input")
    p.add_argument(
        "--jsonl", metavar="FILE", help="plans as JSON lines ({'plan': [...] or text, 'id': ...}); - for stdin"
    )
    p.add_argument(
        "--answers",
        metavar="FILE",
        help="model answers as JSON lines ({'answer': text, 'id': ...}), scored as evaluate scores them; - for stdin",
    )
    p.add_argument("--strict", action="store_true", help="accept only PDDL action lines '(name arg ...)'")
    p.add_argument(
        "--format", choices=("json", "val"), default="json", help="val: VAL's text (plan files only), not JSON"
    )
    p.add_argument("-v", "--verbose", action="store_true", help="with --format val: VAL's -v (each step's effects)")
    p.add_argument(
        "--extract",
        choices=EXTRACTORS,
        default="lenient",
        help="with --answers: how the <FINAL> block is read (eval.extract; strict is the paper's reader)",
    )
    return p


def read_source(path: str) -> str:
    # Bytes, not sys.stdin's text layer: its decoding errors would be a traceback (or, in a C
    # locale, silently escaped), and it has no size cap.
    return read_capped(sys.stdin.buffer, "standard input") if path == "-" else read_text(path)


def _jsonl_objects(path: str, expected: str):
    """(where, line number, object) of each non-blank line of a JSONL file; a line that is not JSON raises."""
    name = "standard input" if path == "-" else path
    for number, line in enumerate(read_source(path).splitlines(), 1):
        if not line.strip():
            continue
        where = f"{name}:{number}"
        try:
            obj = json.loads(line)
        except json.JSONDecodeError as exc:
            raise InputFileError(f"{where}: not JSON ({exc.msg}), expected {expected}") from None
        yield where, number, obj


def jsonl_plans(path: str) -> list[PlanInput]:
    """The plans of a JSONL file, every line checked before any is validated."""
    plans = []
    for where, number, obj in _jsonl_objects(path, "an object with a 'plan'"):
        plan = obj.get("plan") if isinstance(obj, dict) else None
        if isinstance(plan, list) and all(isinstance(step, str) for step in plan):
            text = "\n".join(plan)
        elif isinstance(plan, str):
            text = plan
        else:
            raise InputFileError(
                f"{where}: expected an object with a 'plan' (a list of action strings, or the plan's text)"
            )
        source = {"line": number} | ({"id": obj["id"]} if "id" in obj else {})
        plans.append(PlanInput(source, text))
    return plans


def jsonl_answers(path: str) -> list[PlanInput]:
    """The answers of a JSONL file ({"id": ..., "answer": text} a line), every line checked before any is scored."""
    answers = []
    for where, number, obj in _jsonl_objects(path, "an object with an 'answer'"):
        if not isinstance(obj, dict) or not isinstance(obj.get("answer"), str):
            raise InputFileError(f"{where}: expected an object with an 'answer' (the model's text)")
        answers.append(PlanInput({"line": number} | ({"id": obj["id"]} if "id" in obj else {}), obj["answer"]))
    return answers


def answer_verdict(task: StripsTask, answer: str, extract: str) -> dict:
    """An answer's verdict as evaluate scores it (against the PDDL goal: a PDDL problem names no target state)."""
    s = score(task, answer, None, extract)
    return {
        "success": s["success"],
        "valid": s["valid"],
        "length": len(s["plan"]),
        "first_invalid_step": s["first_invalid_step"],
        "reason": s["reason"],
        "skipped": s["metrics"].get("skipped", []),
    }


def score_answers(task: StripsTask, answers: list[PlanInput], extract: str) -> int:
    """One verdict line per answer and the total on stderr; 0: the answers were read, whatever their verdicts."""
    succeeded = 0
    for answer in answers:
        verdict = answer_verdict(task, answer.text, extract)
        succeeded += verdict["success"]
        sys.stdout.write(json.dumps(answer.source | verdict) + "\n")
    print(f"{succeeded} of {len(answers)} answers valid and reaching the goal ({extract} reader)", file=sys.stderr)
    return 0


def val_text(task: StripsTask, plans: list[PlanInput], strict: bool, verbose: bool) -> int:
    """Each plan's verdict in VAL's words, then VAL's lists; 0 when every plan is valid and reaches the goal."""
    results = []
    for plan in plans:
        steps = parse_plan(plan.text, strict=strict)
        verdict = validate_steps(task, steps)
        sys.stdout.write(plan_block(task, plan.source["plan_file"], steps, verdict, verbose))
        results.append((plan.source["plan_file"], verdict))
    sys.stdout.write(summary(results))
    return 0 if all(v.success for _, v in results) else 1


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if bool(args.plans) + bool(args.jsonl) + bool(args.answers) != 1:
        parser.error("give plan files, --jsonl FILE or --answers FILE (one of the three)")
    if args.plans.count("-") > 1:
        parser.error("standard input (-) can be read once")
    if args.format == "val" and not args.plans:
        parser.error("--format val checks plan files (VAL's input), not --jsonl or --answers")
    if args.verbose and args.format != "val":
        parser.error("-v is VAL's verbose text: give --format val")
    # Read every input before the first verdict: bad input is exit 2 with nothing half printed.
    task = load_task(args.domain, args.problem)
    if args.answers:
        return score_answers(task.strips, jsonl_answers(args.answers), args.extract)
    plans = jsonl_plans(args.jsonl) if args.jsonl else [PlanInput({"plan_file": p}, read_source(p)) for p in args.plans]
    if args.format == "val":
        return val_text(task.strips, plans, args.strict, args.verbose)
    if len(plans) == 1 and not args.jsonl:
        verdict = validate_plan_text(task.strips, plans[0].text, strict=args.strict)
        print(json.dumps(verdict.to_dict(), indent=2))
        return 0 if verdict.success else 1
    succeeded = 0
    out = sys.stdout
    for plan in plans:
        verdict = validate_plan_text(task.strips, plan.text, strict=args.strict)
        succeeded += verdict.success
        out.write(json.dumps(plan.source | verdict.to_dict()) + "\n")
    print(f"{succeeded} of {len(plans)} plans valid and reaching the goal", file=sys.stderr)
    return 0 if succeeded == len(plans) else 1


def entry() -> None:
    """The console script (plan2evolve-validate), and ``python -m``."""
    code = run_tool(main)
    # A big problem is millions of parsed objects, and the interpreter's exit collects them: 2.5 s after
    # the answer on 1,000 blocks (benchmarks/big_problem.py). Frozen, the exit's collections skip them.
    gc.freeze()
    sys.exit(code)


if __name__ == "__main__":
    entry()
