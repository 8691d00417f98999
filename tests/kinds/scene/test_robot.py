"""The robot in real generated houses: scans, A* goto across doors, frontier exploration, scenario D, ground truth."""

import random

import numpy as np
import pytest
from kinds.scene.small_houses import SMALL

from pipeline.errors import ConfigError
from pipeline.kinds.groups import group_config
from pipeline.kinds.scene.frontiers import find_frontiers
from pipeline.kinds.scene.mapping import FREE, OCCUPIED, UNKNOWN
from pipeline.kinds.scene.navigation import approach_cells
from pipeline.kinds.scene.robot import Robot
from pipeline.kinds.scene.scenarios import make_scene_episode

# Size 12, seed 1: a bathroom (top, the agent at (5, 5)) and a kitchen (bottom) joined by a closed door at (3, 6);
# the kitchen's shelf stands at (1, 9)-(2, 9), its tv stand at (8, 7)-(8, 8); scenario prebuilt hides a plate at
# (5, 9).
DOOR, SHELF, TV = (3, 6), {(1, 9), (2, 9)}, {(8, 7), (8, 8)}
SCENE = group_config("scene")


@pytest.fixture(scope="module")
def spec_b():
    return make_scene_episode(1, 12, "B", **SMALL)


@pytest.fixture(scope="module")
def spec_d():
    return make_scene_episode(1, 12, "prebuilt", **SMALL)


def known(robot) -> int:
    return int((robot.occupancy() != UNKNOWN).sum())


def test_a_scan_turns_full_circle_and_updates_the_map(spec_b):
    r = Robot(spec_b, SCENE)
    before, heading = known(r), r.grid_env.agent_dir
    r.scan()
    assert r.steps == 4 and r.grid_env.agent_dir == heading and r.path_length == 0
    assert known(r) > before
    assert {i.cls for i in r.objects.instances()} >= {"desk", "laptop"}  # the desk and laptop right beside it


def test_goto_reaches_an_approach_cell_through_a_closed_door(spec_b):
    r = Robot(spec_b, SCENE)
    r.prebuilt_map()
    goals = approach_cells(r.occupancy(), SHELF)
    assert r.goto(goals, label="shelf-1") is None
    assert r.agent in goals and DOOR in r.trajectory
    assert r.grid_env.grid.get(*DOOR).is_open  # toggled on the way
    assert r.path_length == len(r.trajectory) - 1 and r.steps > r.path_length
    assert r.target_visible({"kind": "object", "target": "shelf"})


def test_goto_without_a_known_path_logs_no_path(spec_b):
    r = Robot(spec_b, SCENE)
    assert r.goto({(9, 10)}, label="kitchen-1") == "no path to kitchen-1"  # never seen: no free cell to plan over
    assert r.steps == 0


def test_walk_follows_a_given_path(spec_b):
    r = Robot(spec_b, SCENE)
    r.prebuilt_map()
    path = [(5, 5), (4, 5), (3, 5), (2, 5)]
    assert r.walk(path) is None
    assert r.agent == (2, 5) and r.trajectory == path


def test_explore_grows_the_explored_area_within_its_time_box(spec_b):
    r = Robot(spec_b, SCENE)
    before = known(r)
    assert r.explore(30, random.Random(0)) is None
    assert r.steps == 30  # the time box is used up, never overrun
    assert known(r) > before + 10
    assert r.frontiers and all(f.cells for f in r.frontiers)


def test_explore_long_enough_maps_the_whole_house(spec_b):
    r = Robot(spec_b, SCENE)
    r.explore(250, random.Random(0))
    assert find_frontiers(r.occupancy(), r.agent) == []
    assert (r.occupancy() != UNKNOWN).all()
    assert {i.cls for i in r.objects.instances()} >= {"shelf", "table", "bathtub", "counter"}


def test_explore_blacklists_an_unreachable_frontier_then_takes_random_goals(spec_b):
    r = Robot(spec_b, SCENE)
    r.prebuilt_map()
    # The map (not the house) gets a walled-in free cell F = (9, 10) whose only unknown neighbour U = (10, 10) is the
    # only frontier: no path reaches it, so it is blacklisted and the robot walks to random goals instead.
    wall = np.array([[2, 5, 0]])  # minigrid's grey wall
    for c, rr in ((8, 10), (9, 9), (10, 9)):
        r.smap.write(np.array([c]), np.array([rr]), wall)
    r.smap.explored[10, 10] = r.smap.obstacle[10, 10] = False
    r.smap.channels[:, 10, 10] = False
    r.map_changed()
    assert [f.cells for f in find_frontiers(r.occupancy(), r.agent)] == [{(10, 10)}]
    assert r.explore(12, random.Random(1)) is None
    assert r.blacklisted == 1 and (10, 10) in r.blacklist.cells
    assert r.path_length > 0 and r.agent != (9, 10)


def test_explore_on_a_complete_map_walks_to_random_free_goals(spec_b):
    r = Robot(spec_b, SCENE)
    r.prebuilt_map()
    assert r.explore(10, random.Random(0)) is None
    assert r.frontiers == [] and r.blacklisted == 0
    assert r.steps == 10 and r.path_length > 0


def test_the_prebuilt_map_is_stale_until_seen(spec_d):
    r = Robot(spec_d, SCENE)
    plant = tuple(spec_d["dynamic"]["hidden"]["pos"])
    assert plant == (5, 9) and r.grid_env.grid.get(*plant) is None  # not in the house before mapping
    r.prebuilt_map()
    assert r.occupancy()[plant[1], plant[0]] == FREE and (r.occupancy() != UNKNOWN).all()
    assert {i.cls for i in r.objects.instances()} >= {"shelf", "tv stand", "bathtub"}
    r.apply()
    assert r.grid_env.grid.get(*plant).type == "plate"  # in the house now ...
    assert r.occupancy()[plant[1], plant[0]] == FREE  # ... but not in the map
    assert "plate" not in {i.cls for i in r.objects.instances()}
    assert not r.target_visible(spec_d["query"])
    assert r.goto(approach_cells(r.occupancy(), SHELF), label="shelf-1") is None
    assert r.occupancy()[plant[1], plant[0]] == OCCUPIED  # seen on the way
    assert any(i.cls == "plate" and plant in i.cells for i in r.objects.instances())
    assert not r.target_visible(spec_d["query"])  # seen from afar: not within the visibility radius yet
    assert r.goto(approach_cells(r.occupancy(), {plant}), label="plate-1") is None
    assert r.target_visible(spec_d["query"]) and r.sees(plant) and not r.sees(plant, radius=0)


def test_a_door_locked_after_mapping_is_found_and_reported(spec_b):
    r = Robot(spec_b, SCENE)
    r.prebuilt_map()
    r.apply({"hidden": None, "lock_door": list(DOOR)})
    assert r.occupancy()[DOOR[1], DOOR[0]] == FREE  # stale: the map still has it closed
    log = r.goto(approach_cells(r.occupancy(), SHELF), label="shelf-1")
    assert log == "no path to shelf-1"
    assert r.occupancy()[DOOR[1], DOOR[0]] == OCCUPIED  # seen locked
    assert r.agent[1] < DOOR[1]  # still in the bathroom


def test_apply_refuses_a_bad_dynamic(spec_b):
    r = Robot(spec_b, SCENE)
    with pytest.raises(ValueError, match="no door"):
        r.apply({"lock_door": [5, 3]})
    with pytest.raises(ValueError, match="not empty floor"):
        r.apply({"hidden": {"type": "plant", "color": "green", "pos": [6, 4]}})  # the desk is there


def test_target_visible_is_the_ground_truth_within_radius_and_sight():
    spec = make_scene_episode(2, 12, "A", **SMALL)  # a kitchen (left) and an office (right, the agent at (7, 7))
    r = Robot(spec, SCENE)
    assert r.agent == (7, 7)
    assert r.target_visible({"kind": "object", "target": "laptop"})  # at (8, 6): one cell away
    assert not r.target_visible({"kind": "object", "target": "laptop"}, radius=0)
    assert r.target_visible({"kind": "object", "target": "plant"}, radius=2)  # (8, 5): over the desk and laptop
    assert not r.target_visible({"kind": "object", "target": "plate"}, radius=5)  # (3, 5): behind the wall
    assert not r.target_visible({"kind": "object", "target": "apple"}, radius=2)  # (7, 10): too far
    assert r.target_visible({"kind": "room", "target": "office"})
    assert not r.target_visible({"kind": "room", "target": "kitchen"})


@pytest.mark.parametrize(
    "key, value",
    [("view_size", 4), ("explore_steps", 0), ("frontier_score", "far"), ("alpha", "big"), ("visibility", -1)],
)
def test_bad_settings_name_the_key(key, value):
    with pytest.raises(ConfigError, match=f"scene.{key}"):
        group_config("scene", {key: value})


def test_explore_stops_when_until_turns_true_and_is_seeded(spec_b):
    r = Robot(spec_b, SCENE)
    assert r.explore(200, random.Random(0), until=lambda: r.steps >= 7) is None
    assert 7 <= r.steps <= 10  # asked before every move (a move is at most 2 turns, a toggle and a step)
    a, b = Robot(spec_b, SCENE), Robot(spec_b, SCENE)
    a.explore(40, random.Random(3))
    b.explore(40, random.Random(3))
    assert a.trajectory == b.trajectory


def test_the_frontier_rule_reaches_the_robot(spec_b):
    near, far = Robot(spec_b, SCENE), Robot(spec_b, group_config("scene", {"frontier_score": "printed"}))
    near.explore(15, random.Random(0))
    far.explore(15, random.Random(0))
    assert near.trajectory != far.trajectory
    assert near.scene.frontier_score == "intent" and far.scene.alpha == 2.5


def test_explore_with_nothing_to_do_says_so(spec_b):
    r = Robot(spec_b, SCENE)
    r.prebuilt_map()
    c, rr = r.agent
    for n in ((c + 1, rr), (c - 1, rr), (c, rr + 1), (c, rr - 1)):  # the map walls the agent in: nowhere to go
        r.smap.write(np.array([n[0]]), np.array([n[1]]), np.array([[2, 5, 0]]))
    r.map_changed()
    assert r.explore(10, random.Random(0)) == "nothing to explore (no frontier left and no free cell to go to)"
    assert r.steps == 0


def test_the_episode_seed_draws_the_noisy_detector_and_the_house_seed_the_house(spec_b):
    noisy = group_config("scene", {"perception": "noisy", "noise.false_positive": 0.2})

    def explored(seed):
        r = Robot(spec_b, noisy, seed)
        r.explore(30, random.Random(0))
        return r.trajectory, sorted((i.cls, tuple(sorted(i.cells))) for i in r.objects.instances())

    a, b, c = explored(0), explored(0), explored(1)
    assert a == b and a[1] != c[1]  # same seed, same detections; another seed, other ghosts
    assert Robot(spec_b, noisy, 0).grid_env.agent_pos == Robot(spec_b, noisy, 1).grid_env.agent_pos
