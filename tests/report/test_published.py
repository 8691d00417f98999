"""The paper's Table 1 as published.py holds it, checked against the paper's own text."""

from __future__ import annotations

import re

import pytest
from support.paths import REPO

from pipeline.report import published

PAPER = REPO.parent / "shared" / "papers" / "004_1c0a9f8531c082e0.txt"


def _paper_table1() -> dict[str, list[float]]:
    """Rows of Table 1 as printed in the paper's text (underline markup dropped)."""
    return _paper_table("Table 1: Planning success rate", "RQ1 Effect of Plan2Evolve")


def _paper_table(start_text: str, end_text: str) -> dict[str, list[float]]:
    """Rows of a table as printed in the paper's text, between two phrases (underline markup dropped)."""
    if not PAPER.exists():
        pytest.skip(f"paper text not found at {PAPER}")
    text = PAPER.read_text(encoding="utf-8")
    start = text.index(start_text)
    end = text.index(end_text, start)
    rows = {}
    for line in text[start:end].splitlines():
        cells = [re.sub(r"</?u>", "", c).strip() for c in line.split("\t")]
        if len(cells) == 9 and re.fullmatch(r"[0-9.]+", cells[1]):
            rows[cells[0]] = [float(c) for c in cells[1:]]
    return rows


def test_every_published_row_matches_the_paper_text():
    paper = _paper_table1()
    ours = published.table1()
    assert list(ours) == list(paper)  # same models, same order
    for model, values in paper.items():
        row = ours[model]
        assert [row["by_family"][f] for f in published.FAMILIES.values()] == values[:6], model
        assert [row["success_rate"], row["progress_score"]] == values[6:], model


def test_a_few_cells_by_hand():
    t = published.table1()
    assert t["P2E-8B (ours)"]["by_family"]["bw_classic"] == 0.71
    assert t["Qwen3-4B"]["by_family"]["machine_parts_assembly"] == 0.34
    assert t["GPT-4o"]["progress_score"] == 0.55
    assert t["Gemma3-4B"]["success_rate"] == 0.01


def test_paper_columns_map_to_our_family_folders():
    for family in published.FAMILIES.values():
        assert (REPO / "domains" / family / "domain.pddl").exists(), family
        split = (REPO / "domains" / family / "family.yaml").read_text()
        assert f"split: {published.SPLITS[family]}" in split, family


def test_paper_rows_are_labelled_as_the_papers():
    assert published.display_label("P2E-8B (ours)") == "P2E-8B [paper]"
    block = published.as_results()
    assert "not measured here" in block["note"] and block["models"]["Qwen3-8B"]["success_rate"] == 0.35


# Where each table lies in the paper's text: (its caption's start, the text after it).
BOUNDS = {
    "Table 2": ("Table 2: Planning success rate", "Table 3:"),
    "Table 3": ("Table 3: Planning success rate", "8 ABLATION STUDY"),
    "Table 4": ("Table 4: Planning success rate", "performance across all metrics"),
}


@pytest.mark.parametrize("name", list(BOUNDS))
def test_tables_2_to_4_match_the_paper_text(name):
    paper = _paper_table(*BOUNDS[name])
    ours = published.table(name)
    assert list(ours) == list(paper) and len(ours) >= 4  # same models, as printed, same order
    for model, values in paper.items():
        row = ours[model]
        assert [row["by_family"][f] for f in published.FAMILIES.values()] + [
            row["success_rate"],
            row["progress_score"],
        ] == values, model


def test_a_few_cells_of_tables_2_to_4_by_hand():
    assert published.table("Table 2")["Qwen3-4B (Majority Vote)"]["success_rate"] == 0.32
    assert published.table("Table 2")["P2E-4B (Ours)"]["progress_score"] == 0.75  # Table 1 prints 0.67
    assert published.table("Table 3")["Distill-8B(30B)"]["by_family"]["reorganize_room"] == 0.19
    assert published.table("Table 3")["P2ETS-4B(30B) (ours)"]["by_family"]["bw_align"] == 0.81
    assert published.table("Table 4")["P2E-4B-SFT-CPO (ours)"]["progress_score"] == 0.84
    assert published.table("Table 4")["Qwen3-4B (Baseline)"]["by_family"]["bw_hard"] == 0.24
    assert published.table("Table 1") == published.table1()


def test_every_published_table_is_in_results_json_and_labelled():
    block = published.as_results()
    assert list(block["tables"]) == ["Table 1", "Table 2", "Table 3", "Table 4"]
    assert block["tables"]["Table 3"]["models"]["Distill-4B(30B)"]["progress_score"] == 0.54
    assert published.display_label("P2E-4B (Ours)") == "P2E-4B [paper]"  # the capital "Ours" of Table 2 too


def _paper_b4_table(start_text: str, end_text: str) -> dict[str, list[float]]:
    """Rows of a B.4 table (Tables 5, 6: six families then the overall, 8 cells a row)."""
    if not PAPER.exists():
        pytest.skip(f"paper text not found at {PAPER}")
    text = PAPER.read_text(encoding="utf-8")
    start = text.index(start_text)
    part = text[start : text.index(end_text, start)]
    return {
        cells[0]: [float(c) for c in cells[1:]]
        for cells in (line.split("\t") for line in part.splitlines())
        if len(cells) == 8 and re.fullmatch(r"[0-9.]+", cells[1])
    }


def test_the_disagreements_the_report_names_are_in_the_paper_text():
    """Each published disagreement, read from both tables of the paper's own text: the note is not a guess."""
    table5 = _paper_b4_table("Table 5: Planning success rate across tasks", "Table 6:")
    table6 = _paper_b4_table("Table 6: Planning progress score across tasks", "Table 7")
    prepare = list(published.FAMILIES).index("Prepare Experiment")
    assert _paper_table1()["Gemma3-4B"][prepare] == 0.01 and table5["Gemma-3-4b"][prepare] == 0.00
    assert published.table("Table 4")["P2E-4B-SFT-CPO (ours)"]["progress_score"] == 0.84
    assert table6["P2E-4B-SFT-CPO"][-1] == 0.76
    p2e4 = [published.table(t)["P2E-4B (ours)" if t == "Table 1" else "P2E-4B (Ours)"] for t in ("Table 1", "Table 2")]
    assert [p["progress_score"] for p in p2e4] == [0.67, 0.75]
    assert "0.00 in Table 5" in published.disagreements("Table 1")
    assert published.disagreements("Table 3") == ""  # a table that agrees gets no sentence
