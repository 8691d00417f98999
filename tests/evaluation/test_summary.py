"""evaluate's summary: per task type, the second progress metric, results without either, and the overall readings."""

from __future__ import annotations

import pytest

from pipeline.evaluation.summary import FAMILY_MEAN, POOLED, combine, summarize

ROW = [{"name": "m", "kind": "llm", "baseline": "plain", "source": "x"}]


def _rec(
    pid: str,
    family: str,
    task_type: str | None,
    success: bool,
    progress: float,
    goal: float | None = None,
    split: str = "seen",
    tokens: int = 10,
) -> dict:
    r = {
        "model": "m",
        "problem_id": pid,
        "family": family,
        "family_split": split,
        "length_bin": "0-10",
        "success": success,
        "progress_score": progress,
        "goal_fraction": progress,
        "valid": True,
        "tokens": tokens,
    }
    if task_type is not None:
        r["task_type"] = task_type
    if goal is not None:
        r["goal_progress_score"] = goal
    return r


def test_per_task_type_within_each_family():
    recs = [
        _rec("s1", "bw_hard", "stack", True, 1.0),
        _rec("s2", "bw_hard", "stack", False, 0.5),
        _rec("u1", "bw_hard", "unstack", False, 0.0),
        _rec("r1", "bw_hard", "reorder", True, 1.0),
        _rec("c1", "bw_classic", "stack", False, 0.25),
    ]
    m = summarize(recs, ROW, {"bw_classic": "seen", "bw_hard": "seen"}, ["0-10"])["models"]["m"]
    hard = m["by_task_type"]["bw_hard"]
    assert list(hard) == ["stack", "unstack", "reorder"]  # first-seen order
    assert hard["stack"] == {**hard["stack"], "n": 2, "success_rate": 0.5, "progress_score": 0.75}
    assert hard["unstack"]["success_rate"] == 0.0 and hard["reorder"]["n"] == 1
    # the same task type name in another family is its own group
    assert (
        m["by_task_type"]["bw_classic"]["stack"]["n"] == 1
        and m["by_task_type"]["bw_classic"]["stack"]["success_rate"] == 0
    )


def test_results_written_before_task_types_and_goal_scores_still_summarize():
    recs = [_rec("a", "f", None, True, 1.0), _rec("b", "f", None, False, 0.5)]
    m = summarize(recs, ROW, {"f": "seen"}, ["0-10"])["models"]["m"]
    assert m["by_task_type"] == {}  # no task type recorded: no breakdown, no made-up type
    assert "goal_progress_score" not in m["overall"]  # absent, not a zero
    assert m["overall"]["success_rate"] == 0.5


def test_goal_progress_score_is_its_own_metric():
    recs = [_rec("a", "f", "t", True, 1.0, goal=1.0), _rec("b", "f", "t", False, 0.6, goal=0.2)]
    o = summarize(recs, ROW, {"f": "seen"}, ["0-10"])["models"]["m"]["overall"]
    assert o["progress_score"] == 0.8 and o["goal_progress_score"] == 0.6


def test_pass_k_takes_the_best_goal_progress_score():
    recs = [_rec("a", "f", "t", False, 0.2, goal=0.1), _rec("a", "f", "t", False, 0.4, goal=0.7)]
    o = summarize(recs, ROW, {"f": "seen"}, ["0-10"])["models"]["m"]["overall"]
    assert o["n"] == 1 and o["goal_progress_score"] == 0.7 and o["progress_score"] == 0.4


BY_FAMILY = {
    "bw_classic": {"n": 100, "success_rate": 0.71, "progress_score": 0.93, "mean_tokens": 5060},
    "bw_hard": {"n": 600, "success_rate": 0.43, "progress_score": 0.72, "mean_tokens": 6338},
    "bw_align": {"n": 200, "success_rate": 0.76, "progress_score": 0.95, "mean_tokens": 4595},
    "prepare_experiment": {"n": 200, "success_rate": 0.41, "progress_score": 0.68, "mean_tokens": 5864},
    "reorganize_room": {"n": 200, "success_rate": 0.22, "progress_score": 0.62, "mean_tokens": 6811},
    "machine_parts_assembly": {"n": 200, "success_rate": 0.43, "progress_score": 0.81, "mean_tokens": 5632},
}  # P2E-8B's family columns of the paper's Tables 5-7, with B.2.1's problem counts


def test_the_papers_overall_is_pooled_without_bw_classic():
    """P2E-8B's published Overall (0.44 success, 0.75 progress, 5988 tokens) from its family columns."""
    o = combine(BY_FAMILY, POOLED, exclude=["bw_classic"])
    assert o["n"] == 1400
    assert round(o["mean_tokens"]) == 5988 and round(o["success_rate"], 2) == 0.44
    assert round(o["progress_score"], 2) == 0.75
    # the other readings miss the published figures
    assert round(combine(BY_FAMILY, FAMILY_MEAN)["success_rate"], 2) == 0.49
    assert round(combine(BY_FAMILY, POOLED)["mean_tokens"]) == 5926


def test_pooled_over_every_family_equals_overall():
    recs = [
        _rec("a", "f", "t", True, 1.0),
        _rec("b", "f", "t", False, 0.5),
        _rec("c", "g", "t", False, 0.2, split="unseen"),
    ]
    m = summarize(recs, ROW, {"f": "seen", "g": "unseen"}, ["0-10"])["models"]["m"]
    pooled = combine(m["by_family"])
    assert pooled["n"] == m["overall"]["n"] == 3
    for k in ("success_rate", "progress_score", "mean_tokens"):
        assert pooled[k] == pytest.approx(m["overall"][k], abs=1e-4), k
    assert combine(m["by_family"], FAMILY_MEAN)["success_rate"] == pytest.approx(0.25)  # (0.5 + 0.0) / 2
    assert "goal_progress_score" not in pooled  # no family has it


def test_combine_refuses_an_unknown_reading_and_handles_nothing_left():
    with pytest.raises(ValueError, match="family_mean"):
        combine(BY_FAMILY, "median")
    assert combine(BY_FAMILY, exclude=list(BY_FAMILY)) == {
        "n": 0,
        **dict.fromkeys(
            ("success_rate", "progress_score", "goal_progress_score", "goal_fraction", "valid_rate", "mean_tokens")
        ),
    }


def test_the_reader_and_the_reference_are_tallied_when_recorded():
    recs = [
        {**_rec("a", "f", "t", True, 1.0), "metrics": {"extract": "strict"}, "scored_against": "target"},
        {**_rec("b", "f", "t", True, 1.0), "metrics": {"extract": "strict"}, "scored_against": "goal"},
    ]
    m = summarize(recs, ROW, {"f": "seen"}, ["0-10"])["models"]["m"]
    assert m["extract"] == {"strict": 2} and m["scored_against"] == {"target": 1, "goal": 1}
    old = summarize([_rec("a", "f", "t", True, 1.0)], ROW, {"f": "seen"}, ["0-10"])["models"]["m"]
    assert old["extract"] == {} and old["scored_against"] == {}


def test_a_kinds_numeric_metrics_are_averaged_per_row_family_and_bin():
    recs = [
        {**_rec("a", "f", "t", True, 1.0), "metrics": {"spl": 1.0, "steps": 4, "unsolvable": False, "extract": "x"}},
        {**_rec("b", "f", "t", False, 0.0), "metrics": {"spl": 0.0, "steps": 10, "unsolvable": True}},
        {**_rec("c", "g", "t", True, 1.0), "metrics": {"spl": 0.5, "steps": 6}},
    ]
    m = summarize(recs, ROW, {"f": "seen", "g": "seen"}, ["0-10"])["models"]["m"]["kind_metrics"]
    assert m["overall"] == {"spl": 0.5, "steps": round(20 / 3, 4), "unsolvable": 0.5}  # names are not averaged
    assert m["by_family"]["f"]["spl"] == 0.5 and m["by_family"]["g"] == {"spl": 0.5, "steps": 6.0}
    assert m["by_bin"]["0-10"]["steps"] == round(20 / 3, 4)


def test_a_pddl_summary_has_no_kind_metrics():
    recs = [{**_rec("a", "f", "t", True, 1.0), "metrics": {"extract": "strict"}}]
    assert "kind_metrics" not in summarize(recs, ROW, {"f": "seen"}, ["0-10"])["models"]["m"]
