"""Noisy perception: zero rates change nothing, full rates miss or invent everything, draws are seeded, and the
grid session builds its map from the noisy frames only when grid.perception=noisy."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

pytest.importorskip("minigrid")

from pipeline.kinds.grid.session import GridSession
from pipeline.kinds.groups import group_config
from pipeline.worlds.houses import generate_house, make_env
from pipeline.worlds.perception import Perception

GRID = group_config("grid", {"subgoals": "truth"})
ZERO = replace(GRID.noise, miss_near=0.0, miss_far=0.0, confusion=0.0, false_positive=0.0)


def _frame(seed: int = 4):
    env = make_env(generate_house(seed, 12, "pickup"), agent_view_size=7)
    obs, _ = env.reset(seed=seed)
    return obs["image"]


def _objects(image, p: Perception) -> int:
    t = image[:, :, 0]
    return int(sum(int(v) not in p._structure for v in t.ravel()))


def test_zero_rates_leave_the_frame_as_it_is_and_full_miss_rates_see_no_object():
    image = _frame()
    clean = Perception(ZERO, "a")
    assert np.array_equal(clean.observe(image), image)
    blind = Perception(replace(ZERO, miss_near=1.0, miss_far=1.0), "a")
    seen = blind.observe(image)
    assert _objects(image, blind) > 0 and _objects(seen, blind) == 0
    assert np.array_equal(seen[:, :, 0] == 2, image[:, :, 0] == 2)  # walls are geometry: never noised


def test_false_positives_and_confusion_change_classes_and_are_seeded():
    image = _frame()
    ghosts = Perception(replace(ZERO, false_positive=1.0), "a")
    out = ghosts.observe(image)
    empty = image[:, :, 0] == 1
    empty[image.shape[0] // 2, image.shape[0] - 1] = False  # the agent's own cell is never noised
    assert (out[:, :, 0][empty] != 1).all()
    confused = Perception(replace(ZERO, confusion=1.0), "a").observe(image)
    objects = np.array([[int(v) not in ghosts._structure for v in row] for row in image[:, :, 0]])
    assert objects.any() and (confused[objects] != image[objects]).any(axis=-1).all()
    noisy = group_config("grid").noise
    assert np.array_equal(Perception(noisy, "s").observe(image), Perception(noisy, "s").observe(image))


def test_the_session_maps_noisy_frames_only_with_perception_noisy():
    spec = generate_house(4, 12, "pickup")
    gt = GridSession(spec, GRID)
    same = GridSession(spec, replace(GRID, perception="noisy", noise=ZERO))
    assert gt.perception is None and same.perception is not None
    assert gt.board() == same.board()  # zero rates: the ground-truth board
    blind = GridSession(spec, replace(GRID, perception="noisy", noise=replace(ZERO, miss_near=1.0, miss_far=1.0)))
    gt_all, blind_all = gt._m2c(gt.smap, "all"), blind._m2c(blind.smap, "all")
    assert len(gt_all.classes) > len(blind_all.classes)  # objects seen without noise, none with every one missed
