"""Scene queries: each scenario's target where §V puts it, every house reachable, and the dynamic query's changes."""

from __future__ import annotations

import pytest

from pipeline.kinds.scene.scenarios import make_scene_episode, room_of, shortest, target_cells, target_goals


@pytest.mark.parametrize("seed", range(6))
def test_each_scenario_puts_its_target_where_the_paper_does(seed):
    a, b, c = (make_scene_episode(seed, 14, sc) for sc in "ABC")
    start = room_of(a, a["agent"]["pos"])
    assert start in {room_of(a, cell) for cell in target_cells(a)}  # A: an instance in the start room
    assert start not in {room_of(b, cell) for cell in target_cells(b)}  # B: none in it
    assert target_cells(b)
    assert c["query"]["kind"] == "room"
    assert c["query"]["target"] not in (c["rooms"][start]["type"], "corridor")
    assert any(r["type"] == c["query"]["target"] for r in c["rooms"])
    for spec in (a, b, c):
        assert spec["shortest"] is not None and spec["shortest"] >= 0
        assert all(d["state"] != "locked" for d in spec["house"]["doors"])  # the agent opens no locked door


def test_the_dynamic_query_hides_its_target_from_the_house_and_keeps_it_reachable():
    specs = [make_scene_episode(seed, 16, "D") for seed in range(12)]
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


def test_the_same_seed_gives_the_same_query_and_a_bad_scenario_is_refused():
    assert make_scene_episode(3, 14, "B") == make_scene_episode(3, 14, "B")
    with pytest.raises(ValueError, match="scenario 'E' unknown"):
        make_scene_episode(3, 14, "E")


def test_a_single_room_has_no_long_range_query():
    with pytest.raises(ValueError):
        for seed in range(20):  # an 8x8 house is one room: no class is outside it, nor another room type
            make_scene_episode(seed, 8, "C")
