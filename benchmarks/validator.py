"""Validator throughput: the pipeline's grounded validator vs unified-planning's, on the same plans.

    python benchmarks/validator.py [--plans 1000] [--seed 0]

Builds blocksworld problems (8-14 blocks) and plans of 10-60 steps: random walks
whose end state is the goal (valid) and the same walks with one step replaced by
an inapplicable action (invalid), half each. Both validators read the same plan
text and must agree on every verdict; the script prints plans per second for
each and the ratio. Task parsing (shared by both) is not timed.
"""

from __future__ import annotations

import argparse
import json
import random
import sys
import time
from pathlib import Path

from unified_planning.engines import ValidationResultStatus
from unified_planning.engines.plan_validator import SequentialPlanValidator
from unified_planning.io import PDDLReader
from unified_planning.shortcuts import get_environment

from pipeline.generators.blocksworld import random_towers, state_atoms
from pipeline.pddl import format_plan, parse_task, validate_plan_text

REPO = Path(__file__).resolve().parents[1]
DOMAIN = (REPO / "domains" / "blocksworld" / "domain.pddl").read_text()


def make_cases(n_plans: int, seed: int):
    rng = random.Random(seed)
    cases = []  # (task, plan_text)
    per_problem = 50
    while len(cases) < n_plans:
        n = rng.randint(8, 14)
        blocks = [f"b{i}" for i in range(n)]
        init = random_towers(blocks, rng)
        # Goal: filled in per plan below; the init-only task serves the random walks.
        base = parse_task(DOMAIN, _problem(blocks, state_atoms(init), ["(arm-empty)"]))
        strips = base.strips
        for _ in range(min(per_problem, n_plans - len(cases))):
            length = rng.randint(10, 60)
            walk, states = strips.random_walk(strips.init, length, rng)
            goal = [a for a in strips.state_strings(states[-1]) if a.startswith("(on ")] or ["(arm-empty)"]
            plan = [a.text for a in walk]
            if rng.random() < 0.5:
                i = rng.randrange(len(plan))
                bad = [a for a in strips.ground_actions() if not a.applicable(states[i])]
                plan[i] = rng.choice(bad).text
            task = parse_task(DOMAIN, _problem(blocks, state_atoms(init), goal))
            cases.append((task, format_plan(plan)))
    return cases


def _problem(blocks, init, goal) -> str:
    return (
        f"(define (problem bench) (:domain blocksworld) (:objects {' '.join(blocks)})"
        f" (:init {' '.join(init)}) (:goal (and {' '.join(goal)})))"
    )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--plans", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", type=Path, help="also write the figures to this file")
    args = ap.parse_args(argv)
    get_environment().credits_stream = None

    cases = make_cases(args.plans, args.seed)
    t0 = time.perf_counter()
    for task, _ in cases:
        _ = task.strips.init  # grounded view built once per task, outside the timed loop
    build_seconds = time.perf_counter() - t0

    t0 = time.perf_counter()
    ours = [validate_plan_text(task.strips, text).success for task, text in cases]
    ours_seconds = time.perf_counter() - t0

    reader, validator = PDDLReader(), SequentialPlanValidator()
    t0 = time.perf_counter()
    theirs = []
    for task, text in cases:
        plan = reader.parse_plan_string(task.problem, text)
        theirs.append(validator.validate(task.problem, plan).status == ValidationResultStatus.VALID)
    up_seconds = time.perf_counter() - t0

    disagreements = sum(a != b for a, b in zip(ours, theirs))
    result = {
        "plans": len(cases),
        "valid_plans": sum(ours),
        "ours_plans_per_second": len(cases) / ours_seconds,
        "unified_planning_plans_per_second": len(cases) / up_seconds,
        "speedup": up_seconds / ours_seconds,
        "grounded_task_build_seconds_total": build_seconds,
        "disagreements": disagreements,
    }
    print(f"plans: {len(cases)} ({sum(ours)} valid), verdict disagreements: {disagreements}")
    print("| validator | plans/s |")
    print("| --- | ---: |")
    print(f"| pipeline (grounded bit sets) | {result['ours_plans_per_second']:,.0f} |")
    print(f"| unified-planning SequentialPlanValidator | {result['unified_planning_plans_per_second']:,.0f} |")
    print(f"speedup: {result['speedup']:.0f}x")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=2))
    return 1 if disagreements else 0


if __name__ == "__main__":
    sys.exit(main())
