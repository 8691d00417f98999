"""results.json: the report's numbers in machine-readable form (for scripts and the quickstart's check)."""

from __future__ import annotations

from pipeline.report import drops, provenance, published, runs
from pipeline.report.inputs import ReportInputs

OVERALL_FIELDS = (
    "n",
    "success_rate",
    "progress_score",
    "goal_fraction",
    "valid_rate",
    "mean_tokens",
    "goal_progress_score",
)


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
    entry["by_task_type"] = {
        fam: {t: _metrics(g) for t, g in types.items() if isinstance(g, dict)}
        for fam, types in (m.get("by_task_type") or {}).items()
        if isinstance(types, dict)
    }
    if isinstance(m.get("overall_all"), dict):  # evaluate's overall over every problem, when the report re-pooled
        entry["overall_all"] = _metrics(m["overall_all"])
    for k in ("extract", "scored_against"):
        if k in m:
            entry[k] = m[k]
    return entry


def _compared(run: runs.Run) -> dict:
    return {
        "folder": run.folder,
        "style": runs.style(run),
        "aligner": runs.aligner(run),
        "cot_checks": runs.checks_setting(run),
        "checks": runs.checks(run),
        "pass_share": runs.pass_share(run),
        "models": {name: model_entry(m) for name, m in run.models.items()},
    }


def build_results(inputs: ReportInputs, with_published: bool) -> dict:
    out = {
        "run": inputs.run,
        "families": dict(inputs.families),
        "bins": list(inputs.bins),
        "models": {name: model_entry(m) for name, m in inputs.models.items()},
        "overall": dict(inputs.overall),  # how the overall figures aggregate (report.overall, overall_exclude)
        "extract": provenance.extractor(inputs.eval_config, inputs.models),  # eval.extract; None: not recorded
        "target_scores": provenance.has_target_scores(inputs.models),  # eqs. 9-10 against the full target state
        "training_drops": {
            stage: {"total": drops.total_dropped(m), "per_bin": drops.dropped(m)}
            for stage, m in inputs.training.items()
        },
    }
    if inputs.compared:
        out["compared"] = {r.name: _compared(r) for r in inputs.compared}
    if with_published:
        out["published"] = published.as_results()
    return out
