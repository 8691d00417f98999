"""Read what the report shows: evaluate's summary (required) and the optional stats of earlier stages.

The report never recomputes a metric: every number comes from evaluate's
``summary.json``, which aggregates the validator's verdicts. Optional inputs
(gen_domains' domain quality, make_cot's dataset statistics) are read only
when their stage finished (its manifest.json exists), and any missing piece
is simply left out.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from pipeline.errors import InputFileError
from pipeline.report import published

MANIFEST = "manifest.json"
SPLIT_ORDER = ("seen", "unseen")
TRAINING_STAGES = ("sft", "dpo", "cpo")


@dataclass
class ReportInputs:
    run: str
    families: dict[str, str]  # family -> split, seen first, then unseen, then any other
    bins: list[str]
    models: dict[str, dict]  # evaluate's summary["models"], numbers cleaned (NaN -> None)
    quality: dict[str, dict] = field(default_factory=dict)  # family -> gen_domains result (with "quality")
    domain_source: str | None = None  # gen_domains.source, when gen_domains ran
    dataset: dict | None = None  # make_cot's stats.json
    training: dict[str, dict] = field(default_factory=dict)  # sft/dpo/cpo -> that stage's metrics.json


def clean(value):
    """JSON-safe copy: NaN and infinities become None (JSON has no NaN; a table shows them as missing)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: clean(v) for k, v in value.items()}
    if isinstance(value, list):
        return [clean(v) for v in value]
    return value


def _read_json(path: Path, what: str) -> dict:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputFileError(f"{path}: missing; expected {what}") from None
    except json.JSONDecodeError as exc:
        raise InputFileError(f"{path}:{exc.lineno}: not valid JSON; expected {what}") from None
    if not isinstance(data, dict):
        raise InputFileError(f"{path}: expected a JSON object ({what})")
    return data


def order_families(families: dict[str, str]) -> dict[str, str]:
    """Seen families first, then unseen, then others; the paper's column order first within each."""
    paper = list(published.FAMILIES.values())

    def key(item: tuple[int, tuple[str, str]]):
        index, (name, split) = item
        split_rank = SPLIT_ORDER.index(split) if split in SPLIT_ORDER else len(SPLIT_ORDER)
        return split_rank, paper.index(name) if name in paper else len(paper), index

    return dict(pair for _, pair in sorted(enumerate(families.items()), key=key))


def _bins(summary: dict, models: dict[str, dict]) -> list[str]:
    bins = list(summary.get("bins") or [])
    for m in models.values():  # a bin only a model's breakdown names still gets a column
        bins += [b for b in (m.get("by_bin") or {}) if b not in bins]
    return bins


def read_evaluate(evaluate_dir: Path, run: str) -> ReportInputs:
    path = evaluate_dir / "summary.json"
    summary = clean(_read_json(path, 'evaluate\'s summary: {"families", "bins", "models"}'))
    models = summary.get("models")
    if not isinstance(models, dict):
        raise InputFileError(f'{path}: expected a "models" object (model name -> results)')
    for name, m in models.items():
        if not isinstance(m, dict) or not isinstance(m.get("overall"), dict):
            raise InputFileError(f"{path}: model '{name}' has no \"overall\" results object")
    families = dict(summary.get("families") or {})
    for m in models.values():  # tolerate a family that only a model's breakdown names
        for fam in m.get("by_family") or {}:
            families.setdefault(fam, "?")
    return ReportInputs(run=run, families=order_families(families), bins=_bins(summary, models), models=models)


def add_optional(inputs: ReportInputs, run_dir: Path) -> None:
    """Domain quality from gen_domains, dataset statistics from make_cot and training metrics, when those stages
    finished."""
    gen = run_dir / "gen_domains" / MANIFEST
    if gen.exists():
        summary = _read_json(gen, "gen_domains' manifest").get("summary") or {}
        inputs.domain_source = summary.get("source")
        for fam, result in (summary.get("families") or {}).items():
            if isinstance(result, dict) and isinstance(result.get("quality"), dict):
                inputs.quality[fam] = clean(result)
    stats = run_dir / "make_cot" / "stats.json"
    if (run_dir / "make_cot" / MANIFEST).exists() and stats.exists():
        inputs.dataset = clean(_read_json(stats, "make_cot's dataset statistics"))
    for stage in TRAINING_STAGES:
        metrics = run_dir / stage / "metrics.json"
        if (run_dir / stage / MANIFEST).exists() and metrics.exists():
            inputs.training[stage] = clean(_read_json(metrics, f"{stage}'s training metrics"))
