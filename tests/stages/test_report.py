"""The report stage through the runner, on the real config, with synthetic evaluate outputs."""

from __future__ import annotations

import json
import logging

import pytest
from report.synthetic import MODELS, write_evaluate, write_gen_domains, write_make_cot
from support.pipeline_run import run_stage

from pipeline.errors import ConfigError, MissingUpstreamError

OUTPUTS = {
    "report.md",
    "report.html",
    "results.json",
    "success_by_bin.png",
    "success_vs_tokens.png",
    "success_by_family.png",
    "manifest.json",
    "rejected.jsonl",
}


def test_report_stage_writes_every_output(tmp_path, caplog):
    write_evaluate(tmp_path)
    write_gen_domains(tmp_path)
    write_make_cot(tmp_path)
    with caplog.at_level(logging.INFO, logger="pipeline.report"):
        manifest = run_stage(tmp_path, "stage=report", "run=demo")
    folder = tmp_path / "demo" / "report"
    assert {p.name for p in folder.iterdir()} == OUTPUTS  # no temporary files left behind
    assert manifest["summary"]["report"] == str(folder / "report.md")
    assert manifest["summary"]["counts"] == {"models": 3, "families": 4, "files": 6}
    assert set(manifest["outputs"]) == {"report", "results", "html", "plot_by_bin", "plot_vs_tokens", "plot_by_family"}
    assert manifest["upstream"].keys() == {"evaluate", "gen_domains", "make_cot"}  # the optional ones that ran
    assert str(folder / "report.md") in caplog.text  # the report path is logged at the end
    results = json.loads((folder / "results.json").read_text())
    assert results["run"] == "demo" and list(results["models"]) == list(MODELS)
    for entry in results["models"].values():  # what the quickstart checks
        assert isinstance(entry["success_rate"], float) and isinstance(entry["progress_score"], float)
    assert "published" in results
    text = (folder / "report.md").read_text()
    for png in ("success_by_bin.png", "success_vs_tokens.png", "success_by_family.png"):
        assert f"]({png})" in text  # relative paths, so the folder can be moved
    assert "| bw_classic | learn | ok | 0.90 |" in text


def test_missing_evaluate_names_the_stage(tmp_path):
    with pytest.raises(MissingUpstreamError) as err:
        run_stage(tmp_path, "stage=report", "run=demo")
    assert err.value.upstream == "evaluate" and "stage=evaluate run=demo" in str(err.value)


def test_unfinished_evaluate_counts_as_missing(tmp_path):
    write_evaluate(tmp_path, manifest=False)
    with pytest.raises(MissingUpstreamError, match="evaluate"):
        run_stage(tmp_path, "stage=report", "run=demo")


def test_config_problems_are_all_listed(tmp_path):
    write_evaluate(tmp_path)
    with pytest.raises(ConfigError) as err:
        run_stage(tmp_path, "stage=report", "run=demo", "report.digits=9", "report.published=maybe", "report.dpi=0")
    problems = " ".join(err.value.problems)
    assert "report.digits=9" in problems and "report.published='maybe'" in problems and "report.dpi=0" in problems


def test_config_switches(tmp_path):
    write_evaluate(tmp_path)
    run_stage(tmp_path, "stage=report", "run=demo")  # a first run with pictures; the rerun must drop them
    run_stage(
        tmp_path,
        "stage=report",
        "run=demo",
        "report.published=false",
        "report.plots=false",
        "report.html=false",
        "report.title=My run",
    )
    folder = tmp_path / "demo" / "report"
    assert {p.name for p in folder.iterdir()} == {"report.md", "results.json", "manifest.json", "rejected.jsonl"}
    text = (folder / "report.md").read_text()
    assert text.startswith("# My run\n") and "[paper]" not in text
    assert "published" not in json.loads((folder / "results.json").read_text())
