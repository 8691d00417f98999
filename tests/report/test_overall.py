"""The overall columns as report.overall / report.overall_exclude ask: counted again from results.jsonl here."""

from __future__ import annotations

import json

import pytest

from pipeline.errors import ConfigError
from report import md
from report.helpers import make_report
from report.synthetic import MODELS

FAST = {"plots": False, "html": False}


def _records(folder) -> list[dict]:
    return [json.loads(x) for x in (folder.parent / "evaluate" / "results.jsonl").read_text().splitlines()]


def test_default_pools_every_problem(tmp_path):
    folder = make_report(tmp_path, **FAST)
    text = (folder / "report.md").read_text()
    assert "pooled over problems" in text and "every family counts" in text
    results = json.loads((folder / "results.json").read_text())
    assert results["overall"]["how"] == "pooled" and results["overall"]["exclude"] == []
    assert "overall_all" not in results["models"]["sft"]  # evaluate's overall, unchanged


def test_the_papers_reading_leaves_bw_classic_out(tmp_path):
    folder = make_report(tmp_path, overall_exclude="[bw_classic]", **FAST)
    text = (folder / "report.md").read_text()
    recs = [r for r in _records(folder) if r["family"] != "bw_classic"]
    for model in MODELS:
        mine = [r for r in recs if r["model"] == model]
        row = md.row(text, "Overall", model)
        assert row["n"] == str(len(mine))  # 16 problems, 5 of them bw_classic
        assert row["success rate"] == f"{sum(r['success'] for r in mine) / len(mine):.2f}"
        assert row["progress score"] == f"{sum(r['progress_score'] for r in mine) / len(mine):.2f}"
        t1 = md.row(text, "Success per task family (shaped like the paper's Table 1)", model)
        assert t1["success rate (overall)"] == row["success rate"]
        assert t1["BW Classic (seen)"] != "–"  # the family keeps its column; only the overall leaves it out
    assert "left out: bw_classic" in text
    results = json.loads((folder / "results.json").read_text())
    sft = results["models"]["sft"]
    assert sft["n"] == 11 and sft["overall_all"]["n"] == 16  # evaluate's overall kept beside
    assert sft["success_rate"] == pytest.approx(sum(r["success"] for r in recs if r["model"] == "sft") / 11)
    # the paired tests pair the problems the overall pools: 11, of which sft solves the even-indexed
    against = md.row(text, "Against base, problem by problem", "sft")
    assert against["problems"] == "11" and against["wins"] == str(
        sum(r["success"] for r in recs if r["model"] == "sft")
    )


def test_family_mean_counts_every_family_once(tmp_path):
    folder = make_report(tmp_path, overall="family_mean", **FAST)
    recs = [r for r in _records(folder) if r["model"] == "sft"]
    fams = sorted({r["family"] for r in recs})
    rates = [sum(r["success"] for r in recs if r["family"] == f) / sum(r["family"] == f for r in recs) for f in fams]
    results = json.loads((folder / "results.json").read_text())
    assert results["models"]["sft"]["success_rate"] == pytest.approx(sum(rates) / len(rates), abs=1e-4)
    text = (folder / "report.md").read_text()
    assert "every family counts once" in text
    assert md.row(text, "Overall", "sft")["95% CI"] == "–"  # a mean of family rates is no share: no interval


def test_an_excluded_family_the_run_lacks_is_said(tmp_path):
    text = (make_report(tmp_path, overall_exclude="[bw_align]", **FAST) / "report.md").read_text()
    assert "names families this run did not evaluate: bw_align" in text


def test_an_unknown_reading_is_a_config_error(tmp_path):
    with pytest.raises(ConfigError, match="report.overall"):
        make_report(tmp_path, overall="median")
