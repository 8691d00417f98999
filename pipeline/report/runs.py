"""Runs compared in one report (``report.compare_runs``): what made their chains of thought and how they scored.

The paper's Figure 3 compares models trained on alignment CoTs written by
aligners of different strength (Qwen3-30B, Qwen3-4B, none: SymbOnly), and
issue 12 adds the comparison of ``paper`` (every LLM CoT kept) with
``paper_verified`` (CoTs failing the mechanical checks dropped). Each run is
read from its own folder: evaluate's summary and manifest (required), make_cot's
manifest (its ``cot`` and ``llm`` config: the style, the checks switch, the
aligner model) and stats.json (its ``checks``, pipeline/cot/verdicts.py:
``{"mode", "judged", "passed", "kept", "failed": {check: n}}`` for LLM answers), each optional, all through
a :class:`~pipeline.outputs.RunReader` of the run's folder. The other runs are not this run's upstream: the
report does not go stale when they change (rerun it), and its manifest lists the
config hash of each compared evaluate.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from pipeline.errors import InputFileError
from pipeline.outputs import RunReader
from pipeline.report import overall
from pipeline.report.inputs import ReportInputs, clean, from_summary, manifest_config
from pipeline.stages.evaluate import Evaluate
from pipeline.stages.make_cot import MakeCot

KEY = "report.compare_runs"


@dataclass
class Run:
    name: str
    folder: str
    models: dict[str, dict]  # evaluate's summary["models"], overall as the report reads it
    families: dict[str, str]
    eval_hash: str | None = None  # evaluate's config hash (the report's manifest lists it)
    cot_config: dict = field(default_factory=dict)  # make_cot's config: {"cot": ..., "llm": ..., "model": ...}
    stats: dict | None = None  # make_cot's stats.json
    current: bool = False  # the run this report belongs to


def _read(read, key: str):
    """``read()``, its errors naming the compared run (``key``)."""
    try:
        return read()
    except InputFileError as e:
        raise InputFileError(f"{key}: {e}") from None
    except OSError as e:
        raise InputFileError(f"{key}: unreadable: {e}") from None


def folder_of(spec: str, outputs: Path) -> Path:
    """A run name under the outputs folder this run lives in, or a run folder (a path)."""
    path = Path(spec).expanduser()
    if path.is_absolute() or "/" in spec or spec.startswith("."):
        return path
    return outputs / spec


def read_run(spec: str, outputs: Path, how: str, exclude: list[str]) -> Run:
    folder = folder_of(spec, outputs)
    other = RunReader(folder)
    key = f"{KEY}: '{spec}'"
    evaluate = _read(lambda: other.manifest(Evaluate), KEY)
    if evaluate is None:
        raise InputFileError(
            f"{key}: no finished evaluate stage in {folder} (expected {other.manifest_path(Evaluate)}"
            f"; give a run name under {outputs} or a run folder)"
        )
    summary_path = other.path(Evaluate.summary)
    got = from_summary(_read(lambda: other.read(Evaluate.summary), key), str(summary_path), folder.name)
    overall.apply(got.models, how, exclude)
    run = Run(spec, str(folder), got.models, got.families, eval_hash=evaluate.get("config_hash"))
    make_cot = _read(lambda: other.manifest(MakeCot), KEY)
    if make_cot is not None:
        run.cot_config = manifest_config(make_cot, "cot", "llm", "model")
        stats = other.path(MakeCot.stats)
        run.stats = clean(_read(lambda: other.read(MakeCot.stats), key)) if stats.exists() else None
    return run


def this_run(inputs: ReportInputs) -> Run:
    return Run(
        inputs.run, "", inputs.models, inputs.families, cot_config=inputs.cot_config, stats=inputs.dataset, current=True
    )


def style(run: Run) -> str | None:
    s = (run.cot_config.get("cot") or {}).get("style")
    return None if s is None else str(s)


def aligner(run: Run) -> str:
    """Who wrote the alignment CoTs: the LLM of make_cot (style llm), the template, or nobody (SymbOnly)."""
    s = style(run)
    if s == "llm":
        model = (run.cot_config.get("llm") or {}).get("model")
        return str(model) if model else "an LLM (llm.model not recorded)"
    if s == "template":
        return "template (no LLM)"
    if s == "symbolic":
        return "no aligner: states and actions only (SymbOnly)"
    if s == "direct":  # Self-Distill / Distill-xB: the LLM's own answers, no alignment
        model = (run.cot_config.get("llm") or {}).get("model")
        return f"no alignment: direct answers of {model or 'the LLM'} (distillation)"
    return "not recorded (make_cot did not finish in this run)" if s is None else s


def checks_setting(run: Run):
    """make_cot's ``cot.checks`` as it ran (its manifest, else stats.json's ``checks.mode``; None: not recorded,
    e.g. a run from before the switch)."""
    setting = (run.cot_config.get("cot") or {}).get("checks")
    return setting if setting is not None else (checks(run) or {}).get("mode")


def checks(run: Run) -> dict | None:
    """make_cot's ``stats.json`` ``checks`` block: {"passed": n, "failed": {check: n}, ...}, or None."""
    c = (run.stats or {}).get("checks")
    return c if isinstance(c, dict) else None


def checked_total(c: dict) -> int | None:
    """How many CoTs were checked: stated by make_cot (``judged``) or, failing that, unknown.

    ``failed`` counts failures per check, and one CoT may fail several: their sum is no count of CoTs."""
    for key in ("judged", "checked", "total"):
        if isinstance(c.get(key), int):
            return c[key]
    failed = c.get("failed")
    if isinstance(failed, int) and isinstance(c.get("passed"), int):  # a plain count of failing CoTs
        return c["passed"] + failed
    return None


def pass_share(run: Run) -> float | None:
    c = checks(run)
    if not c or not isinstance(c.get("passed"), int):
        return None
    total = checked_total(c)
    return c["passed"] / total if total else None


def trained_rows(run: Run) -> dict[str, dict]:
    """The rows of a run that are a trained model (kind ``stage``); every row when it has none."""
    rows = {n: m for n, m in run.models.items() if m.get("kind") == "stage"}
    return rows or dict(run.models)
