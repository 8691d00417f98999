"""Scene queries: each scenario's target where §V puts it, every house reachable, and the dynamic query's changes."""

from __future__ import annotations

import pytest
from kinds.scene.small_houses import SMALL

from pipeline.kinds.scene.scenarios import (
    SCAN_REACH,
    _objects,
    make_scene_episode,
    path_steps,
    room_of,
    shortest,
    shortest_path,
    target_cells,
    target_goals,
)


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4, 6])
def test_each_scenario_puts_its_target_where_the_paper_does(seed):
    a, b, c = (make_scene_episode(seed, 14, sc, **SMALL) for sc in "ABC")
    start = room_of(a, a["agent"]["pos"])
    assert start in {room_of(a, cell) for cell in target_cells(a)}  # A: an instance in the start room ...
    pos = a["agent"]["pos"]  # ... that the first scan can see
    assert min(max(abs(c - pos[0]), abs(r - pos[1])) for c, r in target_cells(a)) <= SCAN_REACH
    assert start not in {room_of(b, cell) for cell in target_cells(b)}  # B: none in it
    assert target_cells(b)
    assert c["query"]["kind"] == "room"
    assert c["query"]["target"] not in (c["rooms"][start]["type"], "corridor")
    assert any(r["type"] == c["query"]["target"] for r in c["rooms"])
    for spec in (a, b, c):
        assert spec["shortest"] is not None and spec["shortest"] >= 0
        assert all(d["state"] != "locked" for d in spec["house"]["doors"])  # the agent opens no locked door


def test_the_dynamic_query_hides_its_target_from_the_house_and_keeps_it_reachable():
    specs = [make_scene_episode(seed, 16, "prebuilt", **SMALL) for seed in range(12)]
    for spec in specs:
        hidden = spec["dynamic"]["hidden"]
        assert hidden["type"] == spec["query"]["target"]
        assert all(o["pos"] != hidden["pos"] for o in spec["house"]["objects"])  # not in the env mapped first
        assert hidden["room"] != room_of(spec, spec["agent"]["pos"])
        assert list(hidden["pos"]) in [list(c) for c in target_cells(spec)]
        door = spec["dynamic"]["lock_door"]
        if door is not None:  # locking it leaves a way round
            trial = {
                **spec,
                "house": {
                    **spec["house"],
                    "doors": [
                        {**d, "state": "locked" if d["pos"] == door else d["state"]} for d in spec["house"]["doors"]
                    ],
                },
            }
            assert shortest(trial, target_goals(spec)) is not None
    assert any(s["dynamic"]["lock_door"] for s in specs) and not all(s["dynamic"]["lock_door"] for s in specs)


def test_a_seed_whose_start_room_shows_nothing_at_first_has_no_short_range_query():
    with pytest.raises(ValueError, match="within the first scan"):
        make_scene_episode(5, 14, "A", **SMALL)


def test_the_scene_kinds_houses_are_larger_with_repeated_room_types_and_an_oracle_step_count():
    specs = [make_scene_episode(seed, size, "B") for seed, size in ((0, 25), (1, 28), (2, 32), (3, 30))]
    assert all(6 <= len(s["rooms"]) <= 11 for s in specs)
    assert any(len({r["type"] for r in s["rooms"]}) < len(s["rooms"]) for s in specs)  # a type twice
    for s in specs:
        path = shortest_path(s, target_goals(s))
        assert len(path) - 1 == s["shortest"] and s["oracle_steps"] == path_steps(s, path) >= s["shortest"]
    # a move a cell; a turn per quarter turn (the agent starts facing right, dir 0); a push per closed door
    spec = {"agent": {"pos": [1, 1], "dir": 0}, "house": {"doors": [{"pos": [2, 2], "state": "closed"}]}}
    assert path_steps(spec, [(1, 1), (2, 1), (2, 2), (2, 3)]) == 1 + (1 + 1 + 1) + 1
    assert path_steps(spec, [(1, 1), (0, 1)]) == 2 + 1  # an about-turn, then the move


def test_scratch_is_the_dynamic_target_without_a_map_or_a_change():
    s = make_scene_episode(4, 28, "scratch")
    assert s["query"]["kind"] == "object" and s["dynamic"] == {"hidden": None, "lock_door": None}
    (cells,) = [o["cells"] for o in _objects(s) if o["class"] == s["query"]["target"]]  # a class of its own
    assert room_of(s, cells[0]) != room_of(s, s["agent"]["pos"])


def test_the_same_seed_gives_the_same_query_and_a_bad_scenario_is_refused():
    assert make_scene_episode(3, 14, "B", **SMALL) == make_scene_episode(3, 14, "B", **SMALL)
    with pytest.raises(ValueError, match="scenario 'E' unknown"):
        make_scene_episode(3, 14, "E", **SMALL)


def test_a_single_room_has_no_long_range_query():
    with pytest.raises(ValueError):
        for seed in range(20):  # an 8x8 house is one room: no class is outside it, nor another room type
            make_scene_episode(seed, 8, "C", **SMALL)
