"""The report sets each obfuscated twin beside its base: the gap meaningless names cost."""

from __future__ import annotations

from pipeline.report.inputs import ReportInputs
from pipeline.report.tables import twin_base, twin_gap_table


def group(rate: float, n: int = 10) -> dict:
    return {"n": n, "success_rate": rate, "progress_score": rate / 2}


def test_a_twin_and_its_base_give_a_gap_row_per_model():
    models = {
        "sft": {"overall": group(0.5), "by_family": {"bw_classic": group(0.8), "bw_classic@mystery": group(0.3)}},
        "planner": {"overall": group(1.0), "by_family": {"bw_classic": group(1.0), "bw_classic@mystery": group(1.0)}},
    }
    inputs = ReportInputs(
        run="r", families={"bw_classic": "seen", "bw_classic@mystery": "unseen"}, bins=[], models=models
    )
    table = twin_gap_table(inputs, 2)
    cells = {r.cells[0]: r.cells for r in table.rows}
    assert cells["sft"][2:6] == ["bw_classic@mystery", "0.80", "0.30", "0.50"]
    assert cells["planner"][5] == "0.00"


def test_no_table_without_a_twin_whose_base_was_evaluated():
    models = {"sft": {"overall": group(0.5), "by_family": {"bw_hard@random-2": group(0.3)}}}
    inputs = ReportInputs(run="r", families={"bw_hard@random-2": "unseen"}, bins=[], models=models)
    assert twin_gap_table(inputs, 2) is None
    assert twin_base("bw_hard@random-2") == "bw_hard" and twin_base("bw_hard") is None
