"""The plain-problem reader beside unified-planning's on a collection: how many problems it reads, whether the two
agree, and the time each takes.

    python benchmarks/plain_reader_agreement.py DIR [--per-domain N] [--max-kb 200]

DIR holds one folder a domain (an IPC collection: pipeline.benchmark_folder.folder_tasks reads each). Per domain,
its first N problems in name order (all without --per-domain), each no larger than --max-kb (unified-planning's
reader is quadratic: a big problem takes it minutes), are read both ways (``parse_task`` with the plain reader on,
and off) and compared as tests/pddl/test_plain_problem.py compares them: equal Problems and grounded tasks, or the
same error. Prints the counts (read by the plain reader and equal; left to unified-planning and equal; different)
and the summed seconds of each reader on the problems the plain reader read, as a ratio. Exits 1 on a difference.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))  # the comparison lives with the tests
from support.plain_reader import assert_same, outcome, pairs, plain  # noqa: E402

from pipeline.pddl.parse import read_text  # noqa: E402


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("dir", type=Path)
    p.add_argument("--per-domain", type=int, default=None)
    p.add_argument("--max-kb", type=float, default=200.0)
    args = p.parse_args()
    counts = {"plain": 0, "library": 0, "skipped (size)": 0}
    differ, ours_s, library_s = [], 0.0, 0.0
    for sub in sorted(d for d in args.dir.iterdir() if d.is_dir()):
        for domain_file, problem_file in pairs([sub])[: args.per_domain]:
            if problem_file.stat().st_size > args.max_kb * 1024:
                counts["skipped (size)"] += 1
                continue
            domain, problem = read_text(domain_file), read_text(problem_file)
            files = (str(domain_file), str(problem_file))
            try:
                assert_same(domain, problem, files, ground=False)
            except AssertionError:
                differ.append(str(problem_file))
                print(f"DIFFERENT: {problem_file}", flush=True)
                continue
            if plain(domain, problem):
                counts["plain"] += 1
                t = time.perf_counter()
                outcome(domain, problem, files, library=False)
                ours_s += time.perf_counter() - t
                t = time.perf_counter()
                outcome(domain, problem, files, library=True)
                library_s += time.perf_counter() - t
            else:
                counts["library"] += 1
        print(f"{sub.name}: {counts}, {len(differ)} different", flush=True)
    print(
        f"read by the plain reader and equal: {counts['plain']}; left to unified-planning and equal: "
        f"{counts['library']}; different: {len(differ)}; skipped for size: {counts['skipped (size)']}"
    )
    if counts["plain"]:
        print(
            f"on the plain ones: parse_task {ours_s:.1f} s, with unified-planning's reader {library_s:.1f} s "
            f"({library_s / ours_s:.2f}x the time)"
        )
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
