"""Oracle grid episodes per minute (issue 15's speed figure), one process and a 2-process pool, and how often it
succeeds.

    OMP_NUM_THREADS=1 python benchmarks/r2c_oracle.py [--sizes 8 16 25] [--episodes 24] [--json PATH]

Each size gets the same episodes for both columns: houses of ``size`` x ``size`` MiniGrid
cells from :func:`pipeline.worlds.houses.generate_house` (8 is one room, 25 about nine),
the task types in turn (goto, pickup, put, open; a draw the generator refuses, such as an
open task in a house without doors, is skipped for the next seed). An episode is what solve
runs per problem, :func:`pipeline.kinds.grid.session.run_oracle` with the default rules
(T=120, F=10) and filter: the full-map oracle's reference run (shortest length, solvability)
and then the oracle on the agent's own map, every turn's board built from its views. Timings
exclude drawing the specs and starting the pool (its workers run one episode first).
Prints a Markdown table: success rate, mean moves (the agent's map) and mean full-map
shortest, episodes per minute in one process and in the pool, the pool's speed-up, and beside it
the pool's speed-up on a pure-Python busy loop measured right after (what the 2 cores gave at that
moment: on a machine shared with other jobs it is below 2, and the episodes' speed-up with it).
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import json
import multiprocessing
import statistics
import sys
import time
from pathlib import Path

from pipeline.kinds.grid.session import run_oracle
from pipeline.kinds.groups import group_config
from pipeline.worlds.houses import TASK_TYPES, generate_house


def specs_for(size: int, episodes: int) -> list[dict]:
    """``episodes`` specs of a size, task types in turn by seed, skipping the draws the generator refuses."""
    out, seed = [], 0
    while len(out) < episodes and seed < 50 * episodes:
        with contextlib.suppress(ValueError):
            out.append(generate_house(seed, size, TASK_TYPES[seed % len(TASK_TYPES)]))
        seed += 1
    return out


@functools.cache
def _grid():
    return group_config("grid")  # conf/grid's defaults, read once per process


def episode(spec: dict) -> dict:
    out = run_oracle(spec, _grid())
    return {
        "success": out["success"],
        "unsolvable": out["unsolvable"],
        "moves": len(out["moves"]),
        "shortest": out["shortest"],
        "task_type": spec["task_type"],
    }


def busy(n: int) -> int:
    total = 0
    for i in range(n):
        total += i
    return total


def control(pool, n: int = 5_000_000) -> float:
    """The pool's speed-up on a pure-Python busy loop: what the machine's cores give now (1.0 when another job holds
    the second core), to read the episodes' speed-up against."""
    one_s, _ = timed(lambda ns: [busy(x) for x in ns], [n, n])
    two_s, _ = timed(lambda ns: pool.map(busy, ns, chunksize=1), [n, n])
    return one_s / two_s


def timed(fn, specs: list) -> tuple[float, list]:
    t0 = time.perf_counter()
    results = fn(specs)
    return time.perf_counter() - t0, results


def row(size: int, specs: list[dict], pool) -> dict:
    one_s, results = timed(lambda ss: [episode(s) for s in ss], specs)
    two_s, pooled = timed(lambda ss: pool.map(episode, ss, chunksize=1), specs)
    assert pooled == results, "the pool's episodes differ from the single process's"
    done = [r for r in results if r["success"]]
    shortest = [r["shortest"] for r in results if r["shortest"] is not None]
    return {
        "size": size,
        "episodes": len(results),
        "success": len(done),
        "unsolvable": sum(r["unsolvable"] for r in results),
        "mean_moves": statistics.mean(r["moves"] for r in done) if done else None,
        "mean_shortest": statistics.mean(shortest) if shortest else None,
        "per_minute_1": 60 * len(results) / one_s,
        "per_minute_2": 60 * len(results) / two_s,
        "seconds_1": one_s,
        "seconds_2": two_s,
        "failed": [(s["seed"], s["task_type"]) for s, r in zip(specs, results, strict=False) if not r["success"]],
    }


def table(rows: list[dict]) -> str:
    out = [
        (
            "| house size | episodes | oracle success | mean moves | mean full-map shortest | "
            "episodes/min, 1 process | episodes/min, 2 processes | speed-up | busy-loop speed-up |"
        ),
        "| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for r in rows:
        moves = f"{r['mean_moves']:.1f}" if r["mean_moves"] is not None else "-"
        shortest = f"{r['mean_shortest']:.1f}" if r["mean_shortest"] is not None else "-"
        out.append(
            f"| {r['size']} | {r['episodes']} | {r['success']}/{r['episodes']} | {moves} | {shortest} | "
            f"{r['per_minute_1']:.0f} | {r['per_minute_2']:.0f} | {r['per_minute_2'] / r['per_minute_1']:.2f} | "
            f"{r['busy_loop_speedup']:.2f} |"
        )
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="+", default=[8, 16, 25])
    ap.add_argument("--episodes", type=int, default=24, help="episodes per size")
    ap.add_argument("--json", type=Path, help="also write the rows to this file")
    args = ap.parse_args(argv)
    specs = {size: specs_for(size, args.episodes) for size in args.sizes}
    with multiprocessing.get_context("fork").Pool(2) as pool:
        warm = specs_for(8, 1)[0] | {"seed": 10**9}  # not one of the timed specs: no cached reference run
        pool.map(episode, [warm, warm], chunksize=1)  # the workers' imports and first env
        episode(warm)  # and this process's
        rows = []
        for size in args.sizes:
            rows.append(row(size, specs[size], pool) | {"busy_loop_speedup": control(pool)})
            print(
                f"size {size}: {rows[-1]['seconds_1']:.1f} s in 1 process, {rows[-1]['seconds_2']:.1f} s in 2; "
                f"failed {rows[-1]['failed']}",
                file=sys.stderr,
            )
    print(table(rows))
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(rows, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
