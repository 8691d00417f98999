"""The scene kind from sample_problems to report: the expert's checked records, the closed-loop evaluation of the
oracle, the scripted baselines and a replayed LLM row that answers badly, and the report's scene section."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest


def _lines(path):
    return [json.loads(x) for x in path.read_text().splitlines()]


# slow (about 20-25 s on 2 cores): the fast suite runs the scene chain in test_orionnav_quickstart.py
@pytest.mark.slow
def test_a_scene_run_through_every_stage_but_training(tmp_path):
    answers = tmp_path / "answers.jsonl"
    # Room label questions get a label that is no candidate; planner calls first an answer with no command, then
    # explore_globally() again and again (it never goes to the target).
    answers.write_text(
        "\n".join(
            json.dumps(x)
            for x in [
                {"match": "Candidate room labels", "answer": "Label: garage"},
                {"match": "Task:", "answer": "I am not sure."},
                {"match": "Task:", "answer": "Reasoning:\n- So I explore.\nCommand: explore_globally()"},
            ]
        )
        + "\n"
    )
    out = tmp_path / "out"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "pipeline",
            "stage=all",
            "families=[scene_house]",
            "stages=[sample_problems,solve,make_cot,evaluate,report]",
            "eval.models=[planner,expert,frontier_search,random_valid,llm]",
            "llm=replay",
            f"llm.replay_file={answers}",
            "+sample.counts.scene_house={train: 8, eval: 4}",
            "cot.plans=[oracle]",
            "cot.paraphrase=none",
            "scene.max_calls=4",
            "run=scene",
            f"outputs_dir={out}",
            "workers=2",
        ],
        capture_output=True,
        text=True,
        check=False,
        cwd=tmp_path,
        env=dict(os.environ),
        timeout=300,
    )
    assert r.returncode == 0, r.stderr[-3000:]
    run = out / "scene"
    problems = _lines(run / "sample_problems" / "problems.jsonl")
    solutions = _lines(run / "solve" / "solutions.jsonl")
    assert {s["plan_kind"] for s in solutions} == {"oracle"} and solutions
    sft = _lines(run / "make_cot" / "sft.jsonl")
    calls = sum(len(s["data"]["calls"]) for s in solutions)
    assert len(sft) == calls  # every call of the expert a record, each claim checked (none rejected)
    planner_rows = [x for x in sft if x["messages"][-1]["content"].startswith("Reasoning:")]
    assert planner_rows and all(
        x["messages"][-1]["content"].splitlines()[-1].startswith("Command: ") for x in planner_rows
    )
    assert any(x["messages"][-1]["content"].startswith("Label: ") for x in sft)
    results = _lines(run / "evaluate" / "results.jsonl")
    evaluated = [p for p in problems if p["split"] == "eval"]
    rows = {
        m: [x for x in results if x["model"] == m]
        for m in ("planner", "expert", "frontier_search", "random_valid", "replay")
    }
    assert all(len(v) == len(evaluated) for v in rows.values())
    assert all(x["success"] and x["metrics"]["calls"] == 1 for x in rows["planner"])
    assert any(x["success"] for x in rows["expert"])
    assert all(x["success"] or x["metrics"]["failure_cause"] for x in results)  # every failure has its cause
    assert all(x["metrics"]["steps"] <= x["metrics"]["step_budget"] for x in results)
    # The first planner call of the run has no command (the scripted answers are handed out across episodes);
    # every other one explores, until scene.max_calls or the step budget ends the episode unfinished.
    for x in rows["replay"]:
        m = x["metrics"]
        assert not x["success"] and set(m["commands"]) <= {"(unparsable)", "explore_globally()"}
        assert m["calls"] == 4 or m["steps"] == m["step_budget"]
        assert m["errors"].get("room label", 0) == m["label_calls"]  # "garage" is no candidate: the prior's label
        assert m["errors"].get("syntax", 0) == m["commands"].count("(unparsable)")
    assert sum(x["metrics"]["commands"].count("(unparsable)") for x in rows["replay"]) == 1
    report = (run / "report" / "report.md").read_text()
    assert "## Scene-graph object search (OrionNav)" in report and "scene_episode_1.png" in report
    assert "published figures (not measured here)" in report
    scene = json.loads((run / "report" / "results.json").read_text())["scene"]
    assert scene["pictures"] and set(scene["models"]) == set(rows) and scene["scenarios"] == ["A", "B", "C", "prebuilt"]
