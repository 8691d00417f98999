"""The paper's Table 1 as published.py holds it, checked against the paper's own text."""

from __future__ import annotations

import re

import pytest
from support.paths import REPO

from pipeline.report import published

PAPER = REPO.parent / "shared" / "papers" / "004_1c0a9f8531c082e0.txt"


def _paper_table1() -> dict[str, list[float]]:
    """Rows of Table 1 as printed in the paper's text (underline markup dropped)."""
    if not PAPER.exists():
        pytest.skip(f"paper text not found at {PAPER}")
    text = PAPER.read_text(encoding="utf-8")
    start = text.index("Table 1: Planning success rate")
    end = text.index("RQ1 Effect of Plan2Evolve", start)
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
