"""Compare two runs of the pipeline by content: problems, solutions, SFT rows, preference pairs, report numbers.

    python benchmarks/compare_runs.py OLD_RUN_DIR NEW_RUN_DIR

Made for the framework redesign (issue 11), whose promise was "the same records as before": field
names were unified (a solution's ``kind`` is ``plan_kind``; ``optimal_length`` is ``reference_length``
and ``optimal_length`` only when optimal; ``draw_key`` is ``key``), and file paths moved (PDDL files
under ``sample_problems/pddl/``). Old records are mapped to the new names, then every record is compared
field by field (cache keys, file paths and timings left out; PDDL files compared by their text). Prints
what is equal and what differs; exit 0 when problems, solutions and the report's numbers are equal.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

IGNORED = {"key", "draw_key", "seconds", "domain_file", "problem_file", "task_kind", "data"}


def _jsonl(path: Path) -> list[dict]:
    return [json.loads(x) for x in path.read_text().splitlines() if x.strip()] if path.exists() else []


def _files_root(stage: Path) -> Path:
    return stage / "pddl" if (stage / "pddl").is_dir() else stage


def _problem(p: dict, root: Path) -> dict:
    p = dict(p)
    if "reference_length" not in p:  # the old names
        p["reference_length"] = p["optimal_length"]
        p["optimal_length"] = p["optimal_length"] if p["optimal"] else None
    p["pddl"] = ((root / p["domain_file"]).read_text(), (root / p["problem_file"]).read_text())
    return {k: v for k, v in p.items() if k not in IGNORED}


def _solution(s: dict) -> dict:
    s = dict(s)
    if "plan_kind" not in s:  # the old names; the old records left best_known out when false
        s["plan_kind"] = s.pop("kind")
        s["reference_length"] = s.pop("optimal_length")
        s.setdefault("best_known", False)
        s.setdefault("same_as", None)
    return {k: v for k, v in s.items() if k not in IGNORED}


def _sft(r: dict) -> dict:
    r = dict(r)
    if "reference_length" not in r:
        r["reference_length"] = r.pop("optimal_length")
    return {k: v for k, v in r.items() if k not in IGNORED}


def _pair(r: dict) -> dict:
    return {k: v for k, v in r.items() if k not in IGNORED}


def _compare(name: str, old: list[dict], new: list[dict], ident, parts=None) -> bool:
    """Records matched by ``ident``; ``parts``: named views compared separately (what differs where)."""
    o, n = {ident(r): r for r in old}, {ident(r): r for r in new}
    only_old, only_new = sorted(set(o) - set(n), key=str), sorted(set(n) - set(o), key=str)
    same = [k for k in o if k in n and o[k] == n[k]]
    print(
        f"{name}: {len(old)} old, {len(new)} new, {len(same)} equal, {len(only_old)} only old, {len(only_new)} only new"
    )
    differing = [k for k in o if k in n and o[k] != n[k]]
    if differing:
        fields: dict[str, int] = {}
        for k in differing:
            for f in set(o[k]) | set(n[k]):
                if f not in o[k] or f not in n[k] or o[k][f] != n[k][f]:
                    fields[f] = fields.get(f, 0) + 1
        print(f"  {len(differing)} differ; by field: {dict(sorted(fields.items()))}")
        for label, view in (parts or {}).items():
            equal = sum(1 for k in differing if view(o[k]) == view(n[k]))
            print(f"  of those, {equal} equal in {label}")
    return not differing and not only_old and not only_new


def _report_numbers(run: Path) -> dict:
    path = run / "report" / "results.json"
    if not path.exists():
        return {}
    models = json.loads(path.read_text())["models"]
    return {m: {k: v for k, v in d.items() if k != "source"} for m, d in models.items()}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old", type=Path)
    ap.add_argument("new", type=Path)
    a = ap.parse_args(argv)
    ok = True
    so, sn = a.old / "sample_problems", a.new / "sample_problems"
    ok &= _compare(
        "problems",
        [_problem(p, _files_root(so)) for p in _jsonl(so / "problems.jsonl")],
        [_problem(p, _files_root(sn)) for p in _jsonl(sn / "problems.jsonl")],
        lambda r: r["id"],
    )
    ok &= _compare(
        "solutions",
        [_solution(s) for s in _jsonl(a.old / "solve" / "solutions.jsonl")],
        [_solution(s) for s in _jsonl(a.new / "solve" / "solutions.jsonl")],
        lambda r: (r["problem_id"], tuple(r["plan"]), r["plan_kind"]),
    )
    sft_views = {
        "everything but the assistant's wording": lambda r: {**r, "messages": r["messages"][:2]},
        "the system prompt, plan and final block": lambda r: (
            r["messages"][0],
            r["plan"],
            r["messages"][2]["content"].rsplit("<FINAL>", 1)[-1],
        ),
    }
    _compare(
        "sft rows",
        [_sft(r) for r in _jsonl(a.old / "make_cot" / "sft.jsonl")],
        [_sft(r) for r in _jsonl(a.new / "make_cot" / "sft.jsonl")],
        lambda r: (r["problem_id"], tuple(r["plan"]), r["plan_kind"]),
        sft_views,
    )
    pair_views = {"kind and detail": lambda r: (r["rejected_kind"], r["detail"], r["prompt"][0])}
    _compare(
        "preference pairs",
        [_pair(r) for r in _jsonl(a.old / "make_cot" / "preference.jsonl")],
        [_pair(r) for r in _jsonl(a.new / "make_cot" / "preference.jsonl")],
        lambda r: (r["problem_id"], r["rejected_kind"]),
        pair_views,
    )
    ro, rn = _report_numbers(a.old), _report_numbers(a.new)
    same = ro == rn
    print(f"report numbers: {'equal' if same else 'differ'} ({', '.join(sorted(ro))} vs {', '.join(sorted(rn))})")
    if not same:
        for m in sorted(set(ro) | set(rn)):
            if ro.get(m) != rn.get(m):
                print(
                    f"  {m}: old {json.dumps(ro.get(m), sort_keys=True)[:300]}\n  {m}: new "
                    f"{json.dumps(rn.get(m), sort_keys=True)[:300]}"
                )
    ok &= same
    print("same problems, solutions and report numbers" if ok else "DIFFERENT (see above)")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
