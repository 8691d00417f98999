"""Aggregate eval records into the summary: per row overall, per family, per plan-length bin, seen vs unseen.

Rows with several samples per problem (pass@k) count a problem as solved when
any sample succeeds, with its best progress score; every other row has one
record per problem.
"""

from __future__ import annotations

from statistics import fmean

METRICS = (
    "success_rate",
    "progress_score",
    "goal_fraction",
    "valid_rate",
    "mean_tokens",
)


def _per_problem(records: list[dict]) -> list[dict]:
    by: dict[str, list[dict]] = {}
    for r in records:
        by.setdefault(r["problem_id"], []).append(r)
    out = []
    for recs in by.values():
        first = recs[0]
        out.append({
            "family": first["family"], "family_split": first["family_split"], "length_bin": first["length_bin"],
            "success": any(r["success"] for r in recs), "progress_score": max(r["progress_score"] for r in recs),
            "goal_fraction": max(r["goal_fraction"] for r in recs), "valid": any(r["valid"] for r in recs),
            "tokens": fmean(r["tokens"] for r in recs),
        })  # fmt: skip
    return out


def metrics(problems: list[dict]) -> dict:
    if not problems:
        return {"n": 0, **dict.fromkeys(METRICS, 0.0)}
    return {
        "n": len(problems),
        "success_rate": round(fmean(p["success"] for p in problems), 4),
        "progress_score": round(fmean(p["progress_score"] for p in problems), 4),
        "goal_fraction": round(fmean(p["goal_fraction"] for p in problems), 4),
        "valid_rate": round(fmean(p["valid"] for p in problems), 4),
        "mean_tokens": round(fmean(p["tokens"] for p in problems), 1),
    }


def _group(problems: list[dict], key: str, order: list[str]) -> dict:
    present = {p[key] for p in problems}
    return {k: metrics([p for p in problems if p[key] == k]) for k in order if k in present}


def summarize(records: list[dict], rows: list[dict], families: dict[str, str], bins: list[str]) -> dict:
    """``rows``: [{"name", "kind", "baseline", "source"}] in report order."""
    models = {}
    for row in rows:
        problems = _per_problem([r for r in records if r["model"] == row["name"]])
        models[row["name"]] = {
            "kind": row["kind"],
            "baseline": row["baseline"],
            "source": row["source"],
            "overall": metrics(problems),
            "by_family": _group(problems, "family", list(families)),
            "by_bin": _group(problems, "length_bin", bins),
            "by_split": _group(problems, "family_split", ["seen", "unseen"]),
        }
    return {"families": families, "bins": bins, "models": models}
