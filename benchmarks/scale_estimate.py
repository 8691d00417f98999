"""What the paper's scale costs: measured per-item CPU costs, and core-hours at 1x, 10x and 100x it, one run.

    python benchmarks/scale_estimate.py [--n 40] [--workers 2] [--json PATH]

Per family (the paper's three Blocks World families and one unseen family), in a
fresh outputs folder of its own, with the local executor and --workers processes:
``stage=sample_problems families=[F] sample.n=N sample.eval_lengths=train`` (the
paper's bin mix), then ``stage=solve``, then ``stage=make_cot cot.style=template
cot.per_problem=one`` (an SFT row a train problem, as the paper's B.3.1). Costs:

- a stage's core-seconds per item = its own seconds (manifest timings, no CLI
  start-up) x workers / items: sample_problems per kept problem, solve per
  problem, make_cot per SFT record. This is an upper bound (a core idle at a
  stage's serial parts counts as busy), which is what sizing a cluster wants;
- solve per plan-length bin, from one run: each Solution's ``seconds`` (its
  planner call's wall time, one core), summed per problem. Planner calls that
  found nothing have no record, so the stage-level figure is the one estimates use;
- sample_problems per bin cannot be read apart (draws are steered in batches and
  not timed one by one); its per-bin column is the draws per kept problem.

Estimates: the per-family costs x the counts of conf/experiment/paper.yaml
(sample.counts: problems per family; their train counts: the SFT rows;
benchmark.sets: the test problems, drawn at sample_problems' per-problem cost,
the measured unseen family's for every unseen family), and x10, x100. The
benchmark's ``per_task_type`` sets and ``lengths: uniform`` differ from the
training mix, so its row is rougher than the others. GPU stages (sft, evaluate
with a model, make_cot with cot.style=llm) are not measured here (no GPU).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

from omegaconf import OmegaConf

ROOT = Path(__file__).resolve().parents[1]
FAMILIES = ("bw_classic", "bw_hard", "bw_align", "prepare_experiment")
SCALES = (1, 10, 100)
LOCAL_CORES = 32  # the largest one machine the recommendation assumes
LOCAL_HOURS = 4  # "a few hours"
NO_GPU = "not measured (no GPU here)"


def run_stage(out: Path, stage: str, args: list[str], workers: int, env: dict) -> dict:
    common = [f"outputs_dir={out}", "run=scale", f"workers={workers}", "executor=local"]
    subprocess.run(
        [sys.executable, "-m", "pipeline", f"stage={stage}", *common, *args],
        check=True,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        timeout=1800,
    )
    return json.loads((out / "scale" / stage / "manifest.json").read_text())


def _jsonl(path: Path) -> list[dict]:
    return [json.loads(x) for x in path.read_text().splitlines() if x.strip()]


def measure_family(out: Path, family: str, n: int, workers: int, env: dict) -> dict:
    sample = run_stage(
        out, "sample_problems", [f"families=[{family}]", f"sample.n={n}", "sample.eval_lengths=train"], workers, env
    )
    solve = run_stage(out, "solve", [], workers, env)
    cot = run_stage(out, "make_cot", ["cot.style=template", "cot.per_problem=one"], workers, env)
    problems = _jsonl(out / "scale" / "sample_problems" / "problems.jsonl")
    solutions = _jsonl(out / "scale" / "solve" / "solutions.jsonl")
    rows = len(_jsonl(out / "scale" / "make_cot" / "sft.jsonl"))
    fam = sample["summary"]["families"][family]

    bin_of = {p["id"]: p["length_bin"] for p in problems}
    per_problem: dict[str, float] = defaultdict(float)
    for s in solutions:
        per_problem[s["problem_id"]] += s["seconds"]
    bins: dict[str, dict] = {}
    for pid, b in bin_of.items():
        d = bins.setdefault(b, {"problems": 0, "solve_seconds": 0.0})
        d["problems"] += 1
        d["solve_seconds"] += per_problem.get(pid, 0.0)
    # draws that landed in a bin (kept or not) per kept problem there: what filling that bin costs in draws
    landed: dict[str, int] = defaultdict(int)
    edges = {b: _edges(b) for b in bins}
    for line in (out / "scale" / "sample_problems" / "cache.jsonl").read_text().splitlines():
        for r in json.loads(line)["records"]:
            length = r.get("reference_length")
            if length is None:
                continue
            for b, (lo, hi) in edges.items():
                if lo <= length < hi:
                    landed[b] += 1
    for b, d in bins.items():
        d["solve_core_s_per_problem"] = d["solve_seconds"] / d["problems"]
        d["draws_per_kept"] = landed.get(b, 0) / d["problems"]

    def per_item(manifest: dict, items: int) -> float | None:  # None: no items (an unseen family has no SFT rows)
        return manifest["timings"]["seconds"] * workers / items if items else None

    return {
        "problems": len(problems),
        "draws": fam.get("draws"),
        "unfilled": fam.get("unfilled"),
        "sft_rows": rows,
        # planner calls that found nothing (timeouts mostly): no Solution record, but their seconds are in the stage's
        "solve_failures": solve["counts"].get("rejected_by_reason", {}),
        "seconds": {
            "sample_problems": sample["timings"]["seconds"],
            "solve": solve["timings"]["seconds"],
            "make_cot": cot["timings"]["seconds"],
        },
        "core_s_per_item": {
            "sample_problems": per_item(sample, len(problems)),
            "solve": per_item(solve, len(problems)),
            "make_cot": per_item(cot, rows),
        },
        "bins": dict(sorted(bins.items(), key=lambda kv: _edges(kv[0]))),
    }


def _edges(name: str) -> tuple[float, float]:
    """A bin's half-open length range from its name: "10-20" is [10, 20), "30+" is [30, inf)."""
    if name.endswith("+"):
        return float(name[:-1]), float("inf")
    lo, _, hi = name.partition("-")
    return float(lo), float(hi)


def paper_counts() -> dict:
    """Problems per family, SFT rows and test problems per family, from conf/experiment/paper.yaml and benchmark."""
    paper = OmegaConf.load(ROOT / "conf" / "experiment" / "paper.yaml")
    sets = OmegaConf.to_container(OmegaConf.load(ROOT / "conf" / "benchmark" / "default.yaml").sets)
    counts = OmegaConf.to_container(paper.sample.counts)
    test = {f: (s["n"] or 0) + sum((s.get("per_task_type") or {}).values()) for f, s in sets.items()}
    return {
        "problems": {f: c["train"] + c["eval"] for f, c in counts.items()},
        "sft_rows": {f: c["train"] for f, c in counts.items()},
        "test": test,
    }


def estimate(measured: dict, counts: dict, unseen: str) -> dict:
    def cost(family: str, stage: str) -> float:
        c = measured.get(family, measured[unseen])["core_s_per_item"][stage]
        if c is None:
            raise SystemExit(f"no measured {stage} cost for {family}: measure it among --families")
        return c

    per_scale = {}
    for k in SCALES:
        rows = {
            "sample_problems": sum(cost(f, "sample_problems") * n * k for f, n in counts["problems"].items()),
            "benchmark (test sets)": sum(cost(f, "sample_problems") * n * k for f, n in counts["test"].items()),
            "solve": sum(cost(f, "solve") * n * k for f, n in counts["problems"].items()),
            "make_cot (template)": sum(cost(f, "make_cot") * n * k for f, n in counts["sft_rows"].items()),
        }
        rows["CPU stages, all"] = sum(rows.values())
        per_scale[k] = {stage: s / 3600 for stage, s in rows.items()}
    return per_scale


def executor_for(core_hours: float) -> str:
    return "local" if core_hours <= LOCAL_CORES * LOCAL_HOURS else "ray"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=40, help="sample.n per family")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--families", nargs="+", default=list(FAMILIES), help="the last is the unseen stand-in")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    env = {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    t0 = time.monotonic()
    measured = {}
    with tempfile.TemporaryDirectory(prefix="p2e-bench-scale-") as tmp:
        for family in args.families:
            measured[family] = measure_family(Path(tmp) / family, family, args.n, args.workers, env)
    total = time.monotonic() - t0
    counts = paper_counts()
    est = estimate(measured, counts, args.families[-1])

    print(f"sample.n={args.n} per family, {args.workers} workers, executor=local; run time {total:.0f}s\n")
    print("Per-item CPU cost (core-seconds = stage seconds x workers / items; per core-hour = 3600 / that):\n")
    print(
        "| family | problems | sample_problems core-s/problem | solve core-s/problem | solve failed calls | "
        "make_cot core-s/record | problems/core-hour (sample+solve) |"
    )
    print("| --- | ---: | ---: | ---: | --- | ---: | ---: |")
    for f, m in measured.items():
        c = m["core_s_per_item"]
        both = c["sample_problems"] + c["solve"]
        cot = "-" if c["make_cot"] is None else f"{c['make_cot']:.4f}"
        fails = ", ".join(f"{n} {r}" for r, n in m["solve_failures"].items()) or "0"
        print(
            f"| {f} | {m['problems']} | {c['sample_problems']:.4f} | {c['solve']:.4f} | {fails} | {cot} | "
            f"{3600 / both:,.0f} |"
        )
    print(
        "\nPer plan-length bin (solve: the Solutions' planner seconds summed per problem; sample_problems: draws "
        "that landed in the bin per kept problem):\n"
    )
    print("| family | bin | problems | solve core-s/problem | solve problems/core-hour | draws/kept problem |")
    print("| --- | --- | ---: | ---: | ---: | ---: |")
    for f, m in measured.items():
        for b, d in m["bins"].items():
            s = d["solve_core_s_per_problem"]
            rate = f"{3600 / s:,.0f}" if s > 0 else "-"
            print(f"| {f} | {b} | {d['problems']} | {s:.4f} | {rate} | {d['draws_per_kept']:.1f} |")
    probs, test, rows = (sum(counts[k].values()) for k in ("problems", "test", "sft_rows"))
    print(
        f"\nEstimated cost at the paper's scale ({probs:,} problems, {rows:,} SFT rows, {test:,} test problems: "
        "conf/experiment/paper.yaml, conf/benchmark) and 10x, 100x it; executor: local when it fits one "
        f"{LOCAL_CORES}-core machine in {LOCAL_HOURS} h, else ray:\n"
    )
    print(
        "| stage | "
        + " | ".join(f"{k}x core-hours (h on 2 / 32 cores)" for k in SCALES)
        + " | executor at "
        + " / ".join(f"{k}x" for k in SCALES)
        + " |"
    )
    print("| --- | " + " | ".join("---:" for _ in SCALES) + " | --- |")
    for stage in est[1]:
        cells = [f"{est[k][stage]:.3g} ({est[k][stage] / 2:.2g} / {est[k][stage] / 32:.2g})" for k in SCALES]
        print(
            f"| {stage} | " + " | ".join(cells) + " | " + " / ".join(executor_for(est[k][stage]) for k in SCALES) + " |"
        )
    for stage in ("sft (GPU-hours)", "evaluate with a model (GPU-hours)", "make_cot cot.style=llm (GPU-hours)"):
        print(f"| {stage} | " + " | ".join(NO_GPU for _ in SCALES) + " | - |")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(
            json.dumps(
                {
                    "n": args.n,
                    "workers": args.workers,
                    "run_seconds": total,
                    "measured": measured,
                    "paper_counts": counts,
                    "core_hours": {str(k): v for k, v in est.items()},
                    "gpu_hours": NO_GPU,
                },
                indent=2,
            )
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
