"""experiment=orionnav_quickstart: the whole scene chain with training, shrunk to seconds; DPO on the scene pairs;
and the real run (slow)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from support.pipeline_run import run_stage

SHRINK = [
    "sample.counts.scene_house.train=8",
    "sample.counts.scene_house.eval=4",
    "train.max_steps=2",
    "eval.max_new_tokens=16",
    "scene.max_calls=2",
]
ROWS = {
    "planner",
    "expert",
    "frontier_search",
    "goto_if_seen",
    "random_valid",
    "object_map_rule",
    "base",
    "sft",
    "object_map_search",
}


def test_the_orionnav_quickstart_chain_trains_and_evaluates_every_row(tmp_path):
    run_stage(tmp_path, "stage=all", "experiment=orionnav_quickstart", *SHRINK)
    run = tmp_path / "orionnav_quickstart"
    for stage in ("sample_problems", "solve", "make_cot", "base_model", "sft", "evaluate", "report"):
        assert (run / stage / "manifest.json").exists(), stage
    results = [json.loads(x) for x in (run / "evaluate" / "results.jsonl").read_text().splitlines()]
    assert {x["model"] for x in results} == ROWS
    assert all(x["success"] and x["metrics"]["calls"] == 1 for x in results if x["model"] == "planner")
    for x in results:
        if x["model"] in ("base", "sft", "object_map_search"):  # the models answered every call, up to max_calls
            assert 1 <= x["metrics"]["calls"] <= 2 and x["tokens"] > 0
        if x["model"] == "object_map_search":  # the sft model on the flat object map: no room labels asked
            assert x["metrics"]["label_calls"] == 0
    assert "## Scene-graph object search (OrionNav)" in (run / "report" / "report.md").read_text()


def test_dpo_trains_on_the_scene_pairs(tmp_path):
    args = ["experiment=orionnav_quickstart", *SHRINK, "cot.preference.pairs_per_problem=1"]
    for stage in ("sample_problems", "solve", "make_cot", "base_model", "sft", "dpo"):  # dpo starts from sft
        manifest = run_stage(tmp_path, f"stage={stage}", *args)
    assert manifest["summary"]["counts"]["rows_trained"] > 0
    pairs = [
        json.loads(x)
        for x in (tmp_path / "orionnav_quickstart" / "make_cot" / "preference.jsonl").read_text().splitlines()
    ]
    assert pairs and all(p["chosen"][0]["content"] != p["rejected"][0]["content"] for p in pairs)


@pytest.mark.slow
def test_the_real_orionnav_quickstart(tmp_path):
    """`python -m pipeline experiment=orionnav_quickstart` as docs/results.md runs it (about 8.5 minutes on 2 cores).
    The controls' order holds; the trained row does not yet beat random_valid (docs/results.md: issue 29 open)."""
    proc = subprocess.run(
        [sys.executable, "-m", "pipeline", "stage=all", "experiment=orionnav_quickstart"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        check=False,
        timeout=1500,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    run = tmp_path / "outputs" / "orionnav_quickstart"
    scene = json.loads((run / "report" / "results.json").read_text())["scene"]["models"]
    rate = {row: scene[row]["overall"]["success_rate"] for row in ROWS}
    assert rate["planner"] == 1.0 and rate["base"] == 0.0
    assert rate["random_valid"] <= 0.3 and rate["frontier_search"] < rate["goto_if_seen"] < rate["expert"]


def test_the_connectivity_ablation_is_the_quickstart_with_rooms_between_doors(tmp_path):
    from support.pipeline_run import config

    quick, ablation = (
        config(tmp_path, "experiment=orionnav_quickstart"),
        config(tmp_path, "experiment=orionnav_connectivity"),
    )
    assert ablation.scene.rooms.method == "connectivity" and quick.scene.rooms.method == "objects"
    assert ablation.run == "orionnav_connectivity" and ablation.sample == quick.sample and ablation.train == quick.train
