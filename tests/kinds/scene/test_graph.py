"""The scene graph: building it from regions and instances, its queries, JSON round trips and validation."""

from __future__ import annotations

import json

import networkx as nx
import pytest
from kinds.scene.planner_fixture import Reg, house, inst

from pipeline.kinds.scene.graph import FLOOR_ID, SceneGraph, build_graph


def test_build_graph_puts_objects_under_their_rooms_and_loose_ones_under_the_floor():
    g = house()
    assert g.rooms() == ["kitchen-1", "office-1", "bedroom-1"]
    assert g.objects("kitchen-1") == ["counter-1", "mug-1", "table-1"]
    assert g.room_of("mug-1") == "kitchen-1" and g.room_of("red ball-1") is None
    assert g.objects(FLOOR_ID) == ["red ball-1"]
    assert g.find("mug") == ["mug-1"] and g.find("plate") == []
    node = g.node("table-1")
    assert node["level"] == 2 and node["label"] == "table" and node["location"] == [2.5, 2.5]
    assert node["parent"] == "kitchen-1" and node["children"] == []
    assert g.node("kitchen-1")["location"] == [2.4, 3.6] and g.region_index("bedroom-1") == 2
    with pytest.raises(KeyError, match="no node 'sofa-1'"):
        g.node("sofa-1")


def test_room_ids_are_numbered_per_label_in_region_order_and_unlabelled_rooms_are_room_n():
    objs = [inst("table-1", (1, 1)), inst("table-2", (9, 9)), inst("bed-1", (5, 5))]
    regions = [
        ("kitchen", Reg(frozenset(), ("table-1",), (1, 1))),
        (None, Reg(frozenset(), ("bed-1",), (5, 5))),
        ("kitchen", Reg(frozenset(), ("table-2",), (9, 9))),
        ("", Reg(frozenset(), (), (3, 3))),
    ]
    g = build_graph(regions, objs)
    assert g.rooms() == ["kitchen-1", "room-1", "kitchen-2", "room-2"]
    assert g.room_of("table-2") == "kitchen-2" and g.objects("room-2") == []


def test_build_graph_refuses_a_member_that_is_no_instance_and_a_bad_instance_id():
    with pytest.raises(ValueError, match="member 'mug-9'"):
        build_graph([("kitchen", Reg(frozenset(), ("mug-9",), (1, 1)))], [inst("table-1", (1, 1))])
    with pytest.raises(ValueError, match="instance id 'table-0'"):
        build_graph([], [inst("table-0", (1, 1))])


@pytest.mark.parametrize("style", ["nested", "node_link"])
def test_json_round_trip_keeps_every_node_and_the_room_order(style):
    g = house()
    back = SceneGraph.from_json(g.to_json(style))
    assert back == g
    assert back.rooms() == g.rooms() and back.objects() == g.objects()
    assert back.node("red ball-1") == g.node("red ball-1")


def test_nested_json_is_the_papers_tree_of_dicts():
    d = json.loads(house().to_json("nested"))
    assert d["id"] == FLOOR_ID and d["level"] == 0 and d["parent"] is None
    kitchen = d["children"][0]
    assert kitchen["id"] == "kitchen-1" and kitchen["parent"] == FLOOR_ID and kitchen["label"] == "kitchen"
    assert [c["id"] for c in kitchen["children"]] == ["counter-1", "mug-1", "table-1"]
    assert set(kitchen) == {"id", "level", "label", "location", "parent", "children"}


def test_compact_text_is_a_few_tokens_a_node():
    assert house().compact() == (
        "kitchen-1@2,4: counter-1@2,5 mug-1@2,4 table-1@3,3\noffice-1@10,2: book-1@10,3 "
        "desk-1@11,2\nbedroom-1@4,10: bed-1@4,10\nfloor-1: red ball-1@7,7"
    )
    assert house().compact(object_locations=False).splitlines()[0] == "kitchen-1@2,4: counter-1 mug-1 table-1"
    assert build_graph([], []).compact() == "empty"


def test_object_map_is_flat():
    flat = house().object_map()
    assert flat.rooms() == [] and sorted(flat.objects()) == sorted(house().objects())
    assert all(flat.room_of(o) is None for o in flat.objects())


def _nested():
    return json.loads(house(loose=False).to_json("nested"))


def _bad(d) -> str:
    with pytest.raises(ValueError) as e:
        SceneGraph.from_json(json.dumps(d))
    return str(e.value)


def test_validation_missing_key():
    d = _nested()
    del d["children"][1]["location"]
    assert "'office-1'" in _bad(d) and "missing key(s) ['location']" in _bad(d)


def test_validation_level_out_of_order():
    d = _nested()
    d["children"][0]["children"][0]["level"] = 1  # an object claiming to be a room under a room
    msg = _bad(d)
    assert "'counter-1'" in msg and "level out of order" in msg


def test_validation_child_parent_mismatch_nested_and_node_link():
    d = _nested()
    d["children"][0]["children"][0]["parent"] = "office-1"
    assert "child/parent mismatch" in _bad(d) and "'counter-1'" in _bad(d)
    nl = json.loads(house().to_json("node_link"))
    kitchen = next(n for n in nl["nodes"] if n["id"] == "kitchen-1")
    kitchen["children"] = kitchen["children"][:-1]
    assert "child/parent mismatch" in _bad(nl) and "'kitchen-1'" in _bad(nl)


def test_validation_duplicate_id():
    d = _nested()
    d["children"][1]["children"].append(dict(d["children"][0]["children"][0], parent="office-1"))
    msg = _bad(d)
    assert "duplicate id" in msg and "'counter-1'" in msg


def test_validation_not_a_tree():
    nl = json.loads(house().to_json("node_link"))
    nl["edges"].append({"source": "office-1", "target": "mug-1"})  # mug-1 with two parents
    office = next(n for n in nl["nodes"] if n["id"] == "office-1")
    office["children"].append("mug-1")
    msg = _bad(nl)
    assert "not a tree" in msg and "'mug-1' has 2 parents" in msg


def test_validation_other_errors():
    d = _nested()
    d["children"][0]["label"] = "office"
    assert "does not match its id" in _bad(d)
    d = _nested()
    d["children"][0]["location"] = [1]
    assert "location must be [col, row]" in _bad(d)
    assert "unreadable" in str(pytest.raises(ValueError, SceneGraph.from_json, "{").value)
    assert "neither" in _bad({"foo": 1})
    g = nx.DiGraph()
    g.add_node("kitchen-1", id="kitchen-1", level=1, label="kitchen", location=[0, 0], parent=None, children=[])
    with pytest.raises(ValueError, match="no floor node"):
        SceneGraph(g)
