"""The report's train / held-out table, from sample_problems' per-family summary (its `holdout` counts)."""

from __future__ import annotations

import json

from pipeline.report.document import Table, Text, table_markdown
from pipeline.report.holdout import HEADER, blocks
from report import md
from report.helpers import make_report

CLEAN = {
    "rule": "renaming",
    "dedupe": "exact",
    "train": 4000,
    "eval": 200,
    "eval_in_train": 0,
    "eval_classes": 173,
    "eval_classes_in_train": 0,
    "benchmark_classes": 700,
    "in_benchmark": 0,
}
SHARED = {
    "rule": "exact",
    "dedupe": "renaming",
    "train": 90,
    "eval": 10,
    "eval_in_train": 0,
    "eval_classes": 10,
    "eval_classes_in_train": 3,
}


def _sampling(**holdouts) -> dict:
    out = {
        name: {"family_split": "seen", "problems": h["train"] + h["eval"], "holdout": h} for name, h in holdouts.items()
    }
    out["prepare_experiment"] = {
        "family_split": "unseen",
        "problems": 10,  # no train split: not in the table
        "holdout": {**CLEAN, "train": 0, "eval": 10},
    }
    return out


def _parts(sampling):
    said, table = blocks(sampling)
    assert isinstance(said, Text) and isinstance(table, Table)
    return said.text, table


def test_the_table_has_one_row_per_seen_family_with_its_counts_and_rule():
    said, table = _parts(_sampling(bw_classic=CLEAN, bw_hard=SHARED))
    assert said.startswith("No held-out (init, goal) pair was trained on. The benchmark was not checked")
    assert table.header == HEADER
    assert [r.cells for r in table.rows] == [
        ["bw_classic", "4000", "200", "0", "173", "0", "no renaming of a train problem", "0"],
        ["bw_hard", "90", "10", "0", "10", "3", "no train problem", "not checked"],
    ]
    assert "unseen families have no train split" in table.note
    text = table_markdown(table)
    assert "| bw_classic | 4000 | 200 | 0 | 173 | 0 | no renaming of a train problem | 0 |" in text
    said, _ = _parts(_sampling(bw_classic=CLEAN))
    assert said.endswith("No training problem is a renaming of a benchmark problem.")
    said, _ = _parts(_sampling(bw_classic={**CLEAN, "in_benchmark": 3}))
    assert "some are renamings of its problems" in said


def test_a_held_out_problem_in_train_anywhere_is_a_warning():
    leaked = {**SHARED, "eval_in_train": 2}
    said, _ = _parts(_sampling(bw_classic=CLEAN, bw_hard=leaked))
    assert said.startswith("WARNING: some held-out problems are also in the train split")
    assert "No held-out" not in said
    # shared renamings alone are not a leak of (init, goal) pairs: they are counted in the table, not warned of
    said, _ = _parts(_sampling(bw_hard=SHARED))
    assert said.startswith("No held-out (init, goal) pair was trained on.")


def test_no_table_without_the_counts():
    assert blocks({}) == []
    assert blocks({"bw_classic": {"family_split": "seen", "problems": 10}}) == []  # sampled before the counts
    assert blocks({"bw_classic": None}) == []
    assert blocks({"prepare_experiment": _sampling()["prepare_experiment"]}) == []  # unseen only


def test_the_report_shows_the_split_when_sample_problems_finished(tmp_path):
    stage = tmp_path / "demo" / "sample_problems"
    stage.mkdir(parents=True)
    (stage / "manifest.json").write_text(
        json.dumps(
            {"stage": "sample_problems", "status": "complete", "summary": {"families": _sampling(bw_classic=CLEAN)}}
        )
    )
    text = (make_report(tmp_path) / "report.md").read_text()
    assert "No held-out (init, goal) pair was trained on. No training problem is a renaming" in text
    rows = md.tables(text)["Train and held-out problems"]
    assert rows == [
        dict(
            zip(
                HEADER,
                ["bw_classic", "4000", "200", "0", "173", "0", "no renaming of a train problem", "0"],
                strict=False,
            )
        )
    ]
    stage.joinpath("manifest.json").unlink()  # not run: no section, no claim
    text = (make_report(tmp_path) / "report.md").read_text()
    assert "Train and held-out problems" not in text and "No held-out" not in text
