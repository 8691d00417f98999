"""Validate a 2-step plan on, and solve, an N-block blocksworld problem: where the time of a huge problem goes.

usage: python benchmarks/big_problem.py [--blocks 1000 10000] [--timeout 20] [--skip-solve] [--library-up-to 3000]

For each size: the seconds to read the task (``load_task``: parse and ground the problem), to validate a
2-step plan on it (``validate_plan_text``), the whole ``python -m pipeline.validate`` command, and
``python -m pipeline.solve --timeout T`` as a command (its wall time, and the exit status: 1 is "not found
in time"). Issue 30: validating a 2-step plan on 10k objects took 137 s; ``solve --timeout 20`` took 30.5 s
on 1k objects.

The baseline, in the same run: ``load_task`` with unified-planning's reader for the whole problem (the plain
reader, pipeline/pddl/plain_problem.py, turned off), on the sizes up to ``--library-up-to`` (it is quadratic:
minutes beyond a few thousand blocks), its time beside the plain reader's as a ratio, and the two grounded
tasks checked equal.
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from unittest import mock

from pipeline.generators.blocksworld import random_problem
from pipeline.pddl import load_task, plain_problem, validate_plan_text

REPO = Path(__file__).resolve().parents[1]

DOMAIN = REPO / "domains" / "blocksworld" / "domain.pddl"


def two_steps(problem: str) -> str:
    """A valid 2-step plan: unstack a clear block that is on another one, put it down."""
    init = problem.split("(:init", 1)[1].split("(:goal", 1)[0]
    on = dict(re.findall(r"\(on (\S+) (\S+)\)", init))
    clear = set(re.findall(r"\(clear (\S+)\)", init))
    top = next(block for block in on if block in clear)
    return f"(unstack {top} {on[top]})\n(put-down {top})\n"


def timed(fn, *args):
    t = time.perf_counter()
    out = fn(*args)
    return out, time.perf_counter() - t


def library_load_task(domain: Path, problem: Path):
    """``load_task`` as it was: unified-planning's reader reads the whole problem."""
    with mock.patch.object(plain_problem, "read", return_value=None):
        return load_task(domain, problem)


def command(args: list[str], stdin: str | None = None) -> tuple[int, float]:
    t = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", *args], input=stdin, capture_output=True, text=True, cwd=REPO)
    return r.returncode, time.perf_counter() - t


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--blocks", type=int, nargs="+", default=[1000, 10000])
    p.add_argument("--timeout", type=float, default=20.0)
    p.add_argument("--skip-solve", action="store_true")
    p.add_argument("--library-up-to", type=int, default=3000, help="time unified-planning's reader up to this size")
    args = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        for n in args.blocks:
            path = Path(tmp) / f"bw-{n}.pddl"
            text = random_problem(n, seed=0)
            path.write_text(text)
            plan = two_steps(text)
            (Path(tmp) / "plan.txt").write_text(plan)
            task, load_s = timed(load_task, DOMAIN, path)
            if n <= args.library_up_to:
                library, library_s = timed(library_load_task, DOMAIN, path)
                assert library.strips == task.strips, "the two readers disagree"
                print(
                    f"{n} blocks: load_task {load_s:.2f} s, with unified-planning's reader {library_s:.2f} s "
                    f"({library_s / load_s:.1f}x the time)",
                    flush=True,
                )
            verdict, check_s = timed(validate_plan_text, task.strips, plan)
            assert verdict.valid, verdict.reason
            rc, cli_s = command(["pipeline.validate", str(DOMAIN), str(path), str(Path(tmp) / "plan.txt")])
            print(
                f"{n} blocks: load_task {load_s:.2f} s, validate 2 steps {check_s:.3f} s, "
                f"pipeline.validate command {cli_s:.2f} s (exit {rc})",
                flush=True,
            )
            if not args.skip_solve:
                rc, solve_s = command(["pipeline.solve", str(DOMAIN), str(path), "--timeout", f"{args.timeout:g}"])
                print(f"{n} blocks: pipeline.solve --timeout {args.timeout:g}: {solve_s:.1f} s (exit {rc})", flush=True)


if __name__ == "__main__":
    main()
