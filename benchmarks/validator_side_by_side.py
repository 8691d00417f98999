"""STRIPS validator throughput of two checkouts, measured side by side: the ratio a change must not lower.

    python benchmarks/validator_side_by_side.py BEFORE_CHECKOUT AFTER_CHECKOUT [--rounds 25]

Each checkout runs in its own worker process on the same 1000 blocksworld plans
(benchmarks/validator.py's make_cases, seed 0); the workers take turns, one pass each
per round, and report CPU seconds per pass. On a shared machine single timings swing
by tens of percent, so the figure is the ratio of the fastest passes (and, for
reference, of the median ones).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys

WORKER = r"""
import sys, time
sys.path.insert(0, "benchmarks")
from validator import make_cases
from pipeline.pddl import validate_plan_text
groups = make_cases(1000, 0)
cases = [(t, p) for t, _, ps in groups for p in ps]
for t, _ in cases:
    t.strips.init
print("ready", flush=True)
for _ in sys.stdin:
    t0 = time.process_time()
    ok = sum(validate_plan_text(t.strips, x).success for t, x in cases)
    print(time.process_time() - t0, ok, flush=True)
"""


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("before")
    ap.add_argument("after")
    ap.add_argument("--rounds", type=int, default=25)
    args = ap.parse_args(argv)
    workers = {
        name: subprocess.Popen(
            [sys.executable, "-c", WORKER],
            cwd=root,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
            env={"PYTHONPATH": root, "PATH": "/usr/bin:/bin"},
        )
        for name, root in (("before", args.before), ("after", args.after))
    }
    for w in workers.values():
        assert w.stdout.readline().strip() == "ready"
    times: dict[str, list[float]] = {n: [] for n in workers}
    valid = {}
    for _ in range(args.rounds):
        for name, w in workers.items():
            w.stdin.write("go\n")
            w.stdin.flush()
            seconds, ok = w.stdout.readline().split()
            times[name].append(float(seconds))
            valid[name] = int(ok)
    for w in workers.values():
        w.stdin.close()
        w.wait()
    for name, ts in times.items():
        print(
            f"{name}: fastest pass {min(ts):.4f} s ({1000 / min(ts):,.0f} plans/s),"
            f" median {statistics.median(ts):.4f} s"
        )
    best = min(times["before"]) / min(times["after"])
    median = statistics.median(times["before"]) / statistics.median(times["after"])
    print(f"throughput after/before: {best:.3f} (fastest passes), {median:.3f} (medians); valid plans {valid}")
    return 0 if valid["before"] == valid["after"] else 1


if __name__ == "__main__":
    sys.exit(main())
