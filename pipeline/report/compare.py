"""The runs-compared section: CoT quality by aligner (the paper's Figure 3) and CoTs kept vs filtered.

One row per trained model of each run (this one first): who wrote its
alignment CoTs, whether the mechanical checks filtered them (``cot.checks``),
how many passed, and the overall success and progress score it reached.
"""

from __future__ import annotations

from pipeline.report import runs
from pipeline.report.document import MISSING, Block, Row, Table, Text, fmt
from pipeline.report.runs import Run
from pipeline.report.stats import group_interval


def _failed(c: dict | None) -> str:
    failed = (c or {}).get("failed")
    if isinstance(failed, dict) and failed:
        return ", ".join(f"{k}: {v}" for k, v in failed.items())
    return MISSING if c is None else "0"


def _sft_records(run: Run):
    counts = (run.stats or {}).get("counts") or {}
    sft = counts.get("sft") if isinstance(counts, dict) else None
    return sft.get("train") if isinstance(sft, dict) else None


def table(all_runs: list[Run], digits: int, pooled: bool = True) -> Table:
    """``pooled``: the overall figures are shares of their problems (report.overall=pooled): they have an interval."""
    header = [
        "run",
        "model",
        "CoT style",
        "aligner",
        "cot.checks",
        "SFT records (train)",
        "CoTs passing checks",
        "failed checks",
        "success rate",
        "95% CI",
        "progress score",
    ]
    rows = []
    for run in all_runs:
        c = runs.checks(run)
        if c is not None and runs.checked_total(c) == 0:  # nothing judged (template or symbolic CoTs)
            c = None
        passed = c.get("passed") if c else None
        share = runs.pass_share(run)
        passing = (
            MISSING if passed is None else (f"{passed} ({fmt(share, digits)})" if share is not None else str(passed))
        )
        setting = runs.checks_setting(run)
        for name, m in runs.trained_rows(run).items():
            o = m["overall"]
            rows.append(
                Row(
                    [
                        run.name + (" (this run)" if run.current else ""),
                        name,
                        runs.style(run) or MISSING,
                        runs.aligner(run),
                        MISSING if setting is None else str(setting).lower(),
                        fmt(_sft_records(run), 0),
                        passing,
                        _failed(c),
                        fmt(o.get("success_rate"), digits),
                        group_interval(o, digits) if pooled else MISSING,
                        fmt(o.get("progress_score"), digits),
                    ]
                )
            )
    note = (
        "Per run, its trained models (every row where it has none). CoTs passing checks: make_cot's mechanical "
        "checks of LLM CoTs (actions in order, no false claims, the stated plan equals the ground truth), "
        "counted whether or not cot.checks filtered them; one CoT may fail several checks. 95% CI: the overall "
        "success rate's 95% Wilson score interval (each run's own problems: runs on other problems are not paired)."
    )
    return Table(header, rows, note=note)


def kept_vs_filtered(all_runs: list[Run], digits: int) -> Text | None:
    """When runs differ in cot.checks (paper keeps every CoT, paper_verified filters), say what it changed."""
    settings = {str(runs.checks_setting(r)).lower() for r in all_runs if runs.checks_setting(r) is not None}
    if len(settings) < 2:
        return None
    parts = []
    for run in all_runs:
        setting = runs.checks_setting(run)
        if setting is None:
            continue
        scores = "; ".join(
            f"{name} success {fmt(m['overall'].get('success_rate'), digits)}, progress "
            f"{fmt(m['overall'].get('progress_score'), digits)}"
            for name, m in runs.trained_rows(run).items()
        )
        parts.append(
            f"{run.name} (cot.checks={str(setting).lower()}, {fmt(_sft_records(run), 0)} SFT records): {scores}"
        )
    return Text(
        "CoTs kept vs filtered: the runs differ in cot.checks, i.e. whether CoTs failing the mechanical "
        "checks were dropped before training. " + " | ".join(parts) + "."
    )


def blocks(all_runs: list[Run], digits: int, pooled: bool = True) -> list[Block]:
    out: list[Block] = [table(all_runs, digits, pooled)]
    text = kept_vs_filtered(all_runs, digits)
    if text is not None:
        out.append(text)
    return out
