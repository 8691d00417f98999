"""The scene-graph search section: per-scenario counts and means with their 95% intervals, rows in evaluate's
order, the paper's figures in a table of their own marked as the paper's, and nothing for other answers."""

from __future__ import annotations

import json
import math
import statistics

import pytest
from scipy import stats as sps

from pipeline.errors import InputFileError
from pipeline.kinds import kind
from pipeline.kinds.scene import report as scene
from pipeline.outputs import read_output
from pipeline.report.document import GroupLabel, Heading, Table, to_markdown
from pipeline.stages.evaluate import Evaluate
from report import md
from report.grid_fixture import answers as grid_answers
from report.grid_fixture import pddl_answer
from report.scene_fixture import answer, answers

A = f"Scenario A: {scene.SCENARIOS['A']}"
B = f"Scenario B: {scene.SCENARIOS['B']}"
C = f"Scenario C: {scene.SCENARIOS['C']}"
RATE = "success rate [95% Wilson CI]"
CALLS = "planner calls / query"


def _md(recs=None, **kw) -> str:
    return to_markdown(scene.section(answers() if recs is None else recs, 2, **kw))


def _wilson_by_hand(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """The Wilson score interval from its formula (independent of scipy's binomtest)."""
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return centre - half, centre + half


def _t_half(values: list[float]) -> float:
    lo, hi = sps.t.interval(0.95, len(values) - 1, loc=statistics.mean(values), scale=sps.sem(values))
    return (hi - lo) / 2


@pytest.mark.parametrize("k,n", [(3, 4), (32, 36), (0, 9), (9, 9), (1, 7)])
def test_wilson_matches_scipy_and_the_formula(k, n):
    got = scene.wilson(k, n)
    ci = sps.binomtest(k, n).proportion_ci(method="wilson")
    assert got == pytest.approx((ci.low, ci.high))
    assert got == pytest.approx(_wilson_by_hand(k, n), abs=1e-9)
    assert scene.wilson(0, 0) is None


def test_t_interval_matches_scipy():
    values = [1.0, 1.0, 2.0, 4.0]
    got = scene.t_interval(values + [None])  # a missing value is left out, not counted as zero
    assert got.n == 4 and got.mean == 2.0
    assert got.half == pytest.approx(_t_half(values))
    assert scene.t_interval([3.0]).half is None and scene.t_interval([3.0]).mean == 3.0
    assert scene.t_interval([]).mean is None


def test_aggregate_counts_one_rows_scenario():
    s = scene.aggregate([a for a in answers() if a.model == "sft" and a.metrics["scenario"] == "A"])
    assert (s.episodes, s.successes) == (4, 3)
    assert s.calls.mean == 2.0 and s.calls.half == pytest.approx(_t_half([1, 1, 2, 4]))
    assert s.steps.mean == (5 + 3 + 9 + 30) / 4 and s.path_length.mean == (4 + 3 + 8 + 25) / 4
    assert s.tokens.mean == (220 + 240 + 440 + 880) / 4  # completion + prompt per query
    assert s.errors == {"syntax": 3, "unknown room": 1, "unreachable": 1}
    assert s.objects_ari.mean == (1.0 + 1.0 + 0.5 + 0.0) / 4
    assert s.true_rooms.mean == 2.0


def test_the_scenario_tables_hold_counts_and_intervals():
    text = _md()
    sft = md.row(text, A, "sft")
    lo, hi = sps.binomtest(3, 4).proportion_ci(method="wilson")
    assert sft["episodes"] == "4" and sft["successes"] == "3/4"
    assert sft[RATE] == f"0.75 [{lo:.2f}, {hi:.2f}]"
    assert sft[CALLS] == f"2.00 ± {_t_half([1, 1, 2, 4]):.2f}"
    assert sft["LLM tokens / query (prompt + completion)"].startswith("445 ± ")
    assert sft["errors / query"] == "1.25"
    assert sft["top error reasons (per query)"] == "syntax (0.75), unknown room (0.25), unreachable (0.25)"
    fs = md.row(text, A, "frontier_search")
    assert fs["successes"] == "1/4" and fs["errors / query"] == "0.00" and fs["top error reasons (per query)"] == "–"
    planner = md.row(text, A, "planner")
    assert planner[CALLS] == "1.00 ± 0.00"  # no spread: a zero-width interval
    assert md.row(text, C, "sft")[CALLS] == "2.00"  # one episode: no interval
    assert md.row(text, B, "sft")["successes"] == "1/2"


def test_episodes_are_grouped_by_scenario():
    tables = md.tables(_md())
    assert {r["model"]: r["episodes"] for r in tables[A]} == {"planner": "4", "sft": "4", "frontier_search": "4"}
    assert {r["model"]: r["episodes"] for r in tables[B]} == {"planner": "2", "sft": "2", "frontier_search": "2"}
    assert {r["model"]: r["episodes"] for r in tables[C]} == {"planner": "1", "sft": "1", "frontier_search": "1"}
    assert not any(h.startswith("Scenario D") for h in tables)  # no D episode: no D table
    assert {r["model"]: r["successes"] for r in tables["All scene scenarios"]} == {
        "planner": "7/7",
        "sft": "5/7",
        "frontier_search": "2/7",
    }
    headings = [b.text for b in scene.section(answers(), 2) if isinstance(b, Heading)]
    assert headings.index(A) < headings.index(B) < headings.index(C)  # A, B, C whatever order the answers are in
    shuffled = sorted(answers(), key=lambda a: a.problem_id, reverse=True)
    assert [b.text for b in scene.section(shuffled, 2) if isinstance(b, Heading)][1:4] == [
        A,
        "Scenario A: mapping and room labels",
        B,
    ]


def test_the_mapping_table():
    text = _md()
    sft = md.row(text, "Scenario A: mapping and room labels", "sft")
    assert sft["objects ARI"] == f"0.62 ± {_t_half([1.0, 1.0, 0.5, 0.0]):.2f}"
    assert sft["rooms found"].startswith("1.5 ± ") and sft["true rooms"] == "2.0 ± 0.0"
    assert md.row(text, "Scenario A: mapping and room labels", "frontier_search")["label accuracy"] == "–"
    # b2 of sft has no mapping scores: its mean is b1's alone
    assert md.row(text, "Scenario B: mapping and room labels", "sft")["objects ARI"] == "1.00"


def test_rows_follow_evaluates_order_when_given():
    tables = md.tables(_md(models=["sft", "frontier_search", "planner"]))
    assert [r["model"] for r in tables[A]] == ["sft", "frontier_search", "planner"]
    assert [r["model"] for r in md.tables(_md())[A]] == ["planner", "sft", "frontier_search"]  # else the answers'


def test_the_papers_figures_are_a_table_of_their_own_and_marked():
    blocks = scene.section(answers(), 2)
    i = next(i for i, b in enumerate(blocks) if isinstance(b, Heading) and b.text == scene.PUBLISHED_H)
    table = blocks[i + 1]
    assert isinstance(table, Table) and "not measured here" in scene.PUBLISHED_H
    assert isinstance(table.rows[0], GroupLabel) and "OrionNav paper" in table.rows[0].text
    assert "not a like-for-like comparison" in table.note and "quadruped" in table.note
    rows = md.tables(_md())[scene.PUBLISHED_H]
    assert rows[0]["scenario"].startswith("*published figures")  # the group label above the paper's rows
    rows = rows[1:]
    by = {(r["scenario"], r["method [paper]"]): r for r in rows}
    assert by[("A", "OrionNav [paper]")]["successes"] == "32/36" and by[("A", "OrionNav [paper]")][CALLS] == "1.25"
    assert by[("B", "OrionNav [paper]")]["successes"] == "41/45" and by[("B", "OrionNav [paper]")][CALLS] == "2.97"
    assert by[("C", "OrionNav [paper]")]["successes"] == "12/15" and by[("C", "OrionNav [paper]")][CALLS] == "3.71"
    assert by[("prebuilt, scratch", "OrionNav [paper]")]["successes"] == "9/9"
    assert by[("prebuilt, scratch", "Frontier-Search [paper]")]["successes"] == "1/9"
    assert by[("prebuilt, scratch", "Object-Map-Search [paper]")]["successes"] == "5/9"
    lo, hi = sps.binomtest(32, 36).proportion_ci(method="wilson")
    assert by[("A", "OrionNav [paper]")][RATE] == f"0.89 [{lo:.2f}, {hi:.2f}]"
    assert by[("A-C", "OrionNav [paper]")]["successes"] == "85/96"  # Table II's total
    # Every paper row says it is the paper's; no measured table has a [paper] row, but for the Fig. 7 table's, under
    # a label that says so.
    assert len(rows) == 7 and all(r["method [paper]"].endswith(" [paper]") for r in rows)
    tables = md.tables(_md())
    fig7 = tables.pop(scene.CAUSE_H)
    assert not any("[paper]" in r.get("model", "") for h, t in tables.items() for r in t)
    assert [r["model"] for r in fig7][-2:] == ["*the paper's Fig. 7, not measured here*", "OrionNav [paper]"]


def test_the_failure_causes_are_counted_per_row_beside_fig_7():
    recs = [
        answer("sft", "a1", success=False, failure_cause="exploration"),
        answer("sft", "a2", success=False, failure_cause="exploration").replace(problem_id="a2"),
        answer("sft", "a3", success=False, failure_cause="planner").replace(problem_id="a3"),
        answer("sft", "a4", success=True).replace(problem_id="a4"),
    ]
    rows = md.tables(_md(recs))[scene.CAUSE_H]
    sft = next(r for r in rows if r["model"] == "sft")
    assert (sft["episodes"], sft["successes"], sft["exploration"], sft["planner"], sft["perception"]) == (
        "4",
        "1",
        "2",
        "1",
        "0",
    )
    paper = rows[-1]
    got = (paper["successes"], paper["perception"], paper["localization"], paper["unfinished"])
    assert got == ("85", "4", "3", "–")
    assert scene.stats_json(scene.aggregate(recs))["failure_causes"] == {"exploration": 2, "planner": 1}


def test_each_row_is_paired_with_the_controls_on_the_same_episodes():
    def ep(model, pid, ok):
        return answer("sft", "a1", success=ok).replace(problem_id=pid, model=model)

    recs = [ep("sft", f"p{i}", i < 7) for i in range(10)]
    recs += [ep("random_valid", f"p{i}", i in (0, 8)) for i in range(10)]
    rows = md.tables(_md(recs))["Against random_valid, episode by episode"]
    assert rows == [
        {
            "model": "sft",
            "episodes": "10",
            "success − random_valid": "0.50",
            "wins": "6",
            "losses": "1",
            "sign test p": f"{sps.binomtest(6, 7).pvalue:.3f}",
        }
    ]
    assert "Against goto_if_seen, episode by episode" not in _md(recs)
    assert not any(
        isinstance(b, Heading) and b.text == scene.PUBLISHED_H for b in scene.section(answers(), 2, published=False)
    )


def test_known_rows_are_explained():
    assert "planner: the oracle with the true map" in _md()
    assert "object_map_search" not in _md()  # not evaluated here: not described


def test_nothing_for_non_scene_answers():
    others = grid_answers() + [pddl_answer()]
    assert scene.scene_answers(others) == []
    assert scene.section(others, 2) == [] and scene.results(others) == {}
    assert not any(scene.is_scene(a) for a in others)
    mixed = others + answers()
    assert len(scene.scene_answers(mixed)) == 21 and scene.section(mixed, 2) == scene.section(answers(), 2)


def test_results_json_per_row_and_scenario():
    got = scene.results(answers(), models=["sft"])
    json.dumps(got)  # JSON-able
    assert list(got["models"]) == ["sft", "planner", "frontier_search"]
    sft_a = got["models"]["sft"]["by_scenario"]["A"]
    assert sft_a["successes"] == 3 and sft_a["episodes"] == 4 and sft_a["success_rate"] == 0.75
    ci = sps.binomtest(3, 4).proportion_ci(method="wilson")
    assert sft_a["success_ci"] == pytest.approx([ci.low, ci.high])
    half = _t_half([1, 1, 2, 4])
    assert sft_a["calls"]["mean"] == 2.0 and sft_a["calls"]["ci"] == pytest.approx([2 - half, 2 + half])
    assert sft_a["errors"] == {"syntax": 3, "unknown room": 1, "unreachable": 1}
    assert got["models"]["sft"]["overall"]["episodes"] == 7
    assert set(got["models"]["sft"]["by_scenario"]) == {"A", "B", "C"} and got["scenarios"] == ["A", "B", "C"]
    assert all(p["published"] for p in got["published"])
    assert {(p["scenario"], p["method"]): (p["successes"], p["trials"]) for p in got["published"]} == {
        ("A", "OrionNav"): (32, 36),
        ("B", "OrionNav"): (41, 45),
        ("C", "OrionNav"): (12, 15),
        ("prebuilt, scratch", "OrionNav"): (9, 9),
        ("prebuilt, scratch", "Frontier-Search"): (1, 9),
        ("prebuilt, scratch", "Object-Map-Search"): (5, 9),
    }


def test_a_dynamic_scenario_and_an_unknown_one_are_tabled_in_order():
    recs = answers() + [
        answer("sft", "a1", scenario="prebuilt").replace(problem_id="d1"),
        answer("sft", "a1", scenario="E").replace(problem_id="e1"),
    ]
    headings = [b.text for b in scene.section(recs, 2) if isinstance(b, Heading) and b.level == 3]
    assert headings[:5] == [A, B, C, f"Scenario prebuilt: {scene.SCENARIOS['prebuilt']}", "Scenario E"]


def test_the_episodes_own_verdict_is_the_success():
    recs = [answer("sft", "a1", success=False)]  # the record says success, the episode's metrics do not
    assert scene.aggregate(recs).successes == 0


def test_the_kind_keeps_the_scene_lines(tmp_path):
    path = tmp_path / "results.jsonl"
    lines = [a.to_json() for a in answers()[:3] + grid_answers()[:1] + [pddl_answer()]]
    path.write_text("".join(json.dumps(x) + "\n" for x in lines))
    got = read_output(path, Evaluate.results, kind("scene").report_keep)
    assert [a.problem_id for a in got] == ["a1", "a2", "a3"]
    path.unlink()
    with pytest.raises(InputFileError, match="evaluate's results"):
        read_output(path, Evaluate.results, kind("scene").report_keep)


def test_the_priors_label_accuracy_is_shown_beside_the_rows():
    recs = [answer("sft", pid, prior_label_accuracy=v) for pid, v in (("a1", 1.0), ("a2", 0.5), ("a3", 0.0))]
    row = md.row(_md(recs), "Scenario A: mapping and room labels", "sft")
    assert row["prior's label accuracy"] == f"0.50 ± {_t_half([1.0, 0.5, 0.0]):.2f}"
    assert row["label accuracy"] != row["prior's label accuracy"]


def test_association_precision_and_recall_are_means_over_the_episodes_that_have_them():
    recs = [a for a in answers() if a.model == "sft" and a.metrics["scenario"] == "A"]
    for a, (p, r) in zip(recs, [(1.0, 0.5), (0.5, 1.0), (None, None), (0.0, 0.0)], strict=True):
        a.metrics.update({"association_precision": p, "association_recall": r})
    s = scene.aggregate(recs)
    assert s.association_precision.mean == pytest.approx(0.5) and s.association_recall.mean == pytest.approx(0.5)
    assert s.association_precision.n == 3  # an episode without the score is left out, not counted as zero
    assert "association precision" in scene.MAP_HEADER and "association recall" in scene.MAP_HEADER
