"""R2C's Table 2 (its ablation) in one command: each row's experiment trained with several init seeds, one table.

    python benchmarks/r2c_table2.py [--seeds 0 1] [--outputs outputs] [--table-only] [--markdown PATH]

Each paper row is a row of one of our experiments (pipeline/kinds/grid/published.py): the quickstart's model
evaluated three ways, as the paper evaluates one model (``sft+hlp+noisy``: noisy perception and its own subgoals,
the Base row; ``sft+hlp``: + GT Seg.; ``sft``: + GT Seg., GT Goal), and the CoT ablations trained on their own
records (``r2c_no_selection``: - SA; ``r2c_no_cotd``: - CoT). Every (experiment, seed) pair runs as
``python -m pipeline experiment=E train.tiny.seed=S run=E__seed_S`` (a finished run is not redone: its stages
are complete and skipped), then the table is read from each run's ``report/results.json``: the row's SR and
GC on the seen and unseen families, as the mean over seeds with the range (min-max) beside it, the random row's
(the floor) and the paper's published figures beside them. ``--table-only`` reads existing runs and trains
nothing.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

from pipeline.kinds.grid.published import COLUMNS, ROWS, TABLE

REPO = Path(__file__).resolve().parents[1]

FLOOR = "random"


def run_name(experiment: str, seed: int) -> str:
    return f"{experiment}__seed_{seed}"


def train(experiment: str, seed: int, outputs: Path) -> float:
    """Run one (experiment, seed) to its report; seconds taken (a finished run takes a few)."""
    t0 = time.perf_counter()
    cmd = [
        sys.executable,
        "-m",
        "pipeline",
        f"experiment={experiment}",
        f"train.tiny.seed={seed}",
        f"run={run_name(experiment, seed)}",
        f"outputs_dir={outputs}",
    ]
    done = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True)
    if done.returncode != 0:
        tail = "\n".join((done.stderr or done.stdout).splitlines()[-15:])
        raise SystemExit(f"r2c_table2: {' '.join(cmd[2:])} failed (exit {done.returncode}):\n{tail}")
    return time.perf_counter() - t0


def figures(results: Path, model: str) -> tuple[float | None, ...] | None:
    """(seen SR, seen GC, unseen SR, unseen GC) of a row in a run's results.json, None when the row is absent."""
    if not results.is_file():
        return None
    grid = json.loads(results.read_text()).get("grid") or {}
    entry = (grid.get("models") or {}).get(model)
    if entry is None:
        return None
    split = entry.get("by_split") or {}
    out = []
    for name in ("seen", "unseen"):
        s = split.get(name) or {}
        out += [s.get("success_rate"), s.get("goal_condition")]
    return tuple(out)


def cell(values: list[float | None]) -> str:
    got = [v for v in values if v is not None]
    if not got:
        return "–"
    mean = sum(got) / len(got)
    spread = f" ({100 * min(got):.0f}–{100 * max(got):.0f})" if len(got) > 1 else ""
    return f"{100 * mean:.1f}{spread}"


def table(outputs: Path, seeds: list[int]) -> str:
    head = ["R2C Table 2 row", "ours: experiment, row", "seeds", *(f"ours {c}" for c in COLUMNS)]
    head += [f"paper {c}" for c in COLUMNS]
    lines = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    floors: dict[str, tuple] = {}  # run -> its random row's figures (one run holds several paper rows)
    for paper_row, (experiment, model, published) in ROWS.items():
        runs = [figures(outputs / run_name(experiment, s) / "report" / "results.json", model) for s in seeds]
        for s in seeds:
            f = figures(outputs / run_name(experiment, s) / "report" / "results.json", FLOOR)
            if f is not None:
                floors[run_name(experiment, s)] = f
        got = [r for r in runs if r is not None]
        ours = [cell([r[i] for r in got]) for i in range(len(COLUMNS))]
        row = [paper_row, f"`{experiment}` {model}", str(len(got)), *ours, *(f"{v:.2f}" for v in published)]
        lines.append("| " + " | ".join(row) + " |")
    if floors:
        ours = [cell([f[i] for f in floors.values()]) for i in range(len(COLUMNS))]
        lines.append("| random legal move (our floor) | every row's runs | " + f"{len(floors)} | " + " | ".join(ours))
        lines[-1] += " | – | – | – | – |"
    note = (
        f"\nSR and GC in percent: ours the mean over init seeds {', '.join(map(str, seeds))} (min–max in brackets), "
        f"the row on each run's held-out episodes (seen: grid_room's unseen layouts; unseen: grid_unseen's "
        f"held-out classes and room type); the paper's {TABLE} on ALFRED (Val Seen / Val Unseen) beside them, "
        "context rather than a like-for-like comparison."
    )
    return "\n".join(lines) + "\n" + note


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    ap.add_argument("--outputs", type=Path, default=REPO / "outputs")
    ap.add_argument("--table-only", action="store_true", help="read existing runs, train nothing")
    ap.add_argument("--markdown", type=Path, default=None, help="also write the table here")
    args = ap.parse_args(argv)
    if not args.table_only:
        for experiment in dict.fromkeys(e for e, _, _ in ROWS.values()):  # each experiment once
            for seed in args.seeds:
                took = train(experiment, seed, args.outputs)
                print(f"{run_name(experiment, seed)}: {took:.0f} s", file=sys.stderr, flush=True)
    text = table(args.outputs, args.seeds)
    print(text)
    if args.markdown:
        args.markdown.write_text(text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
