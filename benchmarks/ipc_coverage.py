"""Coverage on an IPC collection: what parses, what each planner mode solves, and whether our validator agrees
with VAL on every plan found and its broken variants.

    python benchmarks/ipc_coverage.py DIR [--domains NAME ...] [--problems 2] [--timeout 30] [--modes ff lama-first]
        [--markdown] [--json FILE]

DIR holds one folder a domain, as IPC collections ship them (aibasel/downward-benchmarks: ``domain.pddl`` or a
domain per problem beside the problems; read by :func:`pipeline.benchmark_folder.folder_tasks`). Per domain, its
first ``--problems`` problems in name order are parsed, solved by each ``--modes`` mode of ``pipeline.solve`` and
by Fast Downward's own ``lama-first`` alias (the baseline, run as its driver runs it, at the same time limit),
and every plan found, with its broken variants (a step dropped, two swapped, an argument replaced, the plan cut
short), is checked by our validator and by VAL (verdict, first bad step, cost:
``benchmarks/validator_vs_val.py``). A domain refused for numeric fluents or durative actions is not classical
and is counted apart. Prints one row a domain and the totals; exits 1 when a plan's verdicts disagree.
"""

from __future__ import annotations

import argparse
import json
import random
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from validator_vs_val import compare, lama_first  # noqa: E402 -- the folder of this script, put on the path above

NOT_CLASSICAL = (":numeric-fluents", ":durative-actions", ":timed-initial-literals", ":object-fluents")


@dataclass
class DomainRow:
    domain: str
    problems: int = 0
    parsed: int = 0
    refused: str = ""  # the first refusal's message (one line)
    classical: bool = True
    solved: dict[str, int] = field(default_factory=dict)  # mode -> problems solved
    seconds: dict[str, float] = field(default_factory=dict)  # mode -> summed time of the solved ones
    plans: int = 0  # plans checked against VAL (found plans and their variants)
    val_unread: int = 0  # problems VAL itself cannot read ("Problem in domain definition!"): nothing to compare
    disagreements: list[str] = field(default_factory=list)


def _first_line(exc: Exception) -> str:
    return str(exc).splitlines()[0][:200]


def domain_row(folder: Path, modes: list[str], n: int, timeout: float, rng: random.Random) -> DomainRow:
    from support.val_detail import fuzzed

    from pipeline.benchmark_folder import folder_tasks
    from pipeline.errors import PipelineError, UnsupportedRequirementError
    from pipeline.pddl import load_task
    from pipeline.planners import solve

    row = DomainRow(folder.name, solved={m: 0 for m in [*modes, "fd-lama-first"]})
    row.seconds = {m: 0.0 for m in row.solved}
    try:
        tasks = sorted(folder_tasks(folder), key=lambda t: t.problem_file)[:n]
    except PipelineError as exc:
        row.refused = f"layout: {_first_line(exc)}"
        return row
    row.problems = len(tasks)
    for t in tasks:
        domain, problem = folder / t.domain_file, folder / t.problem_file
        try:
            task = load_task(domain, problem)
            task.strips  # noqa: B018 -- grounding can refuse too
        except UnsupportedRequirementError as exc:
            row.refused = row.refused or _first_line(exc)
            row.classical = row.classical and exc.requirement not in NOT_CLASSICAL
            continue
        except PipelineError as exc:
            row.refused = row.refused or _first_line(exc)
            continue
        row.parsed += 1
        plans = []
        for mode in modes:
            result = solve(task, mode=mode, timeout=timeout)
            if result.status.found:
                row.solved[mode] += 1
                row.seconds[mode] += result.seconds
                plans.append(list(result.plan))
        t0 = time.perf_counter()
        baseline = lama_first(domain, problem, timeout)
        if baseline is not None:
            row.solved["fd-lama-first"] += 1
            row.seconds["fd-lama-first"] += time.perf_counter() - t0
            plans.append(baseline)
        strips = task.strips
        by_type = {ty: strips.objects_of_type(ty) for ty in set(strips.objects.values())}
        checked = []
        for plan in plans:
            if plan not in checked:
                checked += [plan, *fuzzed(plan, by_type, strips.objects, rng)]
        if checked:
            try:
                count, wrong = compare(domain, problem, checked)
            except AssertionError as exc:  # VAL printed no verdict: it could not read the domain or problem
                if "VAL gave no verdict" not in str(exc):
                    raise
                row.val_unread += 1
                continue
            row.plans += count
            row.disagreements += wrong
    return row


def distinct(folders: list[Path]) -> list[list[Path]]:
    """The folders grouped by the domain name their domain files define, each group in name order."""
    from pipeline.pddl.parse import domain_name_of, read_text

    groups: dict[str, list[Path]] = {}
    for folder in folders:
        domains = sorted(p for p in folder.glob("*domain*.pddl"))
        name = domain_name_of(read_text(domains[0])) if domains else folder.name
        groups.setdefault(name, []).append(folder)
    return sorted(groups.values())


def table(rows: list[DomainRow], modes: list[str]) -> str:
    cols = [*modes, "fd-lama-first"]
    head = ["domain", "parsed", *[f"solved: {m}" for m in cols], "plans vs VAL", "refused"]
    lines = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    for r in rows:
        cells = [r.domain, f"{r.parsed}/{r.problems}", *[str(r.solved.get(m, 0)) for m in cols]]
        agree = f"{r.plans - len(r.disagreements)}/{r.plans}" + (
            f" (VAL cannot read {r.val_unread})" if r.val_unread else ""
        )
        cells += [agree, r.refused.replace("|", "/")[:90]]
        lines.append("| " + " | ".join(cells) + " |")
    classical = [r for r in rows if r.classical]
    totals = [
        f"**classical ({len(classical)} domains)**",
        f"{sum(r.parsed for r in classical)}/{sum(r.problems for r in classical)}",
        *[str(sum(r.solved.get(m, 0) for r in classical)) for m in cols],
        f"{sum(r.plans - len(r.disagreements) for r in rows)}/{sum(r.plans for r in rows)}",
        f"{len(rows) - len(classical)} domains not classical",
    ]
    lines.append("| " + " | ".join(totals) + " |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir", type=Path)
    ap.add_argument("--domains", nargs="*", help="folder names under DIR (default: all)")
    ap.add_argument("--problems", type=int, default=2, help="the first N problems of each domain (default 2)")
    ap.add_argument("--timeout", type=float, default=30.0, help="seconds a planner call (default 30)")
    ap.add_argument("--modes", nargs="+", default=None, help="pipeline.solve modes (default: ff lama-first)")
    ap.add_argument("--seed", type=int, default=0, help="the broken variants' seed")
    ap.add_argument("--json", type=Path, help="also write the rows as JSON")
    ap.add_argument(
        "--distinct",
        action="store_true",
        help="one folder a domain name (IPC ships one domain in several tracks: barman-opt11, barman-sat11, ...)",
    )
    args = ap.parse_args(argv)
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))  # the VAL oracle lives with the tests
    from pipeline.planners import MODES

    modes = args.modes or [m for m in ("ff", "lama-first") if m in MODES]
    unknown = [m for m in modes if m not in MODES]
    if unknown:
        ap.error(f"--modes: unknown {', '.join(unknown)}; expected some of {', '.join(MODES)}")
    if not args.dir.is_dir():
        ap.error(f"{args.dir}: no such folder")
    folders = sorted(p for p in args.dir.iterdir() if p.is_dir() and not p.name.startswith("."))
    if args.domains:
        missing = sorted(set(args.domains) - {p.name for p in folders})
        if missing:
            ap.error(f"--domains: no folder {', '.join(missing)} under {args.dir}")
        folders = [p for p in folders if p.name in args.domains]
    # --distinct: one folder a domain name, the next of its tracks when a folder's layout cannot be read (a copy
    # that lacks some files)
    groups = distinct(folders) if args.distinct else [[f] for f in folders]
    rng = random.Random(args.seed)
    rows = []
    t0 = time.perf_counter()
    for i, group in enumerate(groups, 1):
        for folder in group:
            try:
                row = domain_row(folder, modes, args.problems, args.timeout, rng)
            except Exception as exc:  # noqa: BLE001 -- one domain's crash is a finding of this benchmark, not its end
                row = DomainRow(folder.name, refused=f"crash: {type(exc).__name__}: {_first_line(exc)}")
            if not row.refused.startswith("layout:"):
                break
        rows.append(row)
        solved = " ".join(f"{m}={v}" for m, v in row.solved.items())
        print(
            f"[{i}/{len(groups)}] {row.domain}: parsed {row.parsed}/{row.problems}, {solved}, "
            f"{row.plans - len(row.disagreements)}/{row.plans} plans agree with VAL"
            + (f"; refused: {row.refused[:120]}" if row.refused else ""),
            file=sys.stderr,
            flush=True,
        )
        for w in row.disagreements:
            print("  disagreement: " + w[:600], file=sys.stderr)
    print(table(rows, modes))
    spent = time.perf_counter() - t0
    print(f"\n{spent:.0f} s; timeout {args.timeout:g} s a planner call; first {args.problems} problems a domain")
    if args.json:
        args.json.write_text(json.dumps([asdict(r) for r in rows], indent=1))
    return 1 if any(r.disagreements for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
