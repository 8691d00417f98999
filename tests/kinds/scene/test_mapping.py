"""Semantic object mapping: detections from MiniGrid views, DBSCAN association by size class, forgetting, the grid."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("sklearn")

from pipeline.errors import ConfigError
from pipeline.kinds.scene.mapping import (
    FREE,
    OCCUPIED,
    UNKNOWN,
    Detection,
    Instance,
    ObjectMap,
    door_mask,
    occupancy,
    size_class,
    true_object_map,
    true_occupancy,
)
from pipeline.worlds.semantic_map import SemanticMap


def dets(cls: str, *cells) -> list[Detection]:
    return [Detection(cls, c) for c in cells]


def ids(omap: ObjectMap) -> list[str]:
    return [i.id for i in omap.instances()]


def test_size_classes_follow_the_vocabulary():
    assert size_class("table") == size_class("bed") == "large"
    assert size_class("mug") == size_class("book") == "small"
    assert size_class("red ball") == size_class("yellow key") == "other"
    assert size_class("widget") == "other"  # a name outside the vocabulary


def test_a_table_seen_piece_by_piece_over_frames_is_one_instance():
    omap = ObjectMap()
    assert omap.observe(dets("table", (3, 3), (4, 3)), step=0) == ["table-1"]
    assert omap.observe(dets("table", (3, 4)), step=1) == []  # another piece of it, a frame later
    assert omap.observe(dets("table", (3, 3), (4, 3), (3, 4), (4, 4)), step=2) == []
    (table,) = omap.instances()
    assert table.id == "table-1" and table.cells == {(3, 3), (4, 3), (3, 4), (4, 4)}
    assert (table.first_seen, table.last_seen) == (0, 2)
    assert table.location == (3.5, 3.5)


def test_two_tables_far_apart_are_table_1_and_table_2():
    omap = ObjectMap()
    new = omap.observe(dets("table", (10, 2), (11, 2), (2, 8), (3, 8)), step=0)
    assert new == ["table-1", "table-2"]  # numbered in reading order (row, col) of the clusters
    assert omap.get("table-1").cells == {(10, 2), (11, 2)} and omap.get("table-2").cells == {(2, 8), (3, 8)}
    # a later frame sees the second table only: it keeps its id, no third table
    assert omap.observe(dets("table", (2, 9)), step=1) == []
    assert omap.get("table-2").cells == {(2, 8), (3, 8), (2, 9)} and omap.get("table-2").last_seen == 1
    assert omap.get("table-1").last_seen == 0
    # a third, again far away
    assert omap.observe(dets("table", (12, 12)), step=2) == ["table-3"]
    assert ids(omap) == ["table-1", "table-2", "table-3"]


def test_the_radius_depends_on_the_size_class():
    omap = ObjectMap()
    # two mugs side by side (1 cell apart): eps 0.5 keeps them apart
    assert omap.observe(dets("mug", (2, 2), (3, 2)), step=0) == ["mug-1", "mug-2"]
    assert omap.observe(dets("mug", (2, 2), (3, 2)), step=1) == []  # seen again: the same two
    # two red balls 1 cell apart: eps 1.0 makes them one; 2 apart stay two
    assert omap.observe(dets("red ball", (6, 6), (7, 6), (9, 6)), step=0) == ["red ball-1", "red ball-2"]
    assert omap.get("red ball-1").cells == {(6, 6), (7, 6)}
    # furniture 2 cells apart (eps 2.0) is one piece; a smaller radius splits it
    assert ObjectMap().observe(dets("sofa", (1, 1), (3, 1)), step=0) == ["sofa-1"]
    assert ObjectMap({"large": 1.5}).observe(dets("sofa", (1, 1), (3, 1)), step=0) == ["sofa-1", "sofa-2"]
    # classes never mix: a mug on the table's cells is its own instance
    omap = ObjectMap()
    assert omap.observe(dets("table", (5, 5)) + dets("plate", (5, 6)), step=0) == ["plate-1", "table-1"]


def test_a_detection_bridging_two_instances_keeps_only_the_lowest_id():
    omap = ObjectMap()
    assert omap.observe(dets("counter", (0, 0), (6, 0)), step=0) == ["counter-1", "counter-2"]
    # the part between them comes into view: one cluster; "only one map object is retained"
    assert omap.observe(dets("counter", (2, 0), (4, 0)), step=3) == []
    assert ids(omap) == ["counter-1"]
    assert omap.get("counter-1").cells == {(0, 0), (2, 0), (4, 0), (6, 0)}
    assert omap.get("counter-2") is None
    assert omap.observe(dets("counter", (0, 9)), step=4) == ["counter-3"]  # ids are never reused


def test_a_removed_object_disappears_and_seen_empty_cells_are_dropped():
    omap = ObjectMap()
    omap.observe(dets("mug", (5, 5)) + dets("table", (1, 1), (2, 1)), step=0)
    # a frame that sees the mug's cell empty and one of the table's cells empty
    omap.observe([], seen={(5, 5), (5, 6), (2, 1)}, step=1)
    assert omap.get("mug-1") is None and "mug-1" not in omap
    assert omap.get("table-1").cells == {(1, 1)}  # the unseen cell stays
    # a cell that holds another class now loses the old one
    omap.observe(dets("plate", (1, 1)), seen={(1, 1)}, step=2)
    assert omap.get("table-1") is None and ids(omap) == ["plate-1"]
    # a mug put back is a new instance: mug-2
    assert omap.observe(dets("mug", (5, 5)), seen={(5, 5)}, step=3) == ["mug-2"]


def test_an_object_moved_within_its_radius_keeps_its_id():
    omap = ObjectMap()
    omap.observe(dets("sofa", (3, 3), (4, 3)), step=0)
    # the sofa is now one row down: the frame sees its old cells empty and the new ones
    omap.observe(dets("sofa", (3, 4), (4, 4)), seen={(3, 3), (4, 3), (3, 4), (4, 4)}, step=1)
    assert ids(omap) == ["sofa-1"] and omap.get("sofa-1").cells == {(3, 4), (4, 4)}


def test_instances_are_listed_in_id_order():
    omap = ObjectMap()
    for k in range(11):
        omap.observe(dets("book", (3 * k, 0)), step=k)
    omap.observe(dets("apple", (0, 5)), step=11)
    listed = ids(omap)
    assert listed[0] == "apple-1" and listed[1:4] == ["book-1", "book-2", "book-3"] and listed[-1] == "book-11"


def test_skipping_dbscan_on_frames_that_only_re_see_known_cells_changes_nothing():
    import random

    rng = random.Random(0)
    objects = {
        "table": [(2, 2), (3, 2), (2, 3), (3, 3)],
        "sofa": [(7, 1), (8, 1), (9, 1)],
        "mug": [(4, 4)],
        "red ball": [(6, 6)],
    }
    fast, slow = ObjectMap(), ObjectMap(shortcut=False)
    for step in range(60):
        if step % 10 == 0:  # things move now and then
            objects["mug"] = [(rng.randrange(10), rng.randrange(8))]
            objects["red ball"] = [(rng.randrange(10), rng.randrange(8))]
        seen = {(rng.randrange(10), rng.randrange(8)) for _ in range(20)}
        frame = [Detection(cls, c) for cls, cells in objects.items() for c in cells if c in seen]
        assert fast.observe(frame, seen, step) == slow.observe(frame, seen, step)
        assert fast.to_data() == slow.to_data()
    assert len(fast) >= 3


def test_round_trip_and_bad_data():
    omap = ObjectMap({"small": 0.75})
    omap.observe(dets("table", (1, 1), (2, 1)) + dets("mug", (5, 5), (8, 8)), step=2)
    omap.observe([], seen={(8, 8)}, step=3)  # mug-2 gone: the next mug is mug-3 after the round trip too
    back = ObjectMap.from_data(omap.to_data())
    assert back.to_data() == omap.to_data() and back.eps["small"] == 0.75
    assert back.observe(dets("mug", (12, 12)), step=4) == ["mug-3"]
    with pytest.raises(ValueError, match="instances"):
        ObjectMap.from_data({"eps": {}})
    with pytest.raises(ValueError, match="table-1"):
        ObjectMap.from_data({"instances": [{"id": "table-1", "cls": "mug", "cells": [[1, 1]]}]})
    with pytest.raises(ValueError, match="cells"):
        ObjectMap.from_data({"instances": [{"id": "mug-1", "cls": "mug"}]})


def test_eps_config_is_checked():
    assert ObjectMap().eps == {"large": 2.0, "small": 0.5, "other": 1.0}
    with pytest.raises(ConfigError, match=r"scene\.mapping\.eps\.huge"):
        ObjectMap({"huge": 3})
    with pytest.raises(ConfigError, match=r"scene\.mapping\.eps\.small"):
        ObjectMap({"small": -1})
    with pytest.raises(ConfigError, match=r"scene\.mapping\.eps"):
        ObjectMap([2.0])
    with pytest.raises(ValueError, match="no cells"):
        _ = Instance("mug-1", "mug").location


def test_occupancy_and_doors_from_a_hand_made_semantic_map():
    smap = SemanticMap(4, 3)
    smap.explored[:, :3] = True  # column 3 never seen
    smap.obstacle[0, :] = True
    for name, cell in (
        ("table", (1, 1)),
        ("red open door", (0, 1)),
        ("blue closed door", (2, 1)),
        ("green locked door", (0, 2)),
    ):
        k = smap.class_index(name)  # grows smap.channels: index it after
        smap.channels[k][cell[1], cell[0]] = True
    occ = occupancy(smap)
    assert occ.dtype == np.int8 and occ.shape == (3, 4)
    expected = np.array(
        [[OCCUPIED, OCCUPIED, OCCUPIED, UNKNOWN], [FREE, OCCUPIED, FREE, UNKNOWN], [OCCUPIED, FREE, FREE, UNKNOWN]]
    )
    np.testing.assert_array_equal(occ, expected)
    np.testing.assert_array_equal(door_mask(smap), [[0, 0, 0, 0], [1, 0, 1, 0], [1, 0, 0, 0]])
    big = SemanticMap(4, 3, scale=2)  # a finer map reads back at one value per cell
    big.explored[:] = True
    k = big.class_index("table")
    big.channels[k][2:4, 2:4] = True
    assert occupancy(big)[1, 1] == OCCUPIED and (occupancy(big) == OCCUPIED).sum() == 1


# ---- on a real house -------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def house():
    pytest.importorskip("minigrid")
    from pipeline.worlds import houses

    spec = houses.generate_house(3, 16, "goto")
    env = houses.make_env(spec)
    env.reset(seed=0)
    return spec, env


def test_detections_from_a_real_minigrid_observation(house):
    from pipeline.kinds.scene.mapping import detections, view_cells
    from pipeline.worlds.houses import full_objects

    spec, env = house
    truth = {tuple(c): o["class"] for o in full_objects(spec) for c in o["cells"]}
    omap, smap = ObjectMap(), SemanticMap(*spec["size"])
    seen_all, found = set(), []
    env.reset(seed=0)
    for step in range(4):  # a 360° scan
        obs = env.gen_obs()
        frame = detections(obs["image"], env.agent_pos, env.agent_dir)
        seen = view_cells(obs["image"], env.agent_pos, env.agent_dir, size=spec["size"])
        smap.update(obs["image"], env.agent_pos, env.agent_dir)
        found += frame
        seen_all |= seen
        omap.observe(frame, seen, step)
        env.step(env.actions.left)
    assert found, "the agent sees some object from its start"
    for d in found:  # every detection is an object of the house, at its cell, never a door
        assert truth[d.cell] == d.cls and "door" not in d.cls
    # exactly the object cells the semantic map saw (same view transform): none missed
    named = {
        (int(c), int(r))
        for k, name in enumerate(smap.classes)
        if "door" not in name
        for r, c in zip(*np.nonzero(smap.channels[k]), strict=False)
    }
    assert {d.cell for d in found} == named
    assert seen_all == {(int(c), int(r)) for r, c in zip(*np.nonzero(smap.explored), strict=False)}
    # the instances are the true objects seen, one each
    true_ids = {o["class"] for o in full_objects(spec) if set(map(tuple, o["cells"])) & {d.cell for d in found}}
    assert sorted(i.cls for i in omap.instances()) == sorted(true_ids)


def test_the_true_map_matches_a_fully_seen_env(house):
    from pipeline.worlds.semantic_map import full_map

    spec, env = house
    occ, doors = true_occupancy(spec)
    smap = full_map(env)
    np.testing.assert_array_equal(occ, occupancy(smap))
    np.testing.assert_array_equal(doors, door_mask(smap))
    omap = true_object_map(spec)
    assert len(omap) == len(spec["house"]["furniture"]) + len(spec["house"]["objects"])
    assert omap.get("table-1").cells == {(8, 9), (8, 10), (9, 9), (9, 10)}
