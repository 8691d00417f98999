"""What the agent knows at one planner call: its object map, the rooms found in it, their labels, the scene graph.

:func:`perceive` rebuilds it from the robot's maps (the paper regenerates the graph as the map grows): instances
from the DBSCAN-associated object map (:mod:`pipeline.kinds.scene.mapping`), regions by ``scene.rooms.method``
(:mod:`pipeline.kinds.scene.rooms`), one label a region (the labels the episode holds, keyed by the region's
object classes, so a room is asked about once until what it holds changes), then the tree
(:mod:`pipeline.kinds.scene.graph`). Every room node carries ``region``, its index in ``regions``, for the
executor.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from pipeline.kinds.scene.graph import build_graph
from pipeline.kinds.scene.rooms import Region, connectivity_regions, instance_room, object_regions
from pipeline.kinds.scene.scenarios import room_cells
from pipeline.kinds.scene.schema import Rooms, Scene

UNLABELLED = "room"


@dataclass
class SceneState:
    objects: Any  # mapping.ObjectMap
    regions: list  # rooms.Region, in order
    labels: list[str]  # one a region
    graph: Any  # graph.SceneGraph


def region_key(region, objects) -> tuple[str, ...]:
    """What a room is labelled by: the sorted classes of its objects (its label is asked again when they change)."""
    return tuple(sorted(objects.get(i).cls for i in region.members if objects.get(i) is not None))


def find_regions(robot, rooms: Rooms) -> list:
    instances = robot.objects.instances()
    if rooms.method == "connectivity":
        return connectivity_regions(robot.occupancy(), robot.doors(), instances)
    return object_regions(instances, eps=rooms.eps, min_samples=rooms.min_samples)


def true_regions(spec: dict, instances) -> tuple[list, list[str]]:
    """The house's own rooms as regions (their interior cells, the instances standing in them) and their types:
    the oracle's true map."""
    regions, names = [], []
    for k, room in enumerate(spec["rooms"]):
        c0, r0, c1, r1 = room["box"]
        cells = frozenset(room_cells(room["box"]))
        members = tuple(i.id for i in instances if instance_room(spec, i) == k)
        regions.append(Region(cells, members, ((c0 + c1) / 2, (r0 + r1) / 2)))
        names.append(room["type"])
    return regions, names


def perceive(robot, scene: Scene, labels: dict[tuple[str, ...], str], truth: dict | None = None) -> SceneState:
    """The scene as the robot's maps hold it; regions whose key has no label yet are ``room`` until labelled.
    ``truth`` (a spec): the house's true rooms and types instead of the rooms found (the oracle's map)."""
    if truth is not None:
        regions, names = true_regions(truth, robot.objects.instances())
        graph = build_graph(list(zip(names, regions, strict=False)), robot.objects.instances())
        return SceneState(robot.objects, regions, names, graph)
    regions = find_regions(robot, scene.rooms)
    names = [labels.get(region_key(r, robot.objects), UNLABELLED) for r in regions]
    graph = build_graph(list(zip(names, regions, strict=False)), robot.objects.instances())
    return SceneState(robot.objects, regions, names, graph)
