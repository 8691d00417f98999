"""report.compare_runs: CoT quality by aligner (the paper's Figure 3) and CoTs kept vs filtered (paper vs
paper_verified), from other runs' folders."""

from __future__ import annotations

import json

import pytest
from support.pipeline_run import run_stage

from pipeline.errors import InputFileError
from pipeline.report import runs
from report import md
from report.synthetic import write_evaluate, write_make_cot

COMPARE = "Runs compared: CoT quality by aligner (the paper's Figure 3)"


def _llm_run(tmp_path, run: str, checks: str, model: str, stats_checks: dict | None, models: dict) -> None:
    write_evaluate(tmp_path, run=run, models=models)
    stats = {"counts": {"sft": {"train": 80 if checks == "filter" else 120, "eval": 8}}}
    if stats_checks is not None:
        stats["checks"] = stats_checks
    write_make_cot(
        tmp_path, run=run, stats=stats, config={"cot": {"style": "llm", "checks": checks}, "llm": {"model": model}}
    )


@pytest.fixture(scope="module")
def compared(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("compare")
    write_evaluate(tmp)  # this run (demo): template CoTs
    write_make_cot(tmp, config={"cot": {"style": "template"}, "llm": {"model": None}})
    _llm_run(
        tmp,
        "paper",
        "record",
        "Qwen3-4B-Instruct-2507",
        {
            "mode": "record",
            "style": "llm",
            "judged": 120,
            "passed": 30,
            "kept": 120,
            "failed": {"order": 70, "false_claim": 50},
        },
        {"sft": ("stage", "plain"), "planner": ("planner", "planner")},
    )
    _llm_run(tmp, "paper_verified", "filter", "Qwen3-4B-Instruct-2507", None, {"weak": ("stage", "plain")})
    _llm_run(
        tmp,
        "symbonly",
        "record",
        "x",
        {"mode": "record", "style": "symbolic", "judged": 0, "passed": 0, "kept": 0, "failed": {}},
        {"sym": ("stage", "plain")},
    )
    cot = tmp / "symbonly" / "make_cot" / "manifest.json"  # a run from before cot.checks: only stats.json says
    cot.write_text(json.dumps({"stage": "make_cot", "config": {"cot": {"style": "symbolic"}}}))
    manifest = run_stage(
        tmp,
        "stage=report",
        "run=demo",
        "report.dpi=50",
        "report.html=false",
        "report.compare_runs=[paper,paper_verified,symbonly,demo]",
    )
    folder = tmp / "demo" / "report"
    return manifest, (folder / "report.md").read_text(), json.loads((folder / "results.json").read_text()), folder


def test_one_row_per_trained_model_of_each_run(compared):
    _, text, _, _ = compared
    rows = md.tables(text)[COMPARE]
    assert [(r["run"], r["model"]) for r in rows] == [
        ("demo (this run)", "sft"),
        ("paper", "sft"),
        ("paper_verified", "weak"),
        ("symbonly", "sym"),
    ]
    demo, paper, verified, sym = rows
    assert sym["aligner"] == "no aligner: states and actions only (SymbOnly)" and sym["cot.checks"] == "record"
    assert sym["CoTs passing checks"] == "–"  # nothing judged: no share of nothing
    assert demo["aligner"] == "template (no LLM)" and demo["cot.checks"] == "–"
    assert paper["aligner"] == "Qwen3-4B-Instruct-2507" and paper["cot.checks"] == "record"
    assert paper["CoTs passing checks"] == "30 (0.25)" and paper["failed checks"] == "order: 70, false_claim: 50"
    assert paper["SFT records (train)"] == "120" and verified["SFT records (train)"] == "80"
    assert verified["CoTs passing checks"] == "–"  # stats.json without a checks block: tolerated
    assert paper["success rate"] == "0.50" and verified["success rate"] == "0.00"  # synthetic sft vs base outcomes
    assert paper["95% CI"] == "[0.28, 0.72]" and verified["95% CI"] == "[0.00, 0.19]"  # 8 and 0 of 16, Wilson


def test_kept_vs_filtered_is_said_when_cot_checks_differ(compared):
    _, text, _, _ = compared
    assert "CoTs kept vs filtered: the runs differ in cot.checks" in text
    assert "paper (cot.checks=record, 120 SFT records): sft success 0.50" in text
    assert "paper_verified (cot.checks=filter, 80 SFT records): weak success 0.00" in text


def test_figure_3_is_drawn_and_the_inputs_recorded(compared):
    manifest, text, results, folder = compared
    assert (folder / "cot_quality.png").stat().st_size > 1000 and "](cot_quality.png)" in text
    assert manifest["summary"]["compared"] == {
        "paper": "hash-paper",
        "paper_verified": "hash-paper_verified",
        "symbonly": "hash-symbonly",
    }
    assert results["compared"]["paper"]["pass_share"] == 0.25
    assert results["compared"]["paper_verified"]["cot_checks"] == "filter"


def test_no_compare_runs_no_section_and_no_figure(tmp_path):
    write_evaluate(tmp_path)
    run_stage(tmp_path, "stage=report", "run=demo", "report.dpi=50", "report.html=false")
    folder = tmp_path / "demo" / "report"
    assert COMPARE not in (folder / "report.md").read_text() and not (folder / "cot_quality.png").exists()


def test_a_run_without_evaluate_names_the_key_and_folder(tmp_path):
    write_evaluate(tmp_path)
    with pytest.raises(
        InputFileError, match=r"report.compare_runs: 'nowhere': no finished evaluate stage in .*nowhere"
    ):
        run_stage(tmp_path, "stage=report", "run=demo", "report.compare_runs=[nowhere]", "report.plots=false")


def test_checked_total_never_sums_per_check_failures():
    assert runs.checked_total({"passed": 3, "failed": {"a": 2, "b": 2}}) is None  # one CoT may fail both
    assert runs.checked_total({"passed": 3, "failed": 4}) == 7 and runs.checked_total({"judged": 9}) == 9
