"""A kind's own config group (grid, scene) is hashed by the stages that ask the kind, only in runs with a family of
it."""

from __future__ import annotations

from functools import cache

import pytest
from hydra import compose, initialize_config_dir
from support.paths import REPO

from pipeline.config import stage_config
from pipeline.errors import ConfigError
from pipeline.kinds.groups import group_config, unused_groups
from pipeline.stages import registry

ASKING = ("sample_problems", "solve", "make_cot", "evaluate")


@cache
def _cfg(*overrides: str):
    with initialize_config_dir(str(REPO / "conf"), version_base="1.3"):
        return compose("config", overrides=list(overrides))


def _hashed(cfg, stage: str) -> dict:
    s = registry()[stage]()
    return stage_config(cfg, s.config_keys, s.config_ignored(cfg))


@pytest.mark.parametrize("stage", ASKING)
def test_a_pddl_run_does_not_hash_the_grid_group(stage):
    cfg = _cfg("families=[bw_classic]")
    assert unused_groups(cfg) == ("grid", "scene")
    assert "grid" not in _hashed(cfg, stage) and "scene" not in _hashed(cfg, stage)
    assert _hashed(cfg, stage) == _hashed(_cfg("families=[bw_classic]", "grid.rules.max_steps=7"), stage)


@pytest.mark.parametrize("stage", ASKING)
def test_a_grid_run_hashes_it(stage):
    cfg = _cfg("families=[grid_room,bw_classic]")
    assert unused_groups(cfg) == ("scene",)
    assert _hashed(cfg, stage)["grid"]["rules"]["max_steps"] == 120
    assert _hashed(cfg, stage) != _hashed(_cfg("families=[grid_room,bw_classic]", "grid.rules.max_steps=7"), stage)


@pytest.mark.parametrize("stage", ASKING)
def test_a_scene_run_hashes_its_group_and_not_the_grid_one(stage):
    cfg = _cfg("families=[scene_house]")
    assert unused_groups(cfg) == ("grid",)
    assert "grid" not in _hashed(cfg, stage)
    assert _hashed(cfg, stage) != _hashed(_cfg("families=[scene_house]", "scene.explore_steps=7"), stage)


def test_an_experiment_is_composed_with_the_experiments_it_builds_on():
    # r2c_quickstart's game rules live in r2c_rooms, which it builds on; its own file sets the parts only
    quick, rooms = group_config("grid", experiment="r2c_quickstart"), group_config("grid", experiment="r2c_rooms")
    assert quick.rules == rooms.rules != group_config("grid").rules and quick.parts == ["selection"]
    quick = group_config("scene", {"max_calls": 3}, experiment="orionnav_quickstart")
    assert (quick.perception, quick.max_calls, quick.object_map_share) == ("noisy", 3, 0.25)
    assert group_config("scene").perception == "gt"


def test_an_unknown_experiment_or_a_bad_override_is_a_config_error():
    with pytest.raises(ConfigError, match="experiment=nope"):
        group_config("scene", experiment="nope")
    with pytest.raises(ConfigError, match="scene.step_budget"):
        group_config("scene", {"step_budget": 0.5})
