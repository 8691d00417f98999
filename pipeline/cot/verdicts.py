"""What make_cot's stats.json says about the LLM's answers: the checks' verdicts and where prompts came from.

``checks`` (cot.style=llm or direct; zeros otherwise)::

    {"mode": "record" | "filter", "style": "llm", "judged": 120, "passed": 31, "kept": 120,
     "failed": {"final_plan_matches": 4, "actions_in_order": 70, "no_false_claims": 52},
     "by_family": {"bw_classic": {"judged": 60, "passed": 20, "failed": {...}}}}

``judged`` counts the answers that had something to keep (an alignment CoT
with a ``<REASON>`` block, any direct answer); those without are in
``rejected``. ``passed`` passed every check; ``failed`` counts answers per
failing check (one answer can fail several); ``kept`` is ``judged`` under
``record`` and ``passed`` under ``filter``. For direct answers the one check is
``plan_succeeds`` (the evaluation's scorer) and ``score`` adds the mean
progress score and the counts of valid and successful plans.

``paraphrase``: ``{"mode", "source": {original|template|llm: n}, "fallback":
{why: n}, "distinct_llm": n}`` over the kept rows' user prompts (train split
only is reworded; ``fallback`` counts train rows whose LLM rewording was not
usable, and why).
"""

from __future__ import annotations

from collections import Counter

from pipeline.records import CotRecord

JUDGED_STYLES = ("llm", "direct")


def _count(records: list[CotRecord]) -> dict:
    failed: Counter = Counter()
    for r in records:
        failed.update(r.checks.get("failed", {}).keys())
    return {"judged": len(records), "passed": sum(1 for r in records if r.verified), "failed": dict(failed)}


def checks_stats(judged: list[CotRecord], mode: str, style: str) -> dict:
    """The checks' verdicts on every judged answer (before cot.checks dropped any)."""
    rows = [r for r in judged if r.style in JUDGED_STYLES]
    out = {"mode": mode, "style": style, **_count(rows)}
    out["kept"] = out["judged"] if mode == "record" else out["passed"]
    out["by_family"] = {f: _count([r for r in rows if r.family == f]) for f in sorted({r.family for r in rows})}
    scores = [r.checks["score"] for r in rows if "score" in r.checks]
    if scores:
        out["score"] = {
            "valid": sum(bool(s["valid"]) for s in scores),
            "success": sum(bool(s["success"]) for s in scores),
            "mean_progress_score": sum(float(s["progress_score"]) for s in scores) / len(scores),
        }
    return out


def paraphrase_stats(records: list[CotRecord], mode: str) -> dict:
    source = Counter(r.paraphrase.get("source", "original") for r in records)
    fallback = Counter(r.paraphrase["fallback"] for r in records if r.paraphrase.get("fallback"))
    distinct = {r.paraphrase["hash"] for r in records if r.paraphrase.get("hash")}
    return {"mode": mode, "source": dict(source), "fallback": dict(fallback), "distinct_llm": len(distinct)}
