"""results.json: the report's numbers in machine-readable form (for scripts and the quickstart's check)."""

from __future__ import annotations

from pipeline.report import published
from pipeline.report.inputs import ReportInputs

OVERALL_FIELDS = ("n", "success_rate", "progress_score", "goal_fraction", "valid_rate", "mean_tokens")


def _metrics(group: dict) -> dict:
    """A group's metrics with rates as floats (an aggregate of bools may arrive as int 1); other keys kept."""
    out = dict(group)
    for k in OVERALL_FIELDS[1:]:
        v = out.get(k)
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            out[k] = float(v)
    return out


def model_entry(m: dict) -> dict:
    """One model: overall metrics at the top level, breakdowns as evaluate wrote them (NaN already None)."""
    o = _metrics(m["overall"])
    entry = {k: m.get(k) for k in ("kind", "baseline", "source") if k in m}
    entry.update({k: o.get(k) for k in OVERALL_FIELDS})
    for part in ("by_family", "by_bin", "by_split"):
        groups = (m.get(part) or {}).items()
        entry[part] = {key: _metrics(group) for key, group in groups if isinstance(group, dict)}
    return entry


def build_results(inputs: ReportInputs, with_published: bool) -> dict:
    out = {
        "run": inputs.run,
        "families": dict(inputs.families),
        "bins": list(inputs.bins),
        "models": {name: model_entry(m) for name, m in inputs.models.items()},
    }
    if with_published:
        out["published"] = published.as_results()
    return out
