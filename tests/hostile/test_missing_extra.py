"""Without the grid extra (issue 30): a grid or scene family is exit 2 naming minigrid and how to install it,
before any draw; the generators import minigrid only when they draw, so the old hint never fired (exit 3,
ModuleNotFoundError mid-draw)."""

from __future__ import annotations

import importlib.util

import pytest
from support.pipeline_run import config

from pipeline import runner
from pipeline.errors import ConfigError

REAL_FIND_SPEC = importlib.util.find_spec


@pytest.mark.parametrize("family", ["grid_room", "scene_house"])
def test_an_embodied_family_without_minigrid_is_a_config_error_naming_the_extra(tmp_path, monkeypatch, family):
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda name, *a: None if name == "minigrid" else REAL_FIND_SPEC(name, *a)
    )
    with pytest.raises(ConfigError) as err:
        runner.run(config(tmp_path, "stage=sample_problems", f"families=[{family}]", "run=demo"))
    message = str(err.value)
    assert f"family {family}: its generator needs the minigrid package" in message and "'.[grid]'" in message
    assert not (tmp_path / "demo" / "sample_problems" / "problems.jsonl").exists()
