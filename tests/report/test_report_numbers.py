"""report.md and results.json hold the validator's numbers: checked against an independent count of results.jsonl."""

from __future__ import annotations

import json
import re

import pytest
from scipy.stats import binomtest

from pipeline.report import published
from pipeline.report.tables import PUBLISHED_LABEL
from report import md
from report.helpers import make_report
from report.synthetic import BINS, FAMILIES, LAYOUT, MODELS

OVERALL = "Overall"
TABLE1 = "Success per task family (shaped like the paper's Table 1)"
BINS_H = "Success per plan-length bin"
SPLITS_H = "Seen vs unseen families"
PROGRESS_H = "Progress score per task family"
FAMILY_CI_H = "Success per task family with 95% Wilson intervals"


def _ci(s: int, n: int) -> str:
    """The 95% Wilson interval of s successes in n, from scipy directly (not through the report's code)."""
    ci = binomtest(s, n).proportion_ci(confidence_level=0.95, method="wilson")
    return f"[{ci.low:.2f}, {ci.high:.2f}]"


def _records(folder) -> list[dict]:
    return [json.loads(x) for x in (folder.parent / "evaluate" / "results.jsonl").read_text().splitlines()]


def _count(recs: list[dict], model: str, **where) -> tuple[int, int, float, int, int]:
    """(records, successes, progress sum, valid, tokens) of one model's records matching `where`, by plain counting."""
    n = s = v = t = 0
    p = 0.0
    for r in recs:
        if r["model"] != model or any(r[k] != val for k, val in where.items()):
            continue
        n += 1
        s += r["success"] is True
        v += r["valid"] is True
        p += r["progress_score"]
        t += r["tokens"]
    return n, s, p, v, t


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    folder = make_report(tmp_path_factory.mktemp("numbers"))
    return (
        folder,
        (folder / "report.md").read_text(),
        json.loads((folder / "results.json").read_text()),
        _records(folder),
    )


def test_overall_table_equals_independent_count(report):
    _, text, results, recs = report
    for model in MODELS:
        n, s, p, v, t = _count(recs, model)
        row = md.row(text, OVERALL, model)
        assert row["n"] == str(n)
        assert row["success rate"] == f"{s / n:.2f}"
        assert row["progress score"] == f"{p / n:.2f}"
        assert row["valid rate"] == f"{v / n:.2f}"
        assert row["mean tokens"] == f"{t / n:.1f}"
        entry = results["models"][model]
        assert entry["n"] == n and entry["success_rate"] == pytest.approx(s / n)
        assert entry["progress_score"] == pytest.approx(p / n) and entry["mean_tokens"] == pytest.approx(t / n)
    assert md.row(text, OVERALL, "base")["success rate"] == "0.00"  # the zero-success model is shown, not dropped
    assert md.row(text, OVERALL, "planner")["success rate"] == "1.00"


def test_table1_per_family_success_and_missing_families(report):
    _, text, results, recs = report
    for model in MODELS:
        row = md.row(text, TABLE1, model)
        for fam, split in FAMILIES.items():
            n, s, *_ = _count(recs, model, family=fam)
            label = published.DISPLAY_NAMES.get(fam, fam)
            assert row[f"{label} ({split})"] == f"{s / n:.2f}", (model, fam)
            assert results["models"][model]["by_family"][fam]["success_rate"] == pytest.approx(s / n)
        assert row["BW Align (seen)"] == "–"  # a paper family this run did not evaluate
        n, s, p, *_ = _count(recs, model)
        assert row["success rate (overall)"] == f"{s / n:.2f}" and row["progress score (overall)"] == f"{p / n:.2f}"


def test_table1_columns_seen_before_unseen(report):
    _, text, *_ = report
    header = list(md.tables(text)[TABLE1][0])
    family_cols = header[1:-2]
    splits = [c.rsplit("(", 1)[1].rstrip(")") for c in family_cols]
    assert splits == sorted(splits, key=["seen", "unseen"].index)
    assert family_cols[:3] == ["BW Classic (seen)", "BW Hard (seen)", "BW Align (seen)"]


def test_published_rows_follow_our_rows_and_are_marked(report):
    _, text, results, _ = report
    rows = md.tables(text)[TABLE1]
    models = [r["model"] for r in rows]
    marker = models.index(f"*{PUBLISHED_LABEL}*")
    assert models[:marker] == list(MODELS)
    assert models[marker + 1 :] == [published.display_label(m) for m in published.table1()]
    assert md.row(text, TABLE1, "Qwen3-8B [paper]")["BW Align (seen)"] == "0.69"
    assert "not measured here" in text
    assert results["published"]["models"]["P2E-4B (ours)"]["by_family"]["machine_parts_assembly"] == 0.49


TABLES_2_4 = "The paper's Tables 2-4 beside this run's rows"


def test_tables_2_to_4_follow_our_rows_each_under_its_label(report):
    _, text, results, recs = report
    rows = md.tables(text)[TABLES_2_4]
    models = [r["model"] for r in rows]
    assert models[: len(MODELS)] == list(MODELS)  # the measured rows first, with their measured numbers
    n, s, *_ = _count(recs, "sft", family="bw_hard")
    assert md.row(text, TABLES_2_4, "sft")["BW Hard (seen)"] == f"{s / n:.2f}"
    labels = [m for m in models if m.startswith("*paper Table")]
    assert [lab.split(":")[0] for lab in labels] == ["*paper Table 2", "*paper Table 3", "*paper Table 4"]
    assert all("published figures, not measured here" in lab for lab in labels)
    t3 = models.index(labels[1])
    assert models[t3 + 1 : t3 + 5] == [
        "P2ETS-8B(30B) [paper]",
        "P2ETS-4B(30B) [paper]",
        "Distill-8B(30B) [paper]",
        "Distill-4B(30B) [paper]",
    ]
    assert md.row(text, TABLES_2_4, "Qwen3-4B (Self-Distill) [paper]")["progress score (overall)"] == "0.62"
    assert md.row(text, TABLES_2_4, "Distill-8B(30B) [paper]")["Reorganize Room (unseen)"] == "0.19"
    assert results["published"]["tables"]["Table 4"]["models"]["P2E-4B-DPO (ours)"]["success_rate"] == 0.29


def test_bins_with_counts_and_an_empty_bin(report):
    _, text, results, recs = report
    for model in MODELS:
        row = md.row(text, BINS_H, model)
        for b in BINS:
            n, s, *_ = _count(recs, model, length_bin=b)
            assert row[b] == (f"{s / n:.2f} {_ci(s, n)} (n={n})" if n else "–"), (model, b)
        # the empty bin: evaluate wrote NaN there; results.json carries null, never NaN
        assert results["models"][model]["by_bin"]["20-30"]["success_rate"] is None
    assert all("20-30" not in bins for bins in LAYOUT.values())


def test_seen_unseen_and_progress_per_family(report):
    _, text, _, recs = report
    for model in MODELS:
        row = md.row(text, SPLITS_H, model)
        for split in ("seen", "unseen"):
            n, s, p, *_ = _count(recs, model, family_split=split)
            assert row[f"{split} n"] == str(n)
            assert row[f"{split} success rate"] == f"{s / n:.2f}" and row[f"{split} progress score"] == f"{p / n:.2f}"
        prog = md.row(text, PROGRESS_H, model)
        n, _, p, *_ = _count(recs, model, family="bw_hard")
        assert prog["BW Hard (seen)"] == f"{p / n:.2f}"


def test_no_nan_anywhere(report):
    folder, *_ = report

    def refuse(token):
        raise AssertionError(f"results.json holds {token}")

    json.loads((folder / "results.json").read_text(), parse_constant=refuse)
    for name in ("report.md", "report.html"):
        body = re.sub(r"base64,[A-Za-z0-9+/=]+", "", (folder / name).read_text())  # images are not text
        assert not re.search(r"\b(nan|inf|-inf|none|null)\b", body, re.IGNORECASE), name


def test_digits_and_published_off(tmp_path):
    folder = make_report(tmp_path, digits=3, published=False, plots=False, html=False)
    text = (folder / "report.md").read_text()
    assert md.row(text, OVERALL, "sft")["progress score"] == "0.750"
    assert "[paper]" not in text and PUBLISHED_LABEL not in text and TABLES_2_4 not in text
    assert "BW Align (seen)" not in md.tables(text)[TABLE1][0]  # without the paper, only our families
    results = json.loads((folder / "results.json").read_text())
    assert "published" not in results
    assert not list(folder.glob("*.png")) and not (folder / "report.html").exists() and "![" not in text


def test_every_success_rate_has_its_wilson_interval(report):
    _, text, _, recs = report
    for model in MODELS:
        n, s, *_ = _count(recs, model)
        assert md.row(text, OVERALL, model)["95% CI"] == _ci(s, n)
        row = md.row(text, FAMILY_CI_H, model)
        for fam, split in FAMILIES.items():
            n, s, *_ = _count(recs, model, family=fam)
            assert row[f"{published.DISPLAY_NAMES.get(fam, fam)} ({split})"] == f"{s / n:.2f} {_ci(s, n)}"
        for split in ("seen", "unseen"):
            n, s, *_ = _count(recs, model, family_split=split)
            assert md.row(text, SPLITS_H, model)[f"{split} 95% CI"] == _ci(s, n)
    # the synthetic base solves none of its 16 problems: the interval still says how much that tells
    assert md.row(text, OVERALL, "base")["95% CI"] == "[0.00, 0.19]"


def test_rows_are_paired_with_the_base_and_planner_rows_by_an_exact_sign_test(report):
    _, text, results, recs = report
    tables = md.tables(text)
    # sft solves the 8 even-indexed of the 16 problems, base none, the planner all: 8 wins, 0 losses against base
    sft = md.row(text, "Against base, problem by problem", "sft")
    assert (sft["problems"], sft["wins"], sft["losses"], sft["success − base"]) == ("16", "8", "0", "0.50")
    assert sft["sign test p"] == f"{binomtest(8, 8, 0.5).pvalue:.3f}" == "0.008"
    assert md.row(text, "Against planner, problem by problem", "base")["sign test p"] == "< 0.001"  # 0 of 16
    assert {r["model"] for r in tables["Against planner, problem by problem"]} == {"sft", "base"}
    got = results["paired"]["planner"]["sft"]
    assert (got["wins"], got["losses"], got["ties"]) == (0, 8, 8)
    assert got["p"] == pytest.approx(binomtest(0, 8, 0.5).pvalue)
    # against sft (what grpo or a preference method adds to it): the planner solves the 8 sft misses, loses none
    planner = md.row(text, "Against sft, problem by problem", "planner")
    assert (planner["wins"], planner["losses"], planner["sign test p"]) == ("8", "0", "0.008")
    assert results["paired"]["sft"]["base"]["losses"] == 8
    assert set(results["paired"]) == {"base", "sft", "planner"}  # the controls present, and no more
    assert set(results["models"]["sft"]) >= {"n", "success_rate"} and "success_ci" not in results["models"]["sft"]
