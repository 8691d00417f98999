"""The executor on each command kind in a real house, and the log lines of the commands that cannot run."""

import random
from types import SimpleNamespace

import numpy as np
import pytest
from kinds.scene.small_houses import SMALL

from pipeline.kinds.groups import group_config
from pipeline.kinds.scene.commands import Command
from pipeline.kinds.scene.executor import execute
from pipeline.kinds.scene.graph import build_graph
from pipeline.kinds.scene.robot import Robot
from pipeline.kinds.scene.rooms import connectivity_regions, object_regions
from pipeline.kinds.scene.scenarios import make_scene_episode

# Size 12, seed 1: the bathroom (rows 1-5, the agent at (5, 5)) above the kitchen (rows 7-10), a closed door at
# (3, 6) between them; the kitchen's shelf is at (1, 9)-(2, 9).
DOOR, SHELF = (3, 6), {(1, 9), (2, 9)}
SCENE = group_config("scene", {"explore_steps": 12})


@pytest.fixture(scope="module")
def spec():
    return make_scene_episode(1, 12, "B", **SMALL)


def mapped(spec, method="connectivity"):
    """A robot with the whole house mapped and the scene the planner would be shown."""
    robot = Robot(spec, SCENE)
    robot.prebuilt_map()
    instances = robot.objects.instances()
    if method == "connectivity":
        regions = connectivity_regions(robot.occupancy(), robot.doors(), instances)
    else:
        regions = object_regions(instances)
    regions = [g for g in regions if g.members]
    labels = ["bathroom" if g.center[1] < DOOR[1] else "kitchen" for g in regions]
    graph = build_graph(list(zip(labels, regions, strict=False)), instances)
    return robot, SimpleNamespace(objects=robot.objects, regions=regions, labels=labels, graph=graph)


def run(robot, scene, name, *args):
    return execute(Command(name, tuple(args)), scene, robot, random.Random(0))


def in_kitchen(cell):
    return 0 < cell[0] < 11 and 6 < cell[1] < 11


@pytest.mark.parametrize("method", ["connectivity", "objects"])
def test_goto_room_goes_into_the_room(spec, method):
    robot, scene = mapped(spec, method)
    if method == "connectivity":
        assert scene.graph.rooms() == ["bathroom-1", "kitchen-1"]
    room = scene.graph.rooms_labelled("kitchen")[0]  # the objects method may split a room in two clusters
    assert run(robot, scene, "goto", room) is None
    assert in_kitchen(robot.agent) and DOOR in robot.trajectory
    assert robot.target_visible({"kind": "room", "target": "kitchen"})


def test_goto_room_object_and_goto_object_go_next_to_it(spec):
    for args in (("kitchen-1", "shelf-1"), ("shelf-1",)):
        robot, scene = mapped(spec)
        assert run(robot, scene, "goto", *args) is None
        assert any(abs(robot.agent[0] - c) + abs(robot.agent[1] - r) == 1 for c, r in SHELF)
        assert robot.target_visible({"kind": "object", "target": "shelf"})


def test_search_room_and_search_object_scan_after_going(spec):
    plain, scene = mapped(spec)
    run(plain, scene, "goto", "kitchen-1")
    robot, scene = mapped(spec)
    assert run(robot, scene, "search_room", "kitchen-1") is None
    assert robot.agent == plain.agent and robot.steps == plain.steps + 4  # the same walk, then four turns
    plain, scene = mapped(spec)
    run(plain, scene, "goto", "shelf-1")
    robot, scene = mapped(spec)
    assert run(robot, scene, "search_object", "shelf-1") is None
    assert robot.agent == plain.agent and robot.steps == plain.steps + 4


def test_explore_globally_runs_the_time_box(spec):
    robot = Robot(spec, SCENE)
    scene = SimpleNamespace(objects=robot.objects, regions=[], labels=[], graph=build_graph([], []))
    before = int((robot.occupancy() >= 0).sum())
    assert run(robot, scene, "explore_globally") is None
    assert robot.steps == SCENE.explore_steps == 12
    assert int((robot.occupancy() >= 0).sum()) > before


def test_explore_globally_with_nothing_to_explore_logs_it(spec):
    robot, scene = mapped(spec)
    c, r = robot.agent
    for n in ((c + 1, r), (c - 1, r), (c, r + 1), (c, r - 1)):  # walled in on the map: no frontier, no free goal
        robot.smap.write(np.array([n[0]]), np.array([n[1]]), np.array([[2, 5, 0]]))
    robot.map_changed()
    assert (
        run(robot, scene, "explore_globally") == "explore_globally() failed: nothing to explore (no frontier "
        "left and no free cell to go to)"
    )


def test_the_room_node_region_attribute_is_honoured(spec):
    robot, scene = mapped(spec)

    class Graph:  # a graph whose room nodes carry their region index (the coordinator's SceneState)
        def node(self, node_id):
            nodes = {
                "kitchen-1": {"level": 1, "id": "kitchen-1", "region": 0},
                "bathroom-1": {"level": 1, "id": "bathroom-1", "region": 1},
            }
            return nodes[node_id]

    swapped = SimpleNamespace(objects=scene.objects, regions=list(reversed(scene.regions)), graph=Graph())
    assert run(robot, swapped, "goto", "kitchen-1") is None
    assert in_kitchen(robot.agent)


@pytest.mark.parametrize(
    "args, log",
    [
        (("goto", "kitchen-9"), "goto(kitchen-9) failed: kitchen-9 is not in the scene graph"),
        (("goto", "kitchen-1", "mug-7"), "goto(kitchen-1, mug-7) failed: mug-7 is not in the object map"),
        (("search_room", "shelf-1"), "search_room(shelf-1) failed: shelf-1 is not a room of the scene graph"),
        (("search_object", "sofa-1"), "search_object(sofa-1) failed: sofa-1 is not in the object map"),
        (("fly", "kitchen-1"), "fly(kitchen-1) failed: not a primitive the robot can run"),
    ],
)
def test_commands_that_cannot_run_log_why_and_do_nothing(spec, args, log):
    robot, scene = mapped(spec)
    assert run(robot, scene, *args).startswith(log)
    assert robot.steps == 0


def test_an_unreachable_room_logs_no_path(spec):
    robot, scene = mapped(spec)
    robot.apply({"lock_door": list(DOOR)})  # locked after mapping: found when the robot faces it
    log = run(robot, scene, "goto", "kitchen-1")
    assert log == "goto(kitchen-1) failed: no path to kitchen-1"
    assert not in_kitchen(robot.agent) and robot.steps > 0
    log = run(robot, scene, "search_room", "kitchen-1")  # now the map knows: no step at all
    assert log == "search_room(kitchen-1) failed: no path to kitchen-1"
