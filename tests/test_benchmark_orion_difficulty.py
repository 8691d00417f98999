"""benchmarks/orion_difficulty.py: the scene controls' figures on an experiment's held-out queries, the settings as
the experiment composes them, and bad settings named by their key."""

from __future__ import annotations

import json

import pytest
from support.paths import load_benchmark

pytest.importorskip("minigrid")


@pytest.fixture(scope="module")
def bench():
    return load_benchmark("orion_difficulty")


def test_the_settings_are_the_experiments_as_composed(bench):
    scene = bench.scene_settings("orionnav_quickstart", ["scene.max_calls=5"])
    # from orionnav_houses, which the quickstart builds on, and the override on top
    assert scene.perception == "noisy" and scene.explore_steps == 20 and scene.max_calls == 5
    assert scene.object_map_share == 0.25  # the quickstart's own block
    assert bench.scene_settings(None, []).perception == "gt"  # conf/scene alone


# slow (about 20-25 s on 2 cores): the scene kind's own tests play every row; this is the benchmark's table
@pytest.mark.slow
def test_the_held_out_queries_are_played_by_every_row(bench, tmp_path, capsys):
    out = tmp_path / "m.json"
    args = ["--limit", "5", "--rows", "planner", "expert", "random_valid", "--seeds", "2", "--json", str(out)]
    assert bench.main(args) == 0
    m = json.loads(out.read_text())
    assert m["queries"] == 5 and m["seeds"] == 2 and set(m["rows"]) == {"planner", "expert", "random_valid"}
    assert m["rows"]["planner"]["success"] == 1.0 and m["rows"]["planner"]["per_seed"] == [1.0, 1.0]
    assert m["oracle_steps"] >= m["oracle_moves"] > 0 and m["budget"] >= 30
    assert 0.0 <= m["target_known_after_scan"] <= 1.0 and m["expert_vs"]["random_valid"]["ties"] >= 0
    printed = capsys.readouterr().out
    assert "random_valid at most 0.3" in printed and "| planner | " in printed


def test_a_bad_setting_is_one_line_naming_the_key(bench, capsys):
    assert bench.main(["--set", "perception=lidar"]) == 2
    assert "scene.perception='lidar'" in capsys.readouterr().err
