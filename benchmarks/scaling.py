"""Growth of the CPU chain with n: seconds per problem and peak memory per stage, first run and unchanged rerun.

    python benchmarks/scaling.py [--sizes 100 1000 10000] [--families bw_hard] [--workers 2] [--json PATH]
                                 [--plot PATH] [--set KEY=VALUE ...]
    python benchmarks/scaling.py --reader [--lines 1000 10000 50000]

Per size n, in a fresh outputs folder: ``stage=sample_problems families=[F...]
sample.n=n/len(families)``, ``stage=solve``, ``stage=make_cot
cot.style=template``, ``stage=evaluate eval.models=[planner]`` (the planner's
row: no model), each run twice, the second an unchanged rerun. ``--set``
overrides go to every stage (say, ``planner.timeout=5``) and are printed with
the table. A stage's seconds are its manifest's (its own work, no CLI start-up),
divided by the problems sample_problems kept (its seconds per problem are per
kept problem, whatever it drew). Peak memory: the largest resident set of the
stage's process and the workers it waited for (``os.wait4``).

``--reader``: ``pipeline.io.read_jsonl`` against ``json.loads`` line by line on
the same file of 300-byte records, at each of ``--lines``, side by side.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CHAIN = (
    ("sample_problems", ()),
    ("solve", ()),
    ("make_cot", ("cot.style=template",)),
    ("evaluate", ("eval.models=[planner]",)),
)
PASSES = ("first", "rerun")


def run_stage(out: Path, stage: str, args: list[str], timeout: float) -> dict:
    """One stage in its own process: its manifest's seconds and counts, and the process tree's peak RSS."""
    cmd = [sys.executable, "-m", "pipeline", f"stage={stage}", f"outputs_dir={out}", "run=scaling", *args]
    log = out / f"{stage}.log"  # a file, not a pipe: a full pipe would stall the stage while we poll
    with open(log, "w") as err:
        proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=err)
        deadline = time.monotonic() + timeout
        while True:  # wait4: this child's own rusage (ru_maxrss: it or a descendant it waited for, in KB)
            pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
            if pid:
                break
            if time.monotonic() > deadline:
                proc.kill()
                os.wait4(proc.pid, 0)
                raise RuntimeError(f"{stage}: past {timeout:.0f} s: {' '.join(cmd[2:])}")
            time.sleep(0.05)
    proc.returncode = code = os.waitstatus_to_exitcode(status)  # reaped here: Popen must not wait again
    if code:
        raise RuntimeError(f"{stage} failed ({code}): {' '.join(cmd[2:])}\n{log.read_text()[-2000:]}")
    manifest = json.loads((out / "scaling" / stage / "manifest.json").read_text())
    return {
        "seconds": manifest["timings"]["seconds"],
        "peak_mb": usage.ru_maxrss / 1024,
        "computed": manifest["counts"]["computed"],
        "reused": manifest["counts"]["reused"],
    }


def kept_problems(out: Path) -> int:
    path = out / "scaling" / "sample_problems" / "problems.jsonl"
    with open(path, encoding="utf-8") as f:
        return sum(1 for line in f if line.strip())


def measure(n: int, families: list[str], workers: int, extra: list[str], timeout: float) -> dict:
    per_family = max(1, round(n / len(families)))
    common = [f"families=[{','.join(families)}]", f"workers={workers}", *extra]
    stages: dict[str, dict] = {}
    with tempfile.TemporaryDirectory(prefix="p2e_scaling_") as tmp:
        out = Path(tmp)
        for stage, own in CHAIN:
            args = [*common, *own, *([f"sample.n={per_family}"] if stage == "sample_problems" else [])]
            stages[stage] = {p: run_stage(out, stage, args, timeout) for p in PASSES}
            print(f"[scaling] n={n} {stage}: {stages[stage]}", file=sys.stderr, flush=True)
        problems = kept_problems(out)
    for row in stages.values():
        for p in PASSES:
            row[p]["s_per_problem"] = row[p]["seconds"] / problems if problems else None
        row["rerun_share"] = row["rerun"]["seconds"] / row["first"]["seconds"] if row["first"]["seconds"] else None
    return {"n": n, "sample_n_per_family": per_family, "problems": problems, "stages": stages}


def growth(points: list[dict]) -> dict[str, dict[str, float | None]]:
    """Per stage and pass: seconds per problem at the largest n over that at the smallest (1.0: linear)."""
    if len(points) < 2:
        return {}
    lo, hi = points[0]["stages"], points[-1]["stages"]
    out = {}
    for stage in lo:
        out[stage] = {}
        for p in PASSES:
            a, b = lo[stage][p]["s_per_problem"], hi[stage][p]["s_per_problem"]
            out[stage][p] = b / a if a and b is not None else None
    return out


def _f(x, fmt: str) -> str:
    return "-" if x is None else format(x, fmt)


def table(summary: dict) -> str:
    lines = [
        "| n (kept) | stage | first s | s/problem | peak MB | rerun s | s/problem | peak MB | rerun/first |",
        "| ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for pt in summary["points"]:
        for stage, row in pt["stages"].items():
            f, r = row["first"], row["rerun"]
            lines.append(
                f"| {pt['n']} ({pt['problems']}) | {stage} | {f['seconds']:.2f} | {_f(f['s_per_problem'], '.4f')} | "
                f"{f['peak_mb']:.0f} | {r['seconds']:.2f} | {_f(r['s_per_problem'], '.4f')} | {r['peak_mb']:.0f} | "
                f"{_f(row['rerun_share'], '.3f')} |"
            )
    g = summary.get("growth") or {}
    if g:
        ns = f"{summary['points'][0]['n']} -> {summary['points'][-1]['n']}"
        lines += ["", f"| stage | s/problem growth, first ({ns}) | rerun |", "| --- | ---: | ---: |"]
        lines += [f"| {s} | {_f(v['first'], '.2f')} | {_f(v['rerun'], '.2f')} |" for s, v in g.items()]
    return "\n".join(lines)


def plot(summary: dict, path: Path, dpi: int = 120) -> None:
    """Seconds per problem and peak memory against n, one line a stage and pass."""
    import matplotlib

    matplotlib.use("Agg")  # before pyplot: headless machines
    import matplotlib.pyplot as plt

    points = summary["points"]
    ns = [pt["problems"] for pt in points]
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4), layout="constrained")
    cmap = plt.get_cmap("tab10")
    for i, (stage, _) in enumerate(CHAIN):
        for p, style in zip(PASSES, ("-", "--"), strict=True):
            left.plot(ns, [pt["stages"][stage][p]["s_per_problem"] for pt in points], style, marker="o",
                      color=cmap(i), label=f"{stage} ({p})")  # fmt: skip
            right.plot(ns, [pt["stages"][stage][p]["peak_mb"] for pt in points], style, marker="o", color=cmap(i))
    for ax, what in ((left, "seconds per problem"), (right, "peak memory (MB)")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("problems (kept by sample_problems)")
        ax.set_ylabel(what)
        ax.grid(True, which="both", alpha=0.3)
    left.legend(fontsize=7)
    fig.suptitle(f"CPU chain on {', '.join(summary['families'])}, workers={summary['workers']}")
    fig.savefig(path, dpi=dpi, bbox_inches="tight")
    plt.close(fig)


def reader(sizes: list[int], record_bytes: int = 300) -> list[dict]:
    """read_jsonl against json.loads line by line, on one file per size (the same file for both)."""
    from pipeline.io import read_jsonl

    rows = []
    with tempfile.TemporaryDirectory(prefix="p2e_reader_") as tmp:
        for n in sizes:
            path = Path(tmp) / f"{n}.jsonl"
            pad = "x" * (record_bytes - len(json.dumps({"i": 0, "text": ""})))
            with open(path, "w", encoding="utf-8") as f:
                for i in range(n):
                    f.write(json.dumps({"i": i, "text": pad}) + "\n")
            t0 = time.perf_counter()
            ours = sum(1 for _ in read_jsonl(path))
            t1 = time.perf_counter()
            with open(path, encoding="utf-8") as f:
                plain = sum(1 for line in f if json.loads(line) is not None)
            t2 = time.perf_counter()
            assert ours == plain == n
            rows.append({"lines": n, "read_jsonl_s": t1 - t0, "json_loads_s": t2 - t1, "ratio": (t1 - t0) / (t2 - t1)})
    return rows


def reader_table(rows: list[dict]) -> str:
    lines = ["| lines | read_jsonl s | json.loads s | ratio |", "| ---: | ---: | ---: | ---: |"]
    lines += [f"| {r['lines']} | {r['read_jsonl_s']:.3f} | {r['json_loads_s']:.3f} | {r['ratio']:.2f} |" for r in rows]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="+", default=[100, 1000, 10000], help="problems asked for, in all")
    ap.add_argument("--families", nargs="+", default=["bw_hard"], help="sample.n is split evenly over them")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--set", dest="extra", nargs="*", default=[], metavar="KEY=VALUE", help="overrides, every stage")
    ap.add_argument("--timeout", type=float, default=7200, help="seconds a stage may take")
    ap.add_argument("--json", type=Path)
    ap.add_argument("--plot", type=Path)
    ap.add_argument("--reader", action="store_true", help="time the JSONL reader only")
    ap.add_argument("--lines", type=int, nargs="+", default=[1000, 10000, 50000])
    args = ap.parse_args(argv)
    if args.reader:
        rows = reader(args.lines)
        print(reader_table(rows))
        if args.json:
            args.json.write_text(json.dumps({"reader": rows}, indent=2) + "\n")
        return 0
    points = [measure(n, args.families, args.workers, args.extra, args.timeout) for n in sorted(args.sizes)]
    summary = {
        "families": args.families,
        "workers": args.workers,
        "overrides": args.extra,
        "points": points,
        "growth": growth(points),
    }
    print(f"families {', '.join(args.families)}; workers {args.workers}; overrides: {' '.join(args.extra) or 'none'}")
    print(table(summary))
    if args.json:
        args.json.write_text(json.dumps(summary, indent=2) + "\n")
    if args.plot:
        plot(summary, args.plot)
    return 0


if __name__ == "__main__":
    sys.exit(main())
