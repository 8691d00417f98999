"""The scene episode pictures: real PNGs, one per query with a panel per row, the scenarios taken in turn,
undrawable answers skipped with a note, nothing for non-scene answers."""

from __future__ import annotations

import matplotlib.image as mpimg
import numpy as np
import pytest

from pipeline.errors import ConfigError
from pipeline.kinds.scene import report as scene
from pipeline.kinds.scene import report_plot as scene_plot
from pipeline.report.document import Image, to_markdown
from report.grid_fixture import answers as grid_answers
from report.grid_fixture import pddl_answer
from report.scene_fixture import answer, answers

PNG = b"\x89PNG\r\n\x1a\n"


def _check_png(path) -> np.ndarray:
    data = path.read_bytes()
    assert data[:8] == PNG and len(data) > 1000
    img = mpimg.imread(path)
    assert img.shape[0] > 100 and img.shape[1] > 100
    assert float(img[..., :3].std()) > 0.01  # something was drawn, not a blank canvas
    return img


def test_occupancy_rows_decode_to_codes():
    occ = scene_plot.occupancy(["#?#", "#.#"])
    assert occ.dtype == np.int8 and occ.shape == (2, 3)
    assert occ.tolist() == [[1, -1, 1], [1, 0, 1]]
    with pytest.raises(ValueError, match="unexpected characters 'x'"):
        scene_plot.occupancy(["#x#"])
    with pytest.raises(ValueError, match="one non-zero length"):
        scene_plot.occupancy(["###", "#."])
    with pytest.raises(ValueError, match="non-empty list"):
        scene_plot.occupancy("###")


def test_a_small_episode_is_drawn_as_a_png(tmp_path):
    drawn = scene_plot.write_all([answer("sft", "a1")], tmp_path, 3, 60)
    assert [f for f, _ in drawn.images] == ["scene_episode_1.png"] and drawn.notes == []
    assert "a1" in drawn.images[0][1] and "scenario A" in drawn.images[0][1] and "find a mug" in drawn.images[0][1]
    img = _check_png(tmp_path / "scene_episode_1.png")
    # The found kitchen region's colour (tab10 blue, blended over free cells) is in the picture.
    blue = np.array(scene_plot._palette(["kitchen"])["kitchen"])
    blended = scene_plot.REGION_ALPHA * blue + (1 - scene_plot.REGION_ALPHA) * np.array(scene_plot.RGB[0])
    assert (np.abs(img[..., :3] - blended).max(axis=-1) < 0.03).sum() > 50


def test_the_panel_reads_the_documented_metrics():
    p = scene_plot.panel(answer("sft", "a1"))
    assert p.why is None and p.occ.shape == (5, 9)
    assert p.regions[0][1] == "kitchen" and p.regions[1][1] is None and (1, 1) in p.regions[0][0]
    assert p.rooms == [("kitchen", (0, 0, 4, 4)), ("bedroom", (4, 0, 8, 4))]
    assert p.target_rooms == []  # an object query: its target is cells
    room_query = scene_plot.panel(answer("sft", "c1", targets=[]))
    assert room_query.target_rooms == [(4, 0, 8, 4)]  # "find a bedroom": the true bedroom outlined as the target
    relabelled = scene_plot.panel(answer("sft", "a1", region_labels=["room", "bedroom"]))
    assert [label for _, label in relabelled.regions] == [None, "bedroom"]  # the kind's "room": unlabelled
    assert p.frontiers == [(6.5, 3.0)] and p.targets == [(3, 1)] and p.path[0] == (1, 2)


def test_one_picture_per_query_taking_the_scenarios_in_turn(tmp_path):
    drawn = scene_plot.write_all(answers(), tmp_path, 4, 50, models=["planner", "sft", "frontier_search"])
    # a1 (A), b1 (B), c1 (C), then the second of A and B: a2
    assert [alt.split(",")[0] for _, alt in drawn.images] == ["Episode a1", "Episode b1", "Episode c1", "Episode a2"]
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"scene_episode_{i}.png" for i in (1, 2, 3, 4)]
    panels = scene_plot.episodes(scene.scene_answers(answers()), ["sft", "planner"])
    assert [p.model for p in panels["a1"]] == ["sft", "planner"]  # a panel per row asked, in that order


def test_undrawable_answers_are_skipped_with_a_note(tmp_path):
    recs = [
        answer("sft", "a1", occupancy=None),
        answer("planner", "a1", trajectory=[[99, 0]]),
        answer("sft", "b1", occupancy=["#?", "#"]),
        answer("planner", "b1"),
    ]
    drawn = scene_plot.write_all(recs, tmp_path, 5, 50)
    assert [f for f, _ in drawn.images] == ["scene_episode_1.png"] and "b1" in drawn.images[0][1]
    assert any(
        "Episode a1 is not drawn" in n and "no occupancy map recorded" in n and "outside the 9x5 map" in n
        for n in drawn.notes
    )
    assert any(n.startswith("Episode b1, row sft: not drawn") and "one non-zero length" in n for n in drawn.notes)
    assert scene_plot.panel(answer("sft", "a1", size=[7, 5])).why == "its occupancy map is 9x5 but its size is 7x5"
    assert "trajectory" in scene_plot.panel(answer("sft", "a1", trajectory=[[1, 2.5]])).why


def test_nothing_for_non_scene_answers_and_stale_pictures_removed(tmp_path):
    (tmp_path / "scene_episode_9.png").write_bytes(PNG)
    (tmp_path / "grid_episode_1.png").write_bytes(PNG)  # not this module's
    drawn = scene_plot.write_all(grid_answers() + [pddl_answer()], tmp_path, 3, 50)
    assert drawn.images == [] and drawn.notes == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["grid_episode_1.png"]


def test_the_count_is_checked():
    with pytest.raises(ConfigError, match="report.scene_episodes"):
        scene_plot.write_all(answers(), None, -1, 50)


def test_the_section_shows_the_pictures(tmp_path):
    drawn = scene_plot.write_all(answers(), tmp_path, 1, 50)
    blocks = scene.section(answers(), 2, pictures=drawn)
    assert [b.file for b in blocks if isinstance(b, Image)] == ["scene_episode_1.png"]
    assert "## Scene-graph object search" in to_markdown(blocks) and "### Scene episodes drawn" in to_markdown(blocks)
