"""Rooms from the map: DBSCAN on object locations (the paper's) and free-space connectivity, scored by ARI."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("sklearn")

from pipeline.kinds.scene.mapping import FREE, OCCUPIED, UNKNOWN, Instance, true_object_map, true_occupancy
from pipeline.kinds.scene.rooms import ari, connectivity_regions, instance_room, object_regions, true_room


def inst(id_: str, *cells) -> Instance:
    return Instance(id_, id_.rsplit("-", 1)[0], set(cells))


def two_room_map():
    """A 9x5 house: rooms with interiors cols 1-3 and 5-7 (rows 1-3), a wall at col 4 with a door at (4, 3)."""
    occ = np.full((5, 9), OCCUPIED, dtype=np.int8)
    occ[1:4, 1:4] = FREE
    occ[1:4, 5:8] = FREE
    occ[3, 4] = FREE  # an open door
    doors = np.zeros_like(occ, dtype=bool)
    doors[3, 4] = True
    spec = {
        "rooms": [{"id": 0, "type": "kitchen", "box": [0, 0, 4, 4]}, {"id": 1, "type": "bedroom", "box": [4, 0, 8, 4]}]
    }
    counter, mug = inst("counter-1", (2, 1), (3, 1)), inst("mug-1", (2, 2))
    bed, pillow = inst("bed-1", (7, 1), (7, 2)), inst("pillow-1", (5, 1))
    for i in (counter, mug, bed, pillow):
        for c, r in i.cells:
            occ[r, c] = OCCUPIED
    return occ, doors, spec, [bed, counter, mug, pillow]


def test_connectivity_regions_split_the_free_floor_at_doors():
    occ, doors, spec, instances = two_room_map()
    regions = connectivity_regions(occ, doors, instances)
    assert [r.members for r in regions] == [("counter-1", "mug-1"), ("bed-1", "pillow-1")]  # by centre: left first
    assert (4, 3) not in regions[0].cells | regions[1].cells  # the door is in no room
    assert all(true_room(spec, c) == 0 for c in regions[0].cells)
    assert all(true_room(spec, c) == 1 for c in regions[1].cells)
    assert ari(regions, instances, spec) == 1.0
    # without the door mask the two rooms are one piece, and the score says so
    merged = connectivity_regions(occ, np.zeros_like(doors), instances)
    assert len(merged) == 1 and ari(merged, instances, spec) == 0.0


def test_empty_rooms_are_kept_and_slivers_can_be_dropped():
    occ, doors, _, instances = two_room_map()
    regions = connectivity_regions(occ, doors, [i for i in instances if i.id in ("bed-1", "pillow-1")])
    assert len(regions) == 2 and regions[0].members == ()  # the kitchen, no object known there: still a room
    occ[1, 1:4] = UNKNOWN  # the kitchen's known floor: two cells, (1, 2) and (3, 2), apart
    occ[3, 1:4] = UNKNOWN
    occ[2, 2] = UNKNOWN
    pieces = connectivity_regions(occ, doors, [])
    assert sorted(len(r.cells) for r in pieces) == [1, 1, 6]  # the bedroom's 6 free cells, two 1-cell slivers
    kept = connectivity_regions(occ, doors, [inst("apple-1", (3, 3))], min_cells=2)
    # the sliver the apple stands by is kept; the other dropped
    assert sorted((len(r.cells), r.members) for r in kept) == [(1, ("apple-1",)), (6, ())]
    with pytest.raises(ValueError, match="min_cells"):
        connectivity_regions(occ, doors, [], min_cells=0)
    with pytest.raises(ValueError, match="shape"):
        connectivity_regions(occ, doors[:2], [])


def test_an_object_touching_no_free_cell_goes_to_the_nearest_piece():
    occ, doors, _, _ = two_room_map()
    occ[1:4, 5:8] = UNKNOWN  # the bedroom unseen but for one cell
    occ[3, 7] = FREE
    far = inst("wardrobe-1", (7, 1))  # two cells from the known (7, 3), nothing free next to it
    regions = connectivity_regions(occ, doors, [far])
    assert [r.members for r in regions if (7, 3) in r.cells] == [("wardrobe-1",)]


def test_object_regions_cluster_object_locations():
    a, b = inst("table-1", (2, 2), (3, 2)), inst("plate-1", (4, 3))  # one group
    c, d = inst("bed-1", (12, 10), (13, 10)), inst("pillow-1", (12, 12))  # another, far away
    regions = object_regions([c, d, a, b], eps=3.0)
    assert [r.members for r in regions] == [("plate-1", "table-1"), ("bed-1", "pillow-1")]  # by centre (row, col)
    assert regions[0].cells == frozenset({(2, 2), (3, 2), (4, 3)})
    assert regions[0].center == pytest.approx(((2.5 + 4) / 2, (2 + 3) / 2))
    assert len(object_regions([a, b, c, d], eps=1.0)) == 4  # every object on its own
    # min_samples 3: no cluster is dense enough, every object is noise, in no region
    assert object_regions([a, b, c, d], eps=3.0, min_samples=3) == []
    assert object_regions([], eps=3.0) == []
    with pytest.raises(ValueError, match=r"scene\.rooms\.eps"):
        object_regions([a], eps=0)
    with pytest.raises(ValueError, match=r"scene\.rooms\.min_samples"):
        object_regions([a], min_samples=0)


def test_object_dbscan_knows_no_walls():
    _, _, spec, instances = two_room_map()
    # the counter (at 2.5, 1) and the pillow (5, 1) are 2.5 cells apart, either side of the wall: eps 3 chains
    # the two rooms into one region; eps 2.2 (under the gap, over each room's spread) splits them right
    regions = object_regions(instances, eps=3.0)
    assert len(regions) == 1 and ari(regions, instances, spec) == 0.0
    assert ari(object_regions(instances, eps=2.2), instances, spec) == 1.0


def test_true_rooms_and_ari():
    occ, doors, spec, instances = two_room_map()
    assert true_room(spec, (2, 2)) == 0 and true_room(spec, (6, 3)) == 1
    assert true_room(spec, (4, 3)) is None and true_room(spec, (0, 0)) is None  # a door, a wall
    assert instance_room(spec, inst("rug-1", (3, 2), (5, 2), (6, 2))) == 1  # most of its cells
    # ARI ignores the regions' names and order; an instance in no region is a region of its own
    regions = connectivity_regions(occ, doors, instances)
    assert ari(list(reversed(regions)), instances, spec) == 1.0
    one_out = [type(regions[0])(regions[0].cells, ("counter-1",), regions[0].center), regions[1]]
    assert ari(one_out, instances, spec) < 1.0
    assert ari(regions, [], spec) is None


# ---- a real generated house, everything known -------------------------------------------------------------
def houses(seeds, size=16):
    from pipeline.worlds import houses

    return [houses.generate_house(seed, size, "goto") for seed in seeds]


def test_connectivity_ari_is_1_on_clean_generated_houses():
    for spec in houses(range(4)) + houses([0], size=25):
        # eps 1.5 for furniture: no two pieces either side of a wall (2 cells apart) can merge
        omap = true_object_map(spec, {"large": 1.5})
        instances = omap.instances()
        assert len(instances) == len(spec["house"]["furniture"]) + len(spec["house"]["objects"])
        occ, doors = true_occupancy(spec)
        regions = connectivity_regions(occ, doors, instances)
        assert len(regions) == len(spec["rooms"]), spec["seed"]
        assert ari(regions, instances, spec) == 1.0, spec["seed"]
        # the paper's method on the same objects: walls unknown to it, its rooms mix across them
        assert ari(object_regions(instances, eps=3.0), instances, spec) < 1.0, spec["seed"]


def test_the_papers_furniture_radius_can_merge_pieces_across_a_wall():
    (spec,) = houses([8])
    # two shelves back to back across the wall at row 9: with eps 2.0 one instance spans two rooms
    omap = true_object_map(spec)
    shelf = omap.get("shelf-1")
    assert {true_room(spec, c) for c in shelf.cells} == {1, 2} and omap.get("shelf-2") is None
    occ, doors = true_occupancy(spec)
    assert ari(connectivity_regions(occ, doors, omap.instances()), omap.instances(), spec) < 1.0
    assert true_object_map(spec, {"large": 1.5}).get("shelf-2") is not None
