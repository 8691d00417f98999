"""Planner modes side by side: seconds and plan length, on random blocksworld or on IPC domains.

    python benchmarks/planners.py [--sizes 6 10 14 18] [--seeds 3] [--timeout 30] [--modes ...]
    python benchmarks/planners.py --ipc /work/ipc --domains grid blocks ... [--problems 3] [--timeout 30]

Blocksworld (the default): each size gets the same random problems (random towers
to random towers, all `on` atoms of the target as the goal) for every mode. Prints a
Markdown table: problems solved, median seconds (wall clock, including the
planner's start-up), mean plan length over solved problems, and the ratio of each
mode's median time to pyperplan's (the pure-Python baseline).

IPC (``--ipc DIR``): the first ``--problems`` problems (in natural order) of each
domain folder named, each mode once per problem in a fresh session (so every
call pays its own translation). Every found plan then goes through greedy action
elimination, giving two rows per mode: the planner's plan (``mode``) and the
shortened one (``mode+elim``, its seconds include the pass). Length and time are
compared with lama-first (``--baseline``): the length ratio is the summed length
over the problems both solved, the time ratio that of the median seconds (a
problem not solved counts as the time limit). A folder holds ``domain.pddl`` or a
``domain_<problem>.pddl`` beside each problem, as the downward-benchmarks collection
does; a problem the pipeline cannot parse is listed as such, not solved.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import statistics
import sys
from pathlib import Path

from pipeline.errors import PipelineError
from pipeline.generators.blocksworld import random_problem
from pipeline.pddl import load_task, parse_task
from pipeline.planners import MODES, solve

REPO = Path(__file__).resolve().parents[1]
DOMAIN = (REPO / "domains" / "blocksworld" / "domain.pddl").read_text()
IPC_MODES = ["ff", "lama-first"]
BASELINE = "lama-first"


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


def blocksworld_rows(args) -> list[dict]:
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
    return rows


# ---- IPC domains ------------------------------------------------------------------------------


def _natural(path: Path) -> list:
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", path.name)]


def ipc_problems(folder: Path, first: int) -> list[tuple[Path, Path]]:
    """(domain, problem) file pairs of a downward-benchmarks folder, the first ``first`` in natural order."""
    problems = sorted((p for p in folder.glob("*.pddl") if not p.name.startswith("domain")), key=_natural)
    pairs = []
    for p in problems[:first]:
        own = folder / f"domain_{p.name}"
        domain = own if own.exists() else folder / "domain.pddl"
        if not domain.exists():
            raise SystemExit(f"{folder}: no domain.pddl and no {own.name} for {p.name}")
        pairs.append((domain, p))
    if not pairs:
        raise SystemExit(f"{folder}: no problem files (*.pddl other than domain*.pddl)")
    return pairs


def ipc_runs(args) -> list[dict]:
    """One entry per (domain, problem, mode): the planner's length and seconds, and after elimination."""
    runs = []
    for name in args.domains:
        for domain, problem in ipc_problems(args.ipc / name, args.problems):
            base = {"domain": name, "problem": problem.name}
            try:
                task = load_task(domain, problem)
                task.strips  # noqa: B018 - ground now: a domain beyond the simulator fails here, not mid-run
            except PipelineError as exc:
                runs += [{**base, "mode": m, "status": "unparsed", "message": str(exc)[:200]} for m in args.modes]
                print(f"{name} {problem.name}: not parsed: {str(exc)[:120]}", file=sys.stderr)
                continue
            for mode in args.modes:
                r = solve(task, mode=mode, timeout=args.timeout, memory_mb=args.memory, eliminate=True)
                run = {**base, "mode": mode, "status": r.status.value, "seconds": r.seconds}
                if r.status.found:
                    elim = r.stats["eliminate_seconds"]
                    run.update(length_raw=r.length_raw, length=r.length, eliminate_seconds=elim)
                runs.append(run)
                print(
                    f"{name} {problem.name} {mode:<11} {r.status.value:<9} {r.seconds:7.2f}s "
                    f"length {r.length_raw}->{r.length}",
                    file=sys.stderr,
                )
    return runs


def _variant(run: dict, elim: bool) -> tuple[float, int | None]:
    """(seconds, length) of a run as the planner gave it, or after elimination; unsolved: (limit, None)."""
    if "length" not in run:
        return math.inf, None
    if elim:
        return run["seconds"], run["length"]
    return run["seconds"] - run["eliminate_seconds"], run["length_raw"]


def ipc_rows(runs: list[dict], timeout: float, baseline: str = BASELINE) -> list[dict]:
    rows = []
    domains = list(dict.fromkeys(r["domain"] for r in runs))
    modes = list(dict.fromkeys(r["mode"] for r in runs))
    for name in domains:
        of = {m: [r for r in runs if r["domain"] == name and r["mode"] == m] for m in modes}
        base = [_variant(r, False) for r in of.get(baseline, [])]
        for mode in modes:
            for elim in (False, True):
                got = [_variant(r, elim) for r in of[mode]]
                solved = [length for _, length in got if length is not None]
                # A problem that did not parse ran no planner: it has no time to count.
                secs = [min(s, timeout) for (s, _), r in zip(got, of[mode], strict=True) if r["status"] != "unparsed"]
                row = {
                    "domain": name,
                    "mode": mode + ("+elim" if elim else ""),
                    "solved": len(solved),
                    "problems": len(got),
                    "unparsed": sum(r["status"] == "unparsed" for r in of[mode]),
                    "median_seconds": statistics.median(secs) if secs else None,
                    "mean_length": statistics.mean(solved) if solved else None,
                    "length_ratio": None,
                    "time_ratio": None,
                }
                both = [(g[1], b[1]) for g, b in zip(got, base, strict=True) if g[1] is not None and b[1] is not None]
                if both:
                    row["length_ratio"] = sum(g for g, _ in both) / sum(b for _, b in both)
                base_secs = [
                    min(s, timeout) for (s, _), r in zip(base, of[baseline], strict=True) if r["status"] != "unparsed"
                ]
                if base_secs and secs:
                    row["time_ratio"] = statistics.median(secs) / statistics.median(base_secs)
                rows.append(row)
    return rows


def _fmt(x, spec: str) -> str:
    return "-" if x is None else format(x, spec)


def ipc_table(rows: list[dict], timeout: float, problems: int, baseline: str = BASELINE) -> str:
    out = [
        f"timeout {timeout:g}s per call, the first {problems} problems of each domain; "
        f"ratios vs {baseline} (its planner plans): length over the problems both solved, median time",
        "",
        f"| domain | mode | solved | median s | mean length | length vs {baseline} | time vs {baseline} |",
        "| --- | --- | ---: | ---: | ---: | ---: | ---: |",
    ]
    for row in rows:
        solved = f"{row['solved']}/{row['problems']}" + (f" ({row['unparsed']} unparsed)" if row["unparsed"] else "")
        out.append(
            f"| {row['domain']} | {row['mode']} | {solved} | {_fmt(row['median_seconds'], '.3g')} | "
            f"{_fmt(row['mean_length'], '.1f')} | {_fmt(row['length_ratio'], '.3g')} | "
            f"{_fmt(row['time_ratio'], '.3g')} |"
        )
    # Over all domains: the geometric mean of the per-domain ratios (each domain counts once).
    out += [
        "",
        f"| mode | solved | geomean length vs {baseline} | geomean time vs {baseline} |",
        "| --- | ---: | ---: | ---: |",
    ]
    for mode in dict.fromkeys(r["mode"] for r in rows):
        mine = [r for r in rows if r["mode"] == mode]
        lengths = [r["length_ratio"] for r in mine if r["length_ratio"]]
        times = [r["time_ratio"] for r in mine if r["time_ratio"]]
        out.append(
            f"| {mode} | {sum(r['solved'] for r in mine)}/{sum(r['problems'] for r in mine)} | "
            f"{_fmt(statistics.geometric_mean(lengths) if lengths else None, '.3g')} | "
            f"{_fmt(statistics.geometric_mean(times) if times else None, '.3g')} |"
        )
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="+", default=[6, 10, 14, 18])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--timeout", type=float, default=30.0)
    ap.add_argument("--memory", type=int, default=4096, help="MB per planner call (IPC runs)")
    ap.add_argument("--modes", nargs="+", choices=list(MODES), help=f"default: all (blocksworld), {IPC_MODES} (IPC)")
    ap.add_argument("--ipc", type=Path, help="a folder of IPC domain folders: run --domains from it, not blocksworld")
    ap.add_argument("--domains", nargs="+", default=[], help="domain folders under --ipc")
    ap.add_argument("--problems", type=int, default=3, help="the first N problems of each IPC domain")
    ap.add_argument("--json", type=Path, help="also write the rows (IPC: the runs) to this file")
    ap.add_argument("--render", type=Path, help="print the table of a JSON file written earlier, run nothing")
    args = ap.parse_args(argv)
    ipc = args.ipc is not None
    if ipc and not args.domains:
        ap.error("--ipc needs --domains")
    args.modes = args.modes or (IPC_MODES if ipc else list(MODES))
    if ipc and BASELINE not in args.modes:
        args.modes.append(BASELINE)  # the ratios need it

    if args.render:
        data = json.loads(args.render.read_text())
        if data and "blocks" in data[0]:
            print(table(data, args.timeout, args.seeds))
        else:
            print(ipc_table(ipc_rows(data, args.timeout), args.timeout, args.problems))
        return 0
    if ipc:
        data = ipc_runs(args)
        print(ipc_table(ipc_rows(data, args.timeout), args.timeout, args.problems))
    else:
        data = blocksworld_rows(args)
        print(table(data, args.timeout, args.seeds))
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(data, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
