"""Planner modes on blocksworld: seconds and plan length, side by side.

    python benchmarks/planners.py [--sizes 6 10 14 18] [--seeds 3] [--timeout 30] [--modes ...]

Each size gets the same random problems (random towers to random towers, all
`on` atoms of the target as the goal) for every mode. Prints a Markdown table:
problems solved, median seconds (wall clock, including the planner's start-up),
mean plan length over solved problems, and the ratio of each mode's median
time to pyperplan's (the pure-Python baseline).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path

from pipeline.generators.blocksworld import random_problem
from pipeline.pddl import parse_task
from pipeline.planners import MODES, solve

REPO = Path(__file__).resolve().parents[1]
DOMAIN = (REPO / "domains" / "blocksworld" / "domain.pddl").read_text()


def table(rows: list[dict], timeout: float, seeds: int) -> str:
    out = [
        f"timeout {timeout:g}s per problem, {seeds} problems per size",
        "",
        "| blocks | mode | solved | median s | mean length | time vs pyperplan |",
        "| ---: | --- | ---: | ---: | ---: | ---: |",
    ]
    for row in rows:
        base = next((r for r in rows if r["blocks"] == row["blocks"] and r["mode"] == "pyperplan"), None)
        ratio = f"{row['median_seconds'] / base['median_seconds']:.3g}" if base else "-"
        length = f"{row['mean_length']:.1f}" if row["mean_length"] is not None else "-"
        out.append(
            f"| {row['blocks']} | {row['mode']} | {row['solved']}/{row['problems']} | "
            f"{row['median_seconds']:.3g} | {length} | {ratio} |"
        )
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="+", default=[6, 10, 14, 18])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--timeout", type=float, default=30.0)
    ap.add_argument("--modes", nargs="+", default=list(MODES), choices=list(MODES))
    ap.add_argument("--json", type=Path, help="also write the rows to this file")
    ap.add_argument("--render", type=Path, help="print the table of a JSON file written earlier, run nothing")
    args = ap.parse_args(argv)
    if args.render:
        rows = json.loads(args.render.read_text())
        print(table(rows, args.timeout, args.seeds))
        return 0

    rows = []
    for n in args.sizes:
        tasks = [parse_task(DOMAIN, random_problem(n, seed)) for seed in range(args.seeds)]
        for mode in args.modes:
            results = [solve(t, mode=mode, timeout=args.timeout) for t in tasks]
            solved = [r for r in results if r.status.found]
            rows.append(
                {
                    "blocks": n,
                    "mode": mode,
                    "solved": len(solved),
                    "problems": len(results),
                    "median_seconds": statistics.median(r.seconds for r in results),
                    "mean_length": statistics.mean(r.length for r in solved) if solved else None,
                    "statuses": [r.status.value for r in results],
                }
            )
            print(f"{n:>3} blocks {mode:<18} {rows[-1]['statuses']}", file=sys.stderr)

    print(table(rows, args.timeout, args.seeds))
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(rows, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
