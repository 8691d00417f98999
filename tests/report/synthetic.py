"""Synthetic outputs for the report tests: evaluate's results.jsonl, summary.json and manifest.json,
gen_domains' domain results and make_cot's stats, each with the manifest that marks its stage finished.

The outcomes follow simple rules (below) so a test can count the expected
rates by hand; ``summary.json`` is aggregated from the records here the way
evaluate does it (means over records), independently of the report code.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from pipeline.records import DomainResult

FAMILIES = {"bw_classic": "seen", "bw_hard": "seen", "prepare_experiment": "unseen", "toy_unseen": "unseen"}
BINS = ["0-10", "10-20", "20-30", "30+"]
# Problems per (family, bin). No family has problems in 20-30 (an empty bin); bw_classic has none in 30+.
LAYOUT = {
    "bw_classic": {"0-10": 3, "10-20": 2},
    "bw_hard": {"0-10": 1, "10-20": 2, "30+": 3},
    "prepare_experiment": {"0-10": 2, "30+": 1},
    "toy_unseen": {"10-20": 2},
}
MODELS = {  # name -> (kind, baseline)
    "sft": ("stage", "plain"),
    "base": ("path", "plain"),
    "planner": ("planner", "planner"),
}
METRICS = ("success_rate", "progress_score", "goal_fraction", "valid_rate", "mean_tokens")
TASK_TYPES = {"bw_hard": ["stack", "unstack", "reorder"]}  # the others: one type each ("t"); cycled by index


def problems() -> list[dict]:
    out = []
    for fam, bins in LAYOUT.items():
        for b, n in bins.items():
            for i in range(n):
                out.append(
                    {
                        "problem_id": f"{fam}-{b}-{i}",
                        "family": fam,
                        "family_split": FAMILIES[fam],
                        "length_bin": b,
                        "index": len(out),
                    }
                )
    return out


def outcome(model: str, p: dict) -> dict:
    """sft solves even-indexed problems, base none (progress 0.25 on odd ones), the planner all of them."""
    i = p["index"]
    if model == "planner":
        success, progress, tokens = True, 1.0, 0
    elif model == "sft":
        success, progress, tokens = i % 2 == 0, 1.0 if i % 2 == 0 else 0.5, 100 + 10 * i
    else:
        success, progress, tokens = False, 0.25 if i % 2 else 0.0, 400 + i
    valid = success or i % 3 == 0
    return {
        "valid": valid,
        "goal_reached": success,
        "success": success,
        "goal_fraction": progress,
        "progress_score": progress,
        "tokens": tokens,
    }


def task_type(p: dict) -> str:
    types = TASK_TYPES.get(p["family"], ["t"])
    return types[p["index"] % len(types)]


def records(models: dict = MODELS, new_fields: bool = False) -> list[dict]:
    """``new_fields``: as evaluate writes them since issue 12 (task type, goal progress score, reader, reference);
    without, as results written before (none of them)."""
    out = []
    for name, (kind, baseline) in models.items():
        for p in problems():
            o = outcome(name if name in MODELS else "base", p)
            r = {
                "model": name,
                "model_kind": kind,
                "baseline": baseline,
                "problem_id": p["problem_id"],
                "family": p["family"],
                "family_split": p["family_split"],
                "length_bin": p["length_bin"],
                "optimal_length": None,
                "sample": 0,
                "output": "<FINAL></FINAL>",
                "plan": [],
                "first_invalid_step": None,
                "reason": None,
                "prompt_tokens": 50,
                **o,
            }
            if new_fields:
                r.update(
                    {
                        "task_type": task_type(p),
                        "goal_progress_score": o["progress_score"] / 2,
                        "scored_against": "target",
                        "metrics": {"extract": "strict"},
                    }
                )
            out.append(r)
    return out


def aggregate(recs: list[dict]) -> dict:
    n = len(recs)
    if n == 0:
        return {"n": 0, **{k: math.nan for k in METRICS}}  # evaluate may leave NaN for an empty group
    extra = (
        {"goal_progress_score": sum(r["goal_progress_score"] for r in recs) / n}
        if all("goal_progress_score" in r for r in recs)
        else {}
    )
    return {
        **extra,
        "n": n,
        "success_rate": sum(r["success"] for r in recs) / n,
        "progress_score": sum(r["progress_score"] for r in recs) / n,
        "goal_fraction": sum(r["goal_fraction"] for r in recs) / n,
        "valid_rate": sum(r["valid"] for r in recs) / n,
        "mean_tokens": sum(r["tokens"] for r in recs) / n,
    }


def summary(recs: list[dict], models: dict = MODELS, nan_group: bool = True) -> dict:
    out = {"families": dict(FAMILIES), "bins": list(BINS), "models": {}}
    for name, (kind, baseline) in models.items():
        mine = [r for r in recs if r["model"] == name]
        m = {
            "kind": kind,
            "baseline": baseline,
            "source": f"outputs/demo/{name}",
            "overall": aggregate(mine),
            "by_family": {f: aggregate([r for r in mine if r["family"] == f]) for f in FAMILIES},
            "by_bin": {
                b: aggregate([r for r in mine if r["length_bin"] == b])
                for b in BINS
                if nan_group or any(r["length_bin"] == b for r in mine)
            },
            "by_split": {s: aggregate([r for r in mine if r["family_split"] == s]) for s in ("seen", "unseen")},
        }
        typed = [r for r in mine if r.get("task_type")]
        if typed:
            m["by_task_type"] = {
                f: {
                    t: aggregate([r for r in typed if r["family"] == f and r["task_type"] == t])
                    for t in dict.fromkeys(r["task_type"] for r in typed if r["family"] == f)
                }
                for f in FAMILIES
            }
            m["extract"] = {"strict": len(mine)}
            m["scored_against"] = {"target": len(mine)}
        out["models"][name] = m
    return out


def write_evaluate(
    outputs: Path,
    run: str = "demo",
    models: dict = MODELS,
    manifest: bool = True,
    new_fields: bool = False,
    config: dict | None = None,
) -> Path:
    """Write <outputs>/<run>/evaluate/{results.jsonl,summary.json,manifest.json}; returns the evaluate folder.

    ``config``: the manifest's ``config`` (evaluate's, e.g. ``{"eval": {"extract": "strict"}}``)."""
    folder = outputs / run / "evaluate"
    folder.mkdir(parents=True, exist_ok=True)
    recs = records(models, new_fields)
    (folder / "results.jsonl").write_text("".join(json.dumps(r) + "\n" for r in recs))
    # json.dumps writes NaN as the bare token NaN, as Python's json module would for evaluate's empty groups.
    (folder / "summary.json").write_text(json.dumps(summary(recs, models), indent=2))
    if manifest:
        m = {"stage": "evaluate", "run": run, "status": "complete", "config_hash": f"hash-{run}"}
        if config is not None:
            m["config"] = config
        (folder / "manifest.json").write_text(json.dumps(m))
    return folder


QUALITY = [
    DomainResult(
        "bw_classic",
        "learn",
        "ok",
        learned={"demos": 30},
        quality={"soundness": 0.9, "completeness": 0.875, "problems": 100},
    ),
    DomainResult("toy_unseen", "learn", "ok"),  # no quality measured
]


def write_gen_domains(outputs: Path, run: str = "demo", results: list[DomainResult] = QUALITY) -> None:
    """gen_domains' ``domains`` output (DomainResult records) and its manifest."""
    folder = outputs / run / "gen_domains"
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "domains.jsonl").write_text("".join(json.dumps(r.to_json()) + "\n" for r in results))
    (folder / "manifest.json").write_text(json.dumps({"stage": "gen_domains"}))


def write_make_cot(outputs: Path, run: str = "demo", stats: dict | None = None, config: dict | None = None) -> None:
    """make_cot's stats.json and manifest (``config``: the manifest's, e.g. ``{"cot": {"style": "llm"}}``)."""
    folder = outputs / run / "make_cot"
    folder.mkdir(parents=True, exist_ok=True)
    stats = (
        stats
        if stats is not None
        else {
            "counts": {"sft": {"train": 120, "eval": 12}, "preference": {"train": 40, "eval": 4}},
            "by_family": {"bw_classic": 70, "bw_hard": 62},
            "by_style": {"template": 132},
            "tokens": {"tokenizer": "tiny", "mean": 210.5, "median": 200.0, "max": 512, "p95": 480.25},
        }
    )
    (folder / "stats.json").write_text(json.dumps(stats))
    (folder / "manifest.json").write_text(json.dumps({"stage": "make_cot", **({"config": config} if config else {})}))
