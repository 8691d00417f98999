"""The pipeline's validator against VAL on IPC domains: valid or not, first bad step and cost must match.

    python benchmarks/validator_vs_val.py /work/ipc/miconic-fulladl /work/ipc/elevators-sat08-strips ...
        [--problems 3] [--timeout 60] [--seed 0]

Per domain folder: its smallest ``--problems`` problems (by file size), each solved by
Fast Downward's lama-first, the plan and its broken variants (a step dropped, two
swapped, an argument replaced by another object of its type, the plan cut short;
tests/support/val_detail.py) checked by both validators. Prints one line per folder
and every disagreement; exits 1 if there is any. Folders whose PDDL the pipeline
refuses (numeric fluents, durative actions) are listed as refused, not compared.
"""

from __future__ import annotations

import argparse
import random
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tests"))  # the VAL oracle lives with the tests


def pairs(folder: Path) -> list[tuple[Path, Path]]:
    """(domain, problem) pairs of an IPC folder: domain.pddl, domain_pNN.pddl or pNN-domain.pddl beside pNN.pddl."""
    out = []
    for prob in sorted(folder.glob("*.pddl")):
        if "domain" in prob.name:
            continue
        for dom in (
            folder / "domain.pddl",
            folder / f"domain_{prob.name}",
            folder / f"{prob.stem.split('-')[0]}-domain.pddl",
        ):
            if dom.exists():
                out.append((dom, prob))
                break
    return sorted(out, key=lambda p: p[1].stat().st_size)


def lama_first(domain: Path, problem: Path, timeout: float) -> list[str] | None:
    from pipeline.planners.fast_downward import driver_path

    with tempfile.TemporaryDirectory(prefix="p2e-vvv-") as tmp:
        plan = Path(tmp) / "plan"
        try:
            subprocess.run(
                [
                    sys.executable,
                    str(driver_path()),
                    "--plan-file",
                    str(plan),
                    "--alias",
                    "lama-first",
                    str(domain),
                    str(problem),
                ],
                cwd=tmp,
                capture_output=True,
                timeout=timeout,
                check=False,
            )
        except subprocess.TimeoutExpired:
            return None
        if not plan.exists():
            return None
        return [line.strip() for line in plan.read_text().splitlines() if line.strip() and not line.startswith(";")]


def compare(domain: Path, problem: Path, plans: list[list[str]]) -> tuple[int, list[str]]:
    """(plans compared, disagreements as text) of the pipeline's validator and VAL on the same plans."""
    from support.val_detail import BAD_PLAN, val_details

    from pipeline.pddl import load_task, validate_actions

    task = load_task(domain, problem).strips
    theirs = val_details(domain, problem, plans)
    wrong = []
    for plan, val in zip(plans, theirs, strict=True):
        ours = validate_actions(task, plan)
        cost_ok = not val.goal_reached or val.cost is None or abs(val.cost - ours.cost) < 1e-6
        step = ours.first_invalid_step if val.first_invalid_step != BAD_PLAN or ours.valid else BAD_PLAN
        if (ours.valid, ours.goal_reached, step) != (
            val.valid,
            val.goal_reached,
            val.first_invalid_step,
        ) or not cost_ok:
            wrong.append(
                f"{problem}: ours valid={ours.valid} goal={ours.goal_reached} step={ours.first_invalid_step}"
                f" cost={ours.cost}; VAL valid={val.valid} goal={val.goal_reached} step={val.first_invalid_step}"
                f" cost={val.cost}; plan={plan}"
            )
    return len(plans), wrong


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("folders", nargs="+", type=Path)
    ap.add_argument("--problems", type=int, default=3)
    ap.add_argument("--timeout", type=float, default=60)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    from support.val_detail import fuzzed

    from pipeline.errors import PipelineError
    from pipeline.pddl import load_task

    rng = random.Random(args.seed)
    total = bad = 0
    for folder in args.folders:
        t0, n, wrong, unsolved = time.perf_counter(), 0, [], 0
        for domain, problem in pairs(folder)[: args.problems]:
            try:
                task = load_task(domain, problem).strips
            except PipelineError as exc:
                print(f"{folder.name}: refused: {str(exc).splitlines()[0][:160]}")
                break
            plan = lama_first(domain, problem, args.timeout)
            if plan is None:
                unsolved += 1
                continue
            by_type = {t: task.objects_of_type(t) for t in set(task.objects.values())}
            count, w = compare(domain, problem, [plan, *fuzzed(plan, by_type, task.objects, rng)])
            n, wrong = n + count, wrong + w
        total, bad = total + n, bad + len(wrong)
        print(
            f"{folder.name}: {n} plans, {len(wrong)} disagreements, {unsolved} unsolved,"
            f" {time.perf_counter() - t0:.1f} s"
        )
        for w in wrong:
            print("  " + w[:600])
    print(f"total: {total} plans, {bad} disagreements")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
