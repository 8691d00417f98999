"""The grid episode pictures: written as real PNGs, chosen deterministically, undrawable answers skipped with a note,
and the section linked from report.md and inlined in report.html."""

from __future__ import annotations

import matplotlib.image as mpimg
import numpy as np
import pytest

from pipeline.errors import ConfigError
from pipeline.kinds.grid import report_plot as grid_plot
from pipeline.report.build import Settings, render
from pipeline.report.inputs import from_summary
from pipeline.worlds.board import decode, encode
from report.grid_fixture import CLASSES, FULL, answer, answers, pddl_answer
from report.synthetic import records, summary

PNG = b"\x89PNG\r\n\x1a\n"


def _check_png(path) -> np.ndarray:
    data = path.read_bytes()
    assert data[:8] == PNG and len(data) > 1000
    img = mpimg.imread(path)
    assert img.shape[0] > 100 and img.shape[1] > 100
    assert float(img[..., :3].std()) > 0.01  # something was drawn, not a blank canvas
    return img


def test_writes_one_png_per_episode_first_problems_first(tmp_path):
    drawn = grid_plot.write_all(answers(), tmp_path, 2, 60)
    assert [f for f, _ in drawn.images] == ["grid_episode_1.png", "grid_episode_2.png"]
    assert "p1" in drawn.images[0][1] and "pick up the mug" in drawn.images[0][1]  # the first problem, then p2
    assert "p2" in drawn.images[1][1]
    assert drawn.notes == []
    for file, _ in drawn.images:
        _check_png(tmp_path / file)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["grid_episode_1.png", "grid_episode_2.png"]


def test_the_same_answers_draw_the_same_pictures(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir(), b.mkdir()
    shuffled = sorted(answers(), key=lambda x: x.model)  # rows in another order: the same problems are chosen
    grid_plot.write_all(answers(), a, 3, 60)
    grid_plot.write_all(shuffled, b, 3, 60, models=["sft", "random"])
    assert (a / "grid_episode_3.png").read_bytes() == (b / "grid_episode_3.png").read_bytes()


def test_an_earlier_reports_extra_pictures_are_removed(tmp_path):
    (tmp_path / "grid_episode_7.png").write_bytes(PNG)
    (tmp_path / "success_by_bin.png").write_bytes(PNG)  # not this module's
    grid_plot.write_all(answers(), tmp_path, 1, 60)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["grid_episode_1.png", "success_by_bin.png"]
    grid_plot.write_all(answers(), tmp_path, 0, 60)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["success_by_bin.png"]


def test_an_empty_trajectory_or_no_full_board_is_skipped_with_a_note(tmp_path):
    recs = [
        answer("sft", "p1", trajectory=[]),
        answer("random", "p1", full_board=None),  # p1: nothing to draw
        answer("sft", "p2", trajectory=[]),
        answer("random", "p2"),  # p2: one of two rows drawable
        answer("sft", "p3", full_board=["mug", "#Z"]),
        answer("random", "p3", trajectory=[[9, 9]]),
    ]
    drawn = grid_plot.write_all(recs, tmp_path, 3, 60)
    assert [f for f, _ in drawn.images] == ["grid_episode_1.png"] and "p2" in drawn.images[0][1]
    _check_png(tmp_path / "grid_episode_1.png")
    notes = " ".join(drawn.notes)
    assert "Episode p1 is not drawn" in notes and "no trajectory recorded" in notes
    assert "no full_board recorded" in notes
    assert "Episode p2, row sft: not drawn (no trajectory recorded)" in notes
    assert "Episode p3 is not drawn" in notes and "sft: its full_board does not decode" in notes
    assert "random: its trajectory leaves the 5x7 board at [9, 9]" in notes


def test_a_trajectory_off_the_board_is_a_note_not_a_crash(tmp_path):
    drawn = grid_plot.write_all([answer("sft", "p1", trajectory=[[4, 2], [9, 9]])], tmp_path, 1, 60)
    assert drawn.images == [] and "leaves the 5x7 board at [9, 9]" in drawn.notes[0]


def test_the_start_is_put_before_a_trajectory_without_it():
    p = grid_plot.panel(answer("sft", "p1", trajectory=[[4, 3], [4, 4]]))
    assert p.why is None and p.path == [(4, 2), (4, 3), (4, 4)]
    assert p.explored is not None and p.explored.size == FULL.size


def test_targets_named_by_the_instruction_or_recorded():
    board = decode(encode(FULL))
    assert grid_plot.targets(board, {"instruction": "open the red door"}) == ["red closed door"]
    assert grid_plot.targets(board, {"instruction": "pick up the mug"}) == ["mug"]
    assert grid_plot.targets(board, {"instruction": "go to the mugs"}) == []  # whole words only
    assert grid_plot.targets(board, {"instruction": "x", "target": "table"}) == ["table"]
    # Recorded targets (the spec's target_classes): a door found by its color whatever its state at the end.
    assert grid_plot.targets(board, {"targets": ["red locked door", "mug"]}) == ["mug", "red closed door"]
    assert grid_plot.targets(board, {"targets": ["blue locked door"]}) == []
    balls = decode(["ball|red ball", "AB"])
    assert grid_plot.targets(balls, {"instruction": "pick up the red ball"}) == ["red ball"]  # the most specific
    assert set(CLASSES) == set(board.classes)


@pytest.mark.parametrize("count", [-1, 1.5, True])
def test_a_bad_count_is_a_config_error(tmp_path, count):
    with pytest.raises(ConfigError, match="report.grid_episodes"):
        grid_plot.write_all(answers(), tmp_path, count, 60)


def _settings(grid_episodes: int = 3, **kw) -> Settings:
    return Settings(
        **{
            "title": "t",
            "digits": 2,
            "published": False,
            "plots": True,
            "html": True,
            "dpi": 60,
            "value_labels_max": 4,
            "config": {"grid_episodes": grid_episodes, "scene_episodes": 4},  # the kinds' keys of the report group
            **kw,
        }
    )


def _inputs():
    return from_summary(summary(records(new_fields=True)), "summary.json", "demo")


def test_render_adds_the_section_and_links_its_pictures(tmp_path):
    r = render(_inputs(), tmp_path, _settings(grid_episodes=2), answers=[pddl_answer(), *answers()])
    assert "## Grid navigation" in r.markdown
    assert "![Episode p1 (pick up the mug)" in r.markdown and "(grid_episode_2.png)" in r.markdown
    assert "grid_episode_3.png" not in r.markdown
    assert r.images["grid_episode_1"] == "grid_episode_1.png" and r.images["by_bin"] == "success_by_bin.png"
    assert r.html.count("data:image/png;base64,") == 3 + 2  # the three run-wide plots and the two episodes
    _check_png(tmp_path / "grid_episode_1.png")
    assert r.markdown.index("## Pictures") < r.markdown.index("## Grid navigation")
    assert r.results["grid"]["pictures"] == ["grid_episode_1.png", "grid_episode_2.png"]
    assert r.results["grid"]["models"]["random"]["overall"]["success_rate"] == 1 / 3


def test_pddl_only_reports_are_unchanged(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir(), b.mkdir()
    before = render(_inputs(), a, _settings())
    after = render(_inputs(), b, _settings(), answers=[pddl_answer(), pddl_answer("base")])
    assert after.markdown == before.markdown and "Grid navigation" not in after.markdown
    assert after.results == before.results and "grid" not in after.results
    assert not list(b.glob("grid_episode_*.png")) and not any(k.startswith("grid") for k in after.images)


def test_plots_off_keeps_the_tables_and_draws_nothing(tmp_path):
    r = render(_inputs(), tmp_path, _settings(plots=False), answers=answers())
    assert "### All grid episodes" in r.markdown and "Grid episodes drawn" not in r.markdown
    assert not list(tmp_path.glob("*.png"))


def test_greyed_runs_cover_exactly_the_unexplored_cells():
    mask = np.array([[1, 1, 0, 1], [0, 0, 0, 0], [0, 1, 1, 1]], dtype=bool)
    covered = np.zeros_like(mask)
    boxes = grid_plot._runs(mask)
    for box in boxes:  # a box's corner (y - 0.5, x - 0.5) of its first cell [x, y], as the panels draw cells
        x, y = int(box.get_y() + 0.5), int(box.get_x() + 0.5)
        covered[x - 1, y - 1 : y - 1 + int(box.get_width())] = True
    assert len(boxes) == 3 and (covered == mask).all()
