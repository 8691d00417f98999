"""Data engine throughput: sample_problems + solve on bw_hard, against the same work through pyperplan.

    python benchmarks/data_engine.py [--n 200] [--baseline-per-bin 6] [--baseline-timeout 20]

Ours: ``python -m pipeline stage=sample_problems families=[bw_hard] sample.n=N``
then ``stage=solve`` (2 workers), in a fresh outputs folder, every bin filled.
Problems per minute = N / (wall seconds of both stages) * 60.

Baseline: the same per-problem work through pyperplan (pure Python), on a
subset of the problems our run produced, stratified by length bin: label the
optimal length with pyperplan's A* + LM-cut, then find the FF-style plan with
pyperplan's enforced hill-climbing, 2 problems at a time, with a time limit per
call. Problems per minute = subset size / wall seconds * 60; problems whose
label timed out count as done (at the limit), so the baseline's figure is an
upper bound. Memory: peak resident set size of the processes each side ran.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from pipeline.pddl import load_task
from pipeline.planners import solve


def _peak_mb() -> float:
    """Peak resident set of this process and of the largest child it waited for."""
    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return max(own, children) / 1024


def run_ours(n: int, out: Path, workers: int) -> dict:
    common = [f"outputs_dir={out}", "run=bench", f"workers={workers}"]
    t0 = time.monotonic()
    for stage in (["stage=sample_problems", "families=[bw_hard]", f"sample.n={n}"], ["stage=solve"]):
        subprocess.run(
            [sys.executable, "-m", "pipeline", *stage, *common],
            check=True,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
    seconds = time.monotonic() - t0
    manifest = json.loads((out / "bench" / "sample_problems" / "manifest.json").read_text())
    fam = manifest["summary"]["families"]["bw_hard"]
    return {
        "problems": fam["problems"],
        "all_bins_filled": not fam["unfilled"],
        "seconds": seconds,
        "problems_per_minute": fam["problems"] / seconds * 60,
        "peak_rss_mb": _peak_mb(),
    }


def run_baseline(out: Path, per_bin: int, timeout: float, workers: int) -> dict:
    stage = out / "bench" / "sample_problems"
    files = stage / "pddl"  # the records' domain_file and problem_file are relative to it
    problems = [json.loads(x) for x in (stage / "problems.jsonl").read_text().splitlines()]
    by_bin = defaultdict(list)
    for p in problems:
        by_bin[p["length_bin"]].append(p)
    subset = [p for b in sorted(by_bin) for p in by_bin[b][:per_bin]]

    def work(p):
        task = load_task(files / p["domain_file"], files / p["problem_file"])
        label = solve(task, "pyperplan-optimal", timeout=timeout)
        ff = solve(task, "pyperplan", timeout=timeout)
        return p, label, ff

    t0 = time.monotonic()
    with ThreadPoolExecutor(max_workers=workers) as pool:
        results = list(pool.map(work, subset))
    seconds = time.monotonic() - t0
    per_bin_stats: dict = defaultdict(lambda: {"problems": 0, "labelled": 0, "agree": 0})
    for p, label, _ in results:
        s = per_bin_stats[p["length_bin"]]
        s["problems"] += 1
        if label.status.found:
            s["labelled"] += 1
            s["agree"] += label.length == p["reference_length"]
    return {
        "problems": len(subset),
        "seconds": seconds,
        "problems_per_minute": len(subset) / seconds * 60,
        "per_bin": dict(per_bin_stats),
        "peak_rss_mb": _peak_mb(),
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=200)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--baseline-per-bin", type=int, default=6)
    ap.add_argument("--baseline-timeout", type=float, default=20.0)
    ap.add_argument("--json", type=Path)
    ap.add_argument("--side", choices=["ours", "baseline"], help=argparse.SUPPRESS)
    ap.add_argument("--out", type=Path, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.side:  # one side in a process of its own, so that its peak memory is its own
        if args.side == "ours":
            result = run_ours(args.n, args.out, args.workers)
        else:
            result = run_baseline(args.out, args.baseline_per_bin, args.baseline_timeout, args.workers)
        print(json.dumps(result))
        return 0
    with tempfile.TemporaryDirectory(prefix="p2e-bench-") as tmp:
        out = Path(tmp)
        ours, base = ({}, {})
        for side in ("ours", "baseline"):
            cmd = [
                sys.executable,
                __file__,
                "--side",
                side,
                "--out",
                str(out),
                "--n",
                str(args.n),
                "--workers",
                str(args.workers),
                "--baseline-per-bin",
                str(args.baseline_per_bin),
                "--baseline-timeout",
                str(args.baseline_timeout),
            ]
            done = subprocess.run(cmd, check=True, capture_output=True, text=True)
            (ours if side == "ours" else base).update(json.loads(done.stdout.strip().splitlines()[-1]))
    ratio = ours["problems_per_minute"] / base["problems_per_minute"]
    print(f"bw_hard, sample.n={args.n}, {args.workers} workers; all bins filled: {ours['all_bins_filled']}\n")
    print("| pipeline | problems | seconds | problems/min | peak RSS (MB) |")
    print("| --- | ---: | ---: | ---: | ---: |")
    print(
        f"| plan2evolve (bw-optimal labels, Fast Downward plans) | {ours['problems']} | {ours['seconds']:.1f} | "
        f"{ours['problems_per_minute']:.0f} | {ours['peak_rss_mb']:.0f} |"
    )
    print(
        f"| pyperplan (A*+LM-cut labels, EHC plans; {args.baseline_timeout:g}s limit) | {base['problems']} | "
        f"{base['seconds']:.1f} | {base['problems_per_minute']:.1f} | {base['peak_rss_mb']:.0f} |"
    )
    print(f"\nspeed-up: {ratio:.0f}x")
    print("\npyperplan labels per bin (found within the limit / agreeing with ours):")
    for b, s in sorted(base["per_bin"].items()):
        print(f"  {b}: {s['labelled']}/{s['problems']} labelled, {s['agree']} agree")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({"ours": ours, "baseline": base, "ratio": ratio}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
