"""The grid navigation section: its numbers are the means of the episodes' own metrics, per part and bin."""

from __future__ import annotations

import json
from collections import Counter
from dataclasses import replace
from pathlib import Path

import pytest

from pipeline.errors import InputFileError
from pipeline.kinds import kind
from pipeline.kinds.grid import report as grid
from pipeline.outputs import read_output
from pipeline.report.document import Heading, Table, to_markdown
from pipeline.stages.evaluate import Evaluate
from report import md
from report.grid_fixture import answer, answers, pddl_answer

ALL = "All grid episodes"
BINS_H = "Grid episodes per oracle episode-length bin"


def _md(recs=None, **kw) -> str:
    return to_markdown(grid.section(answers() if recs is None else recs, 2, **kw))


def test_aggregate_is_the_mean_over_episodes():
    s = grid.aggregate([a for a in answers() if a.model == "sft"])
    assert s.episodes == 3
    assert s.success_rate == 2 / 3
    assert s.spl == (0.8 + 1.0 + 0.0) / 3
    assert s.goal_condition == (1.0 + 1.0 + 0.5) / 3
    assert s.steps == (5 + 3 + 20) / 3 and s.failed_moves == (1 + 0 + 10) / 3
    assert s.calls == (6 + 3 + 30) / 3
    assert s.tokens == (660 + 330 + 3300) / 3  # prompt + completion
    assert s.reasons == Counter({"occupied by table": 7, "unparsable": 4})


def test_a_missing_metric_is_left_out_of_its_mean_not_counted_as_zero():
    recs = [answer("sft", "p1"), answer("sft", "p2", spl=None)]
    assert grid.aggregate(recs).spl == 0.8


def test_the_all_episodes_table_holds_those_means():
    text = _md()
    sft, rnd = md.row(text, ALL, "sft"), md.row(text, ALL, "random")
    assert sft["episodes"] == "3" and rnd["episodes"] == "3"
    assert sft["success rate"] == "0.67" and rnd["success rate"] == "0.33"
    # 2 of 3 and 1 of 3 episodes: the Wilson score intervals of those counts (z = 1.96)
    assert sft["95% CI"] == "[0.21, 0.94]" and rnd["95% CI"] == "[0.06, 0.79]"
    assert sft["SPL"] == "0.60" and rnd["SPL"] == "0.08"
    assert sft["goal-condition success"] == "0.83" and rnd["goal-condition success"] == "0.50"
    assert sft["mean steps"] == "9.3" and sft["mean failed moves"] == "3.7"
    assert sft["top failure reasons"] == "occupied by table (7), unparsable (4)"
    assert rnd["top failure reasons"] == "occupied by table (13), not a neighbour (2), off the board (1)"
    assert sft["LLM calls / episode"] == "13.0" and sft["tokens / episode (prompt + completion)"] == "1430"
    assert rnd["LLM calls / episode"] == "0.0"


def test_rows_follow_evaluates_order_when_given():
    tables = md.tables(_md(models=["random", "sft"]))
    assert [r["model"] for r in tables[ALL]] == ["random", "sft"]
    assert [r["model"] for r in md.tables(_md())[ALL]] == ["sft", "random"]  # else as the answers name them


def test_a_table_per_family_split_family_and_layout_split():
    tables = md.tables(_md())
    seen, unseen = tables["Seen families (house)"], tables["Unseen families (babyai_goto)"]
    assert {r["model"]: r["success rate"] for r in seen} == {"sft": "1.00", "random": "0.50"}
    assert {r["model"]: r["SPL"] for r in seen} == {"sft": "0.90", "random": "0.12"}
    assert {r["model"]: r["episodes"] for r in unseen} == {"sft": "1", "random": "1"}
    assert {r["model"]: r["episodes"] for r in tables["Layouts: eval-layouts"]} == {"sft": "2", "random": "2"}
    assert {r["model"]: r["success rate"] for r in tables["Layouts: train-layouts"]} == {
        "sft": "1.00",
        "random": "0.00",
    }
    # One family per split: its family table would repeat the split's, so it is left out.
    assert not any(h.startswith("Family ") for h in tables)


def test_a_family_table_where_a_split_has_several_families():
    recs = answers() + [a.replace(problem_id="p4", family="office") for a in answers() if a.problem_id == "p1"]
    tables = md.tables(_md(recs))
    assert {r["model"]: r["episodes"] for r in tables["Seen families (house, office)"]} == {"sft": "3", "random": "3"}
    assert {r["model"]: r["success rate"] for r in tables["Family office (seen)"]} == {"sft": "1.00", "random": "0.00"}
    assert "Family house (seen)" in tables and "Family babyai_goto (unseen)" not in tables  # = the unseen table


def test_one_family_one_split_gives_one_table_not_copies_of_it():
    recs = [a for a in answers() if a.problem_id == "p1"]
    headings = [b.text for b in grid.section(recs, 2) if isinstance(b, Heading)]
    assert headings == [grid.SECTION, ALL, PAIRED, BINS_H]


def test_the_bin_table():
    sft = md.row(_md(), BINS_H, "sft")
    assert sft["1-8 (success rate)"] == "1.00 [0.34, 1.00] (n=2)"  # 2 of 2, with its Wilson interval
    assert sft["9-16 (success rate)"] == "0.00 [0.00, 0.79] (n=1)"
    assert sft["1-8 (SPL)"] == "0.90" and sft["9-16 (goal-condition success)"] == "0.50"
    no_p3 = md.row(_md([a for a in answers() if a.model == "random" or a.problem_id != "p3"]), BINS_H, "sft")
    assert no_p3["9-16 (success rate)"] == "–"  # sft has no episode of that bin


def test_bins_in_evaluates_order_then_by_lower_bound():
    recs = [answer("sft", "p1").replace(length_bin=b) for b in ("17+", "9-16", "1-8")]
    assert grid.bin_order(recs) == ["1-8", "9-16", "17+"]
    assert grid.bin_order(recs, ["17+", "1-8"]) == ["17+", "1-8", "9-16"]


def test_the_random_row_is_named_the_floor_under_the_table():
    table = next(b for b in grid.section(answers(), 2) if isinstance(b, Table))
    assert "random row" in table.note and "floor" in table.note and "0.33" in table.note
    assert "every other row is above it" in table.note
    blocks, titles = grid.section(answers(), 2), []
    for b in blocks:
        titles.append(b.text if isinstance(b, Heading) else titles[-1] if titles else None)
    own = {ALL, PAIRED, SPLITS, TASKS, BINS_H}  # the first part's table and the tables that carry their own notes
    later = [b.note for b, t in zip(blocks, titles, strict=True) if isinstance(b, Table) and t not in own]
    assert later and all(n.startswith("Floor: the random row's success rate in this part is") for n in later)
    # A row that does not beat the floor is named.
    recs = answers() + [answer("sft", pid).replace(model="base", success=False) for pid in ("p1", "p2", "p3")]
    note = next(b for b in grid.section(recs, 2) if isinstance(b, Table)).note
    assert "not above it: base" in note
    assert "No random-legal-move row" in grid.part_table([a for a in answers() if a.model == "sft"], ["sft"], 2).note


def test_unsolvable_problems_are_said():
    recs = [a if a.problem_id != "p3" else answer(a.model, "p3", unsolvable=True) for a in answers()]
    assert "1 of the 3 problems are unsolvable" in _md(recs)
    assert "unsolvable" not in _md()


def test_absent_without_grid_episodes():
    assert grid.section([], 2) == []
    assert grid.section([pddl_answer(), pddl_answer("base")], 2) == []
    assert grid.grid_answers([pddl_answer(), *answers()]) == answers()  # PDDL answers beside them are ignored


def test_results_json_holds_the_tables_numbers_at_full_precision():
    out = grid.results([pddl_answer(), *answers()])
    sft = out["models"]["sft"]
    assert sft["overall"]["spl"] == (0.8 + 1.0 + 0.0) / 3 and sft["overall"]["episodes"] == 3
    assert sft["overall"]["tokens"] == (660 + 330 + 3300) / 3
    assert sft["overall"]["failure_reasons"] == {"occupied by table": 7, "unparsable": 4}
    assert sft["by_split"]["seen"]["success_rate"] == 1.0 and sft["by_split"]["unseen"]["episodes"] == 1
    assert sft["by_family"]["babyai_goto"]["goal_condition"] == 0.5
    assert sft["by_layouts"]["train-layouts"]["spl"] == 0.8
    assert list(sft["by_bin"]) == ["1-8", "9-16"] and out["models"]["random"]["by_bin"]["1-8"]["spl"] == 0.125
    assert out["floor"] == "random"
    assert grid.results([pddl_answer()]) == {}


def _read(folder: Path):
    """evaluate's results as the report stage reads them for the grid kind: only the lines the kind keeps."""
    return read_output(folder / Evaluate.results.file, Evaluate.results, kind("grid").report_keep)


def test_the_kind_keeps_the_grid_lines_and_leaves_pddl_lines_unparsed(tmp_path):
    old_pddl = {**pddl_answer().to_json(), "optimal_length": 3}  # a field EvalAnswer no longer has: never parsed
    lines = [old_pddl, *(a.to_json() for a in answers())]
    (tmp_path / "results.jsonl").write_text("".join(json.dumps(x) + "\n" for x in lines))
    assert _read(tmp_path) == answers()


def test_a_bad_grid_record_is_named_by_its_line(tmp_path):
    bad = {**answers()[0].to_json(), "unknown_field": 1}
    (tmp_path / "results.jsonl").write_text(json.dumps(pddl_answer().to_json()) + "\n" + json.dumps(bad) + "\n")
    with pytest.raises(InputFileError, match=r"results.jsonl:2: unknown field\(s\) unknown_field"):
        _read(tmp_path)
    with pytest.raises(InputFileError, match="missing"):
        _read(tmp_path / "nowhere")


PAIRED = "Against the random-legal row, episode by episode"
PROBLEMS_ORDER = ("p1", "p2", "p3")
SPLITS = "Seen and unseen families (the shape of R2C Table 2)"
TASKS = "Per task type (the shape of R2C Table 3)"


def test_each_row_is_paired_with_the_random_row_by_a_sign_test():
    sft = md.row(_md(), PAIRED, "sft")  # sft alone solves p1; both solve p2, both fail p3
    assert sft["episodes"] == "3" and sft["wins"] == "1" and sft["losses"] == "0"
    assert sft["success − random"] == "0.33" and sft["sign test p"] == "1.000"
    assert "random" not in {r["model"] for r in md.tables(_md())[PAIRED]}
    assert PAIRED not in md.tables(_md([a for a in answers() if a.model == "sft"]))  # no control row: no table


def test_seen_and_unseen_columns_hold_sr_and_gc_of_each_split():
    sft = md.row(_md(), SPLITS, "sft")
    assert sft["SR (seen families)"] == "1.00" and sft["GC (seen families)"] == "1.00"
    assert sft["SR 95% CI (seen families)"] == "[0.34, 1.00]"  # 2 of 2 seen episodes
    assert sft["SR (unseen families)"] == "0.00" and sft["GC (unseen families)"] == "0.50"
    one_split = [a for a in answers() if a.family_split == "seen"]
    assert SPLITS not in md.tables(_md(one_split))


def test_a_task_type_table_when_there_are_several_types():
    assert TASKS not in md.tables(_md())  # the fixture's episodes are all of one type
    typed = [replace(a, task_type="put" if a.problem_id == "p1" else "goto") for a in answers()]
    sft, rnd = md.row(_md(typed), TASKS, "sft"), md.row(_md(typed), TASKS, "random")
    assert sft["put"] == "1.00 [0.21, 1.00] (n=1)" and sft["goto"] == "0.50 [0.09, 0.91] (n=2)"
    assert rnd["put"] == "0.00 [0.00, 0.79] (n=1)"


WRONG = "Where the answers go wrong"


def test_the_first_wrong_lines_are_counted_over_the_rows_turns():
    recs = [
        answer("sft", "p1", first_wrong={"right": 3, "near": 1, "next": 1}),
        answer("sft", "p2", first_wrong={"right": 1, "near": 2}),
        *(answer("random", pid) for pid in PROBLEMS_ORDER),
    ]
    sft = md.row(_md(recs), WRONG, "sft")
    assert (
        sft["turns"] == "8"
        and sft["as the oracle"] == "0.50"
        and sft["first wrong line (turns)"] == "near (3), next (1)"
    )
    assert "random" not in {r["model"] for r in md.tables(_md(recs))[WRONG]}  # no counts: no row
    assert WRONG not in md.tables(_md())  # the fixture's episodes have none
