"""experiment=orionnav_llm: the zero-shot planner and labeller is asked the paper-format prompts every call and is
scored like any row, beside its controls (against a scripted OpenAI-compatible server on 127.0.0.1)."""

from __future__ import annotations

import json

import pytest

pytest.importorskip("minigrid")

# One answer for both questions: the label question reads its Label line, the planner its Command line.
ANSWER = "Label: kitchen\nCommand: explore_globally()"


def test_the_llm_row_plans_and_labels_through_the_endpoint(tmp_path):
    from llm.llm_server import ScriptedServer
    from support.pipeline_run import run_stage

    args = [
        "stage=all",
        "experiment=orionnav_llm",
        "llm.model=m",
        "llm.max_retries=0",
        "sample.counts.scene_house.eval=2",
        "scene.max_calls=2",
        "report.plots=false",
    ]
    with ScriptedServer(default=("ok", ANSWER)) as srv:
        run_stage(tmp_path, *args, f"llm.base_url={srv.url}")
    results = [
        json.loads(x) for x in (tmp_path / "orionnav_llm" / "evaluate" / "results.jsonl").read_text().splitlines()
    ]
    assert {r["model"] for r in results} == {"planner", "expert", "goto_if_seen", "random_valid", "m"}
    llm = [r for r in results if r["model"] == "m"]  # the row is named by its model
    assert len(llm) == 2
    for r in llm:
        m = r["metrics"]
        assert set(m["commands"]) == {"explore_globally()"} and 1 <= m["calls"] <= 2
        assert not r["success"] and m["failure_cause"] in ("exploration", "planner", "perception", "labelling")
    planner_calls = sum(r["metrics"]["calls"] for r in llm)
    label_calls = sum(r["metrics"]["label_calls"] for r in llm)
    assert len(srv.requests) == planner_calls + label_calls and label_calls >= 1
    assert all("room label" not in r["metrics"]["errors"] for r in llm)  # each label read
    assert any("kitchen" in r["metrics"]["region_labels"] for r in llm)
    bodies = [q["body"]["messages"] for q in srv.requests]
    plans = [b for b in bodies if b[0]["content"].startswith("You are the high-level planner")]
    labels = [b for b in bodies if b[0]["content"].startswith("You label the rooms")]
    assert len(plans) == planner_calls and len(labels) == label_calls
    user = plans[0][-1]["content"]
    assert user.startswith("Map:") and "Rooms searched: " in user and "Frontiers left: " in user
    assert "\nTask: find " in user
    assert "explore_globally()" in plans[0][0]["content"] and "search_room(<room id>)" in plans[0][0]["content"]
    report = (tmp_path / "orionnav_llm" / "report" / "report.md").read_text()
    assert "Against random_valid, episode by episode" in report and "| m | 2 |" in report
