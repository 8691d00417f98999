"""The embodied kinds' perception, board and budget keys: a bad value is one line naming the key, before any stage."""

from __future__ import annotations

import pytest
from support.pipeline_run import config

from pipeline.config import check_schema


@pytest.mark.parametrize(
    ("override", "said"),
    [
        ("grid.perception=lidar", "grid.perception='lidar': expected one of gt, noisy"),
        ("grid.noise.miss_far=2", "grid.noise.miss_far=2: expected a number in [0, 1]"),
        ("grid.unexplored=maybe", "grid.unexplored='maybe': expected one of all, edge, none"),
        ("grid.rules.max_steps=0", "grid.rules.max_steps=0: expected a whole number >= 1"),
        ("scene.perception=camera", "scene.perception='camera': expected one of gt, noisy"),
        ("scene.noise.jitter=-0.1", "scene.noise.jitter=-0.1: expected a number in [0, 1]"),
        ("scene.step_budget=0.5", "scene.step_budget=0.5: expected a number >= 1"),
        ("scene.min_steps=0", "scene.min_steps=0: expected a whole number >= 1"),
        ("scene.search_ratio=-1", "scene.search_ratio=-1: expected a number >= 0"),
        ("scene.object_map_share=1.5", "scene.object_map_share=1.5: expected a number in [0, 1]"),
        ("scene.mapping.forget_after=0", "scene.mapping.forget_after=0: expected a whole number >= 1"),
        ("scene.time.call_s=-2", "scene.time.call_s=-2: expected a number >= 0"),
    ],
)
def test_a_bad_value_of_a_new_key_is_one_line_naming_it(tmp_path, override, said):
    assert check_schema(config(tmp_path, "experiment=r2c_quickstart", override)) == [said]
