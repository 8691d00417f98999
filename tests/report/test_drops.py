"""Training rows dropped over train.max_length: loud at the top of the report, per bin, and in results.json."""

from __future__ import annotations

import json

from pipeline.report import drops
from report import md
from report.helpers import make_report

FAST = {"plots": False, "html": False}


def _sft(tmp_path, **metrics) -> None:
    stage = tmp_path / "demo" / "sft"
    stage.mkdir(parents=True)
    base = {
        "method": "full",
        "init": "tiny",
        "steps": 10,
        "max_length": 8192,
        "rows": {"train": 50, "eval": 5, "dropped_too_long": {"train": 0, "eval": 0}},
    }
    (stage / "metrics.json").write_text(json.dumps({**base, **metrics}))
    (stage / "manifest.json").write_text("{}")


def test_a_dropped_row_is_a_warning_first_and_a_table_per_bin(tmp_path):
    _sft(
        tmp_path,
        rows_per_bin={"train": {"0-10": 30, "20-30": 10, "30+": 10}, "eval": {"30+": 5}},
        dropped_over_max_length={"train": {"0-10": 0, "20-30": 3, "30+": 9}, "eval": {"30+": 5}},
    )
    folder = make_report(tmp_path, **FAST)
    text = (folder / "report.md").read_text()
    first = text.split("## ")[0]  # before the first section: the report's head
    assert "WARNING: training rows over train.max_length=8192 were dropped: sft dropped 17 rows" in first
    assert "per plan-length bin: 20-30: 3, 30+: 14" in first
    rows = md.tables(text)["Rows dropped over train.max_length"]
    assert {
        "stage": "sft",
        "split": "train",
        "plan-length bin": "30+",
        "rows": "10",
        "dropped": "9",
        "share dropped": "0.90",
    } in rows
    assert {
        "stage": "sft",
        "split": "eval",
        "plan-length bin": "30+",
        "rows": "5",
        "dropped": "5",
        "share dropped": "1.00",
    } in rows
    got = json.loads((folder / "results.json").read_text())["training_drops"]["sft"]
    assert got["total"] == 17 and got["per_bin"]["train"]["30+"] == 9


def test_nothing_dropped_no_warning_but_the_counts(tmp_path):
    _sft(tmp_path, rows_per_bin={"train": {"0-10": 30}}, dropped_over_max_length={"train": {"0-10": 0}})
    text = (make_report(tmp_path, **FAST) / "report.md").read_text()
    assert "WARNING" not in text
    assert md.tables(text)["Rows dropped over train.max_length"][0]["dropped"] == "0"


def test_older_metrics_with_only_a_total_still_warn(tmp_path):
    _sft(tmp_path, rows={"train": 50, "eval": 5, "dropped_too_long": {"train": 2, "eval": 1}})
    text = (make_report(tmp_path, **FAST) / "report.md").read_text()
    assert "sft dropped 3 rows." in text and "Rows dropped over train.max_length" not in md.tables(text)


def test_a_flat_per_bin_mapping_reads_as_train():
    assert drops.dropped({"dropped_over_max_length": {"30+": 4}}) == {"train": {"30+": 4}}
    assert drops.total_dropped({}) == 0 and drops.warning({"sft": {}}) is None
