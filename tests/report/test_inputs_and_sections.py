"""Reading evaluate's summary strictly, the optional inputs only when their stage finished; the sections they feed."""

from __future__ import annotations

import json
import math

import pytest
from support.pipeline_run import run_stage

from pipeline.errors import InputFileError
from pipeline.records import DomainResult
from pipeline.report.document import GroupLabel, Row, Table, fmt, table_markdown
from pipeline.report.inputs import from_summary, order_families
from pipeline.report.results import build_results
from pipeline.report.tables import dataset_blocks, overall_table
from report import md
from report.helpers import make_report
from report.synthetic import write_evaluate, write_gen_domains, write_make_cot


def test_fmt():
    assert fmt(0.125, 2) == "0.12" and fmt(1, 2) == "1.00" and fmt(0.0, 2) == "0.00" and fmt(12, 0) == "12"
    assert fmt(None, 2) == fmt(math.nan, 2) == fmt(math.inf, 2) == "–"


def test_markdown_table_escapes_and_labels_groups():
    t = Table(["model", "x"], [Row(["a|b", "1"]), GroupLabel("published")], groups=[("", 1), ("seen", 1)])
    text = table_markdown(t)
    assert text.splitlines()[0] == "| model | x (seen) |"
    assert "| a\\|b | 1 |" in text and "| *published* |  |" in text


def test_family_order_seen_then_unseen_paper_order_first():
    fams = {
        "zoo": "unseen",
        "reorganize_room": "unseen",
        "bw_hard": "seen",
        "mine": "seen",
        "bw_classic": "seen",
        "odd": "?",
    }
    assert list(order_families(fams)) == ["bw_classic", "bw_hard", "mine", "reorganize_room", "zoo", "odd"]


def test_malformed_summary_names_the_file(tmp_path):
    folder = write_evaluate(tmp_path)
    (folder / "summary.json").write_text('{"models": {"sft": ')
    with pytest.raises(InputFileError, match=r"summary\.json:1: not valid JSON"):
        run_stage(tmp_path, "stage=report", "run=demo")
    (folder / "summary.json").unlink()
    with pytest.raises(InputFileError, match="summary.json: missing"):
        run_stage(tmp_path, "stage=report", "run=demo")
    with pytest.raises(InputFileError, match="model 'sft' has no \"overall\""):
        from_summary({"models": {"sft": {"kind": "stage"}}}, "summary.json", "demo")
    with pytest.raises(InputFileError, match=r'summary.json: expected a "models" object'):
        from_summary({"families": {}}, "summary.json", "demo")


def test_optional_inputs_absent(tmp_path):
    folder = make_report(tmp_path)
    text = (folder / "report.md").read_text()
    assert "gen_domains has not run for this run" in text
    assert "make_cot has not run for this run" in text


def test_optional_inputs_present(tmp_path):
    write_gen_domains(tmp_path)
    write_make_cot(tmp_path)
    folder = make_report(tmp_path)
    text = (folder / "report.md").read_text()
    quality = md.tables(text)["Domain quality (gen_domains)"]
    assert quality == [
        {
            "family": "bw_classic",
            "source": "learn",
            "status": "ok",
            "soundness": "0.90",
            "completeness": "0.88",
            "problems": "100",
        }
    ]
    t = md.tables(text)
    assert t["Datasets"] == [
        {"dataset": "sft", "train": "120", "eval": "12"},
        {"dataset": "preference", "train": "40", "eval": "4"},
    ]
    assert {"family": "bw_hard", "records": "62"} in t["Records per family"]
    assert "Records per plan-length bin" not in t  # by_bin absent from these stats: left out, no crash
    assert {"statistic": "tokenizer", "value": "tiny"} in t["Tokens per training record (whole chat)"]


def test_make_cot_stats_without_manifest_are_ignored(tmp_path):
    write_make_cot(tmp_path)
    (tmp_path / "demo" / "make_cot" / "manifest.json").unlink()  # an unfinished stage
    assert "make_cot has not run for this run" in (make_report(tmp_path) / "report.md").read_text()


def test_partial_or_odd_stats_are_tolerated():
    blocks = dataset_blocks({"counts": {"sft": {"train": 3}, "preference": None}, "tokens": {}}, 2)
    text = table_markdown(next(b for b in blocks if isinstance(b, Table)))
    assert "| sft | 3 |" in text and "| preference | – |" in text
    assert "holds no statistics" in dataset_blocks({"unknown": 1}, 2)[0].text


def test_quality_message_when_gen_domains_measured_none(tmp_path):
    write_gen_domains(tmp_path, results=[DomainResult("bw_classic", "reference", "ok")])
    text = (make_report(tmp_path) / "report.md").read_text()
    assert "gen_domains ran with source=reference and measured no domain quality" in text


def test_integer_rates_read_as_rates(tmp_path):
    """An aggregate of bools can arrive as int 1 or 0: still a rate (1.00, float in results.json)."""
    folder = write_evaluate(tmp_path)
    summary = json.loads((folder / "summary.json").read_text().replace("NaN", "null"))
    summary["models"]["planner"]["overall"]["success_rate"] = 1
    inputs = from_summary(summary, str(folder / "summary.json"), "demo")
    row = next(r for r in overall_table(inputs, 2).rows if r.cells[0] == "planner")
    assert row.cells[4] == "1.00" and row.cells[3] == "16"
    value = build_results(inputs, False)["models"]["planner"]["success_rate"]
    assert value == 1.0 and isinstance(value, float)


def test_training_metrics_are_shown_when_a_training_stage_finished(tmp_path):
    stage = tmp_path / "demo" / "sft"
    stage.mkdir(parents=True)
    (stage / "metrics.json").write_text(
        json.dumps(
            {
                "method": "full",
                "init": "tiny",
                "steps": 156,
                "train_loss_first": 6.8385,
                "train_loss_last": 1.4214,
                "eval_loss": 1.4624,
                "tokens_per_second": 8950.1,
                "rows": {"train": 52, "eval": 5, "dropped_too_long": {"train": 2, "eval": 0}},
            }
        )
    )
    (tmp_path / "demo" / "dpo").mkdir()
    (tmp_path / "demo" / "dpo" / "metrics.json").write_text("{}")  # no manifest: an unfinished stage, left out
    assert "No training stage" in (make_report(tmp_path) / "report.md").read_text()
    (stage / "manifest.json").write_text("{}")
    rows = md.tables((make_report(tmp_path) / "report.md").read_text())["Training (sft, dpo, cpo, grpo)"]
    assert rows == [
        {
            "stage": "sft",
            "method": "full",
            "starts from": "tiny",
            "rows trained": "52",
            "dropped too long": "2",
            "steps": "156",
            "train loss first": "6.84",
            "train loss last": "1.42",
            "eval loss": "1.46",
            "tokens/s": "8950",
        }
    ]


def test_the_checks_of_llm_answers_are_shown_and_template_zeros_are_not():
    checks = {
        "mode": "record",
        "style": "llm",
        "judged": 120,
        "passed": 31,
        "kept": 120,
        "failed": {"actions_in_order": 70, "no_false_claims": 52},
    }
    text = "\n".join(table_markdown(b) for b in dataset_blocks({"checks": checks}, 2) if isinstance(b, Table))
    assert "| judged | 120 |" in text and "| passed | 31 |" in text and "| failed: actions_in_order | 70 |" in text
    zeros = {"mode": "filter", "style": "template", "judged": 0, "passed": 0, "kept": 0, "failed": {}}
    assert "holds no statistics" in dataset_blocks({"checks": zeros}, 2)[0].text
