"""Aggregate eval records into the summary: per row overall, per family, per task type, per plan-length bin,
seen vs unseen.

Rows with several samples per problem (pass@k) count a problem as solved when
any sample succeeds, with its best progress score; every other row has one
record per problem.

Two progress metrics: ``progress_score`` is the paper's eq. 10 (Jaccard of the
state after the last valid step with the full target state) and
``goal_progress_score`` the same against the goal atoms only (the partial PDDL
goal). Results written before the second existed lack it: it is then left out,
never made up.

"Overall" as the paper aggregates it (:func:`combine`): its Overall columns
are means over *problems*, pooled, not means over families. Table 7's Overall
token counts equal, to the token, the problem-weighted mean of the BW Hard
(600 problems: stack, unstack, reorder 200 each), BW Align and the three unseen
columns (200 each), i.e. the 1,400 problems of the seven 200-problem test sets
of B.2.1, with BW Classic's 100 not counted; Tables 5 and 6 fit the same
weights within rounding, while the mean of the six family columns misses by up
to 0.05. ``overall`` here pools every problem evaluated; the report re-pools
the families it is asked to (``report.overall``, ``report.overall_exclude``).
"""

from __future__ import annotations

from collections import Counter
from statistics import fmean

METRICS = (
    "success_rate",
    "progress_score",
    "goal_progress_score",
    "goal_fraction",
    "valid_rate",
    "mean_tokens",
)
OPTIONAL = ("goal_progress_score",)  # absent from results written before it existed
POOLED, FAMILY_MEAN = "pooled", "family_mean"  # the readings of "overall" (:func:`combine`)


def _best(recs: list[dict], key: str):
    values = [r[key] for r in recs if r.get(key) is not None]
    return max(values) if values else None


def _by_problem(records: list[dict]) -> dict[str, list[dict]]:
    by: dict[str, list[dict]] = {}
    for r in records:
        by.setdefault(r["problem_id"], []).append(r)
    return by


def _solved(recs: list[dict]) -> bool:
    """One row's answers to one problem: solved when any sample is (pass@k; every other row has one answer)."""
    return any(r["success"] for r in recs)


def solved(records: list[dict]) -> dict[str, dict[str, bool]]:
    """{row: {problem id: solved}}, rows in first-met order: the per-problem successes behind the success rates
    (what a paired test between two rows on the same problems reads)."""
    by_row: dict[str, list[dict]] = {}
    for r in records:
        by_row.setdefault(r["model"], []).append(r)
    return {m: {pid: _solved(recs) for pid, recs in _by_problem(mine).items()} for m, mine in by_row.items()}


def _per_problem(records: list[dict]) -> list[dict]:
    out = []
    for recs in _by_problem(records).values():
        first = recs[0]
        out.append(
            {
                "family": first["family"],
                "family_split": first["family_split"],
                "length_bin": first["length_bin"],
                "task_type": first.get("task_type") or None,  # results written before task types: no breakdown
                "success": _solved(recs),
                "progress_score": max(r["progress_score"] for r in recs),
                "goal_progress_score": _best(recs, "goal_progress_score"),
                "goal_fraction": max(r["goal_fraction"] for r in recs),
                "valid": any(r["valid"] for r in recs),
                "tokens": fmean(r["tokens"] for r in recs),
            }
        )
    return out


def metrics(problems: list[dict]) -> dict:
    if not problems:
        return {"n": 0, **dict.fromkeys(METRICS, 0.0)}
    out = {
        "n": len(problems),
        "success_rate": round(fmean(p["success"] for p in problems), 4),
        "progress_score": round(fmean(p["progress_score"] for p in problems), 4),
        "goal_fraction": round(fmean(p["goal_fraction"] for p in problems), 4),
        "valid_rate": round(fmean(p["valid"] for p in problems), 4),
        "mean_tokens": round(fmean(p["tokens"] for p in problems), 1),
    }
    goal = [p["goal_progress_score"] for p in problems if p.get("goal_progress_score") is not None]
    if len(goal) == len(problems):  # a mean over some of the problems would not be the group's
        out["goal_progress_score"] = round(fmean(goal), 4)
    return out


def _group(problems: list[dict], key: str, order: list[str]) -> dict:
    present = {p[key] for p in problems}
    return {k: metrics([p for p in problems if p[key] == k]) for k in order if k in present}


def _by_task_type(problems: list[dict], families: list[str]) -> dict:
    """{family: {task type: metrics}}, task types in first-seen order; problems without a task type left out."""
    out: dict[str, dict] = {}
    for fam in families:
        mine = [p for p in problems if p["family"] == fam and p["task_type"]]
        if mine:
            out[fam] = _group(mine, "task_type", list(dict.fromkeys(p["task_type"] for p in mine)))
    return out


def combine(by_family: dict[str, dict], how: str = POOLED, exclude=()) -> dict:
    """One overall from per-family metrics: ``pooled`` (every problem counts once, the paper's reading: the
    families weighted by their problem counts) or ``family_mean`` (every family counts once).

    ``exclude``: families left out (the paper's Overall leaves out BW Classic). Pooled over every family, this
    equals ``overall`` up to the rounding of the family figures. A metric some family lacks is left out.
    """
    if how not in (POOLED, FAMILY_MEAN):
        raise ValueError(f"overall aggregation {how!r}: expected {POOLED!r} or {FAMILY_MEAN!r}")
    groups = [g for fam, g in by_family.items() if fam not in set(exclude) and isinstance(g, dict) and g.get("n")]
    n = sum(int(g["n"]) for g in groups)
    if not groups:
        return {"n": 0, **{k: None for k in METRICS}}
    out: dict = {"n": n}
    for k in METRICS:
        values = [g.get(k) for g in groups]
        if any(not isinstance(v, (int, float)) or isinstance(v, bool) for v in values):
            continue
        weights = [int(g["n"]) for g in groups] if how == POOLED else [1] * len(groups)
        out[k] = sum(w * v for w, v in zip(weights, values, strict=False)) / sum(weights)
    return out


def _tally(values) -> dict[str, int]:
    """How many answers said what (the keys present in the records only; {} for results without them)."""
    return dict(Counter(str(v) for v in values if v is not None))


def kind_metrics(records: list[dict]) -> dict[str, float]:
    """Means of the numeric scores a task kind adds to its answers' ``metrics`` (grid: spl, steps, calls, ...),
    over the answers that have each; {} for kinds that add none (pddl's ``extract`` is a name, not a number)."""
    values: dict[str, list[float]] = {}
    for r in records:
        for key, v in (r.get("metrics") or {}).items():
            if isinstance(v, (int, float)):  # a bool counts as 0/1: a rate
                values.setdefault(key, []).append(float(v))
    return {key: round(fmean(vs), 4) for key, vs in values.items()}


def summarize(records: list[dict], rows: list[dict], families: dict[str, str], bins: list[str]) -> dict:
    """``rows``: [{"name", "kind", "baseline", "source"}] in report order."""
    models = {}
    for row in rows:
        mine = [r for r in records if r["model"] == row["name"]]
        problems = _per_problem(mine)
        models[row["name"]] = {
            "kind": row["kind"],
            "baseline": row["baseline"],
            "source": row["source"],
            "overall": metrics(problems),
            "by_family": _group(problems, "family", list(families)),
            "by_task_type": _by_task_type(problems, list(families)),
            "by_bin": _group(problems, "length_bin", bins),
            "by_split": _group(problems, "family_split", ["seen", "unseen"]),
            # How the answers were read and scored, so the report can say it: the reader of <FINAL> (eval.extract,
            # as the pddl kind records it in each answer's metrics) and the reference of eqs. 9-10 (target or goal).
            "extract": _tally((r.get("metrics") or {}).get("extract") for r in mine),
            "scored_against": _tally(r.get("scored_against") for r in mine),
        }
        extra = kind_metrics(mine)
        if extra:  # only kinds that score more than the paper's metrics: PDDL summaries keep their shape
            models[row["name"]]["kind_metrics"] = {
                "overall": extra,
                "by_family": {
                    f: kind_metrics([r for r in mine if r["family"] == f])
                    for f in families
                    if any(r["family"] == f for r in mine)
                },
                "by_bin": {
                    b: kind_metrics([r for r in mine if r["length_bin"] == b])
                    for b in bins
                    if any(r["length_bin"] == b for r in mine)
                },
            }
    return {"families": families, "bins": bins, "models": models}
