"""What the agent knows at a call: regions by the configured method, labels by region key, the oracle's true rooms."""

from __future__ import annotations

from kinds.scene.small_houses import SMALL

from pipeline.kinds.scene.mapping import true_object_map
from pipeline.kinds.scene.rooms import instance_room
from pipeline.kinds.scene.scenarios import make_scene_episode
from pipeline.kinds.scene.state import region_key, true_regions


def test_the_true_map_has_every_room_of_the_house_with_its_type_and_objects():
    spec = make_scene_episode(4, 16, "C", **SMALL)
    instances = true_object_map(spec).instances()
    regions, names = true_regions(spec, instances)
    assert names == [r["type"] for r in spec["rooms"]]
    for k, region in enumerate(regions):
        assert set(region.members) == {i.id for i in instances if instance_room(spec, i) == k}
        c0, r0, c1, r1 = spec["rooms"][k]["box"]
        assert len(region.cells) == (c1 - c0 - 1) * (r1 - r0 - 1)  # the interior, walls left out
    assert sorted(m for r in regions for m in r.members) == sorted(i.id for i in instances)


def test_a_region_is_labelled_by_the_classes_it_holds():
    spec = make_scene_episode(4, 16, "C", **SMALL)
    objects = true_object_map(spec)
    regions, _ = true_regions(spec, objects.instances())
    key = region_key(regions[0], objects)
    assert key == tuple(sorted(key)) and len(key) == len(regions[0].members)
