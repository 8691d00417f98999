"""Scene sampling: each split's count shared among the scenarios, disjoint layout streams, ids and bins."""

from __future__ import annotations

import json
import subprocess
import sys

from pipeline.kinds.scene.sample import quotas


def test_quotas_share_a_count_evenly_and_give_the_remainder_to_the_first():
    assert quotas(10, ["A", "B", "C", "prebuilt"]) == {"A": 3, "B": 3, "C": 2, "prebuilt": 2}
    assert quotas(0, ["A"]) == {"A": 0}


def test_sample_problems_fills_every_scenario_of_both_splits(tmp_path):
    out = tmp_path / "out"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "pipeline",
            "stage=sample_problems",
            "families=[scene_house]",
            "+sample.counts.scene_house={train: 10, eval: 5}",
            "run=s",
            f"outputs_dir={out}",
            "workers=1",
        ],
        capture_output=True,
        text=True,
        check=False,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr[-2000:]
    manifest = json.loads((out / "s" / "sample_problems" / "manifest.json").read_text())
    summary = manifest["summary"]["families"]["scene_house"]
    scenarios = ("A", "B", "C", "prebuilt", "scratch")
    assert summary["filled"] == {"train": dict.fromkeys(scenarios, 2), "eval": dict.fromkeys(scenarios, 1)}
    problems = [json.loads(x) for x in (out / "s" / "sample_problems" / "problems.jsonl").read_text().splitlines()]
    assert len(problems) == 15
    for p in problems:
        assert p["task_kind"] == "scene" and p["length_bin"] == p["task_type"] == p["data"]["query"]["scenario"]
        assert p["id"] == f"scene_house-{p['split']}-{p['task_type']}-{p['data']['seed']}"
        assert p["reference_length"] == p["data"]["shortest"]
        assert 25 <= p["data"]["size"][0] <= 32
        assert p["data"]["oracle_steps"] >= p["data"]["shortest"]
    train = {p["data"]["seed"] for p in problems if p["split"] == "train"}
    assert train.isdisjoint(p["data"]["seed"] for p in problems if p["split"] == "eval")


def test_a_family_whose_generator_cannot_load_is_named(tmp_path):
    # (minigrid missing is its own message, before the generator is loaded: tests/hostile/test_missing_extra.py)
    from pipeline.families import Family
    from pipeline.kinds import kind

    bad = Family(name="x", path=tmp_path, kind="scene", generator="no_such_module:draw")
    (problem,) = kind("scene").check_family(bad)
    assert "family.yaml: generator 'no_such_module:draw' cannot be loaded" in problem
    assert kind("scene").check_family(Family(name="y", path=tmp_path, kind="scene")) == []
    assert kind("grid").check_family(bad)[0].startswith(str(tmp_path / "family.yaml"))
