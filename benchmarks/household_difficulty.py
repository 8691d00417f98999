"""How hard the unseen household families are: optimal lengths against the trivial bound.

    python benchmarks/household_difficulty.py [--families ...] [--sizes 4 10 16 22 28] [--n 10]
                                              [--timeout 20] [--json rows.json] [--render rows.json]

For each family and size, draws ``--n`` problems through the sampler's own pieces
(``pipeline.sampling.draws.draw``: the family's generator, its task types in
turn, labelled by the family's labeler, ``optimal`` unless family.yaml names one,
within ``--timeout`` seconds) and compares each optimal length with
``pipeline.generators.household.trivial_bound``: the length of a plan in which
every object that must move moves exactly once. A problem at the bound is
trivial: no put-aside, no second handling, no detour. Prints, per family, a
table by size and one by optimal-length bin (the sampler's bins 0-10, 10-20,
20-30, 30+): problems, how many were labelled optimal within the time limit,
optimal lengths (min / median / max), the mean excess over the bound and the
share of problems at the bound. A problem's optimal length is the labeler's when
it proves one within the time limit, else the generator's
``meta["optimal_length"]`` (a plan it built as long as its lower bound, see
``household.lower_bound``), if any; problems with neither are left out of the
lengths and the share. Where both exist they must agree (counted).
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

from pipeline.families import load_family
from pipeline.generators.household import trivial_bound
from pipeline.pddl.ground import parse_atom
from pipeline.sampling.draws import DraftSpec, DrawSpec, draw

FAMILIES = ["prepare_experiment", "reorganize_room", "machine_parts_assembly"]
BINS = [(0, 10), (10, 20), (20, 30), (30, 10**9)]


def measure(family: str, size: int, n: int, timeout: float, seed: int) -> list[dict]:
    """One row per drawn problem: size, task type, trivial bound, label (or why none), seconds."""
    fam = load_family(family)
    types = list(fam.task_types) or [""]
    rows = []
    for i in range(n):
        draft = DraftSpec(family, str(fam.domain_file), seed, size * 1000 + i, size, types[i % len(types)], 0, 0)
        spec = DrawSpec(draft, fam.labeler or "optimal", timeout, "ff", timeout, 4096)
        t0 = time.monotonic()
        d = draw(spec)
        seconds = time.monotonic() - t0
        goal = [parse_atom(g) for g in d.goal if not g.startswith("(not ")]
        proved = d.reference_length if d.optimal and d.labelled else None
        certified = d.meta.get("optimal_length")  # the generator's plan as long as its lower bound
        rows.append(
            {
                "family": family,
                "size": size,
                "task_type": d.task_type,
                "seconds": round(seconds, 2),
                "bound": trivial_bound([parse_atom(a) for a in d.init], goal) if d.init else None,
                "length": proved if proved is not None else certified,
                "optimal": (proved or certified) is not None,
                "by": "planner" if proved is not None else "construction" if certified is not None else "",
                "disagree": proved is not None and certified is not None and proved != certified,
                "failure": d.failure.value if d.failure else None,
            }
        )
    return rows


def _summary(rows: list[dict]) -> str:
    opt = [r for r in rows if r["optimal"]]
    if not opt:
        return f"| {len(rows)} | 0 | - | - | - | - |"
    lengths = sorted(r["length"] for r in opt)
    excess = statistics.mean(r["length"] - r["bound"] for r in opt)
    share = sum(r["length"] == r["bound"] for r in opt) / len(opt)
    secs = statistics.median(r["seconds"] for r in rows)
    return (
        f"| {len(rows)} | {len(opt)} | {lengths[0]} / {statistics.median(lengths):g} / {lengths[-1]} | "
        f"{excess:.1f} | {share:.0%} | {secs:.2g} |"
    )


def table(rows: list[dict]) -> str:
    head = "| problems | known optimal | length min / median / max | mean excess | at the bound | median s |"
    rule = "| ---: | ---: | ---: | ---: | ---: | ---: |"
    out = []
    for family in dict.fromkeys(r["family"] for r in rows):
        fam_rows = [r for r in rows if r["family"] == family]
        out += [f"### {family}", "", "| size " + head, "| ---: " + rule]
        for size in sorted({r["size"] for r in fam_rows}):
            out.append(f"| {size} " + _summary([r for r in fam_rows if r["size"] == size]))
        out += ["", "| optimal length " + head, "| --- " + rule]
        for lo, hi in BINS:
            in_bin = [r for r in fam_rows if r["optimal"] and lo <= r["length"] < hi]
            label = f"{lo}+" if hi > 1000 else f"{lo}-{hi}"
            out.append(f"| {label} " + _summary(in_bin))
        opt = [r for r in fam_rows if r["optimal"]]
        share = sum(r["length"] == r["bound"] for r in opt) / len(opt) if opt else float("nan")
        planner = sum(r.get("by") == "planner" for r in opt)
        disagree = sum(bool(r.get("disagree")) for r in fam_rows)
        summary = (
            f"all sizes: {len(opt)}/{len(fam_rows)} with a known optimal length ({planner} proved by the "
            f"labeler, the others by construction; {disagree} disagree), {share:.0%} at the trivial bound"
        )
        out += ["", summary, ""]
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--families", nargs="+", default=FAMILIES)
    ap.add_argument("--sizes", type=int, nargs="+", default=[4, 10, 16, 22, 28])
    ap.add_argument("--n", type=int, default=10, help="problems per family and size")
    ap.add_argument("--timeout", type=float, default=20.0, help="seconds for the labeler per problem")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", type=Path, help="also write the rows to this file")
    ap.add_argument("--render", type=Path, help="print the tables of a JSON file written earlier, run nothing")
    args = ap.parse_args(argv)
    if args.render:
        print(table(json.loads(args.render.read_text())))
        return 0
    rows = []
    for family in args.families:
        sizes = load_family(family).sizes
        for size in args.sizes:
            if sizes["min"] <= size <= sizes["max"]:
                rows += measure(family, size, args.n, args.timeout, args.seed)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))
    print(table(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
