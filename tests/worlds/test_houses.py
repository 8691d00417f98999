"""Procedural houses: determinism, unique reachable targets, doors and keys, priors, MiniGrid's own encoding."""

import importlib
import json

import numpy as np
import pytest

from pipeline.worlds import houses
from pipeline.worlds.houses import PHRASINGS, approachable, full_objects, generate_house, make_env, phrase, reachable

SIDES = ((1, 0), (-1, 0), (0, 1), (0, -1))


def _specs(sizes=(8, 12, 16, 25), tasks=houses.TASK_TYPES, seeds=range(6)):
    for size in sizes:
        for task in tasks:
            for seed in seeds:
                try:
                    yield generate_house(seed, size, task)
                except ValueError:
                    continue  # no target for this task in this house (a single room has no door)


def test_same_seed_same_spec_and_same_env():
    a, b = generate_house(7, 16, "put"), generate_house(7, 16, "put")
    assert a == b
    assert json.loads(json.dumps(a)) == a  # JSON-able as Problem.data stores it
    assert generate_house(8, 16, "put") != a
    e1, e2 = make_env(a), make_env(json.loads(json.dumps(a)))
    o1, _ = e1.reset(seed=a["seed"])
    o2, _ = e2.reset(seed=123)  # the layout is the spec's, whatever the reset seed
    assert np.array_equal(e1.grid.encode(), e2.grid.encode())
    assert np.array_equal(o1["image"], o2["image"])
    assert tuple(e1.agent_pos) == tuple(a["agent"]["pos"]) and e1.agent_dir == a["agent"]["dir"]
    assert e1.mission == a["instruction"]


@pytest.mark.parametrize("size", [8, 25])
def test_sizes_build_envs_of_that_size(size):
    spec = generate_house(1, size, "pickup")
    env = make_env(spec)
    env.reset(seed=1)
    assert spec["size"] == [size, size] and (env.grid.width, env.grid.height) == (size, size)
    assert len(spec["rooms"]) == 1 if size == 8 else len(spec["rooms"]) >= 5
    assert env.grid.get(*spec["agent"]["pos"]) is None  # the agent stands on free floor


def test_every_subgoal_target_is_unique_present_and_reachable():
    n = 0
    for spec in _specs():
        counts = {}
        for o in full_objects(spec):
            counts[o["class"]] = counts.get(o["class"], 0) + 1
        reach = reachable(spec, locked="blocked")
        for _action, cls in spec["subgoals"]:
            assert counts.get(cls) == 1, (spec["seed"], spec["size"], cls)
            cells = next(o["cells"] for o in full_objects(spec) if o["class"] == cls)
            assert approachable(spec, cells, reach), (spec["seed"], cls)  # no locked door on the way
        assert spec["instruction"] and spec["target_classes"] == list(dict.fromkeys(c for _, c in spec["subgoals"]))
        n += 1
    assert n >= 70


def test_subgoals_by_task_type():
    assert generate_house(0, 8, "goto")["subgoals"][0][0] == "GOTO"
    pick = generate_house(0, 8, "pickup")
    cls = pick["subgoals"][0][1]
    assert pick["subgoals"] == [["GOTO", cls], ["PICKUP", cls]] and pick["instruction"] == phrase(0, "pickup", x=cls)
    put = generate_house(0, 12, "put")
    assert [a for a, _ in put["subgoals"]] == ["GOTO", "PICKUP", "GOTO", "PUT"]
    x, y = put["subgoals"][0][1], put["subgoals"][3][1]
    assert x != y and put["instruction"] == phrase(0, "put", x=x, y=y)
    opens = [s for s in _specs(sizes=(16, 25), tasks=("open",), seeds=range(12))]
    kinds = {s["subgoals"][-1][1].split()[1] for s in opens}
    assert kinds == {"closed", "locked"}  # both kinds of door to open occur
    for s in opens:
        door = s["subgoals"][-1][1]
        color, state = door.split()[0], door.split()[1]
        assert s["subgoals"][-1] == ["OPEN", door] and f"{color} door" in s["instruction"]
        assert ("locked" in s["instruction"] or "unlock" in s["instruction"]) == (state == "locked")
        if state == "locked":
            assert s["subgoals"][:2] == [["GOTO", f"{color} key"], ["PICKUP", f"{color} key"]]
    with pytest.raises(ValueError, match="no closed or locked door"):
        generate_house(0, 8, "open")  # one room: no door
    with pytest.raises(ValueError, match="task_type"):
        generate_house(0, 8, "fly")


def test_furniture_and_objects_never_disconnect_the_house():
    for spec in _specs(seeds=range(4)):
        reach = reachable(spec, locked="keys")
        free = set()
        w, h = spec["size"]
        blocked = {tuple(c) for o in full_objects(spec) if o["kind"] != "door" for c in o["cells"]}
        blocked |= {tuple(c) for c in spec["house"]["walls"]}
        free = {(c, r) for c in range(w) for r in range(h)} - blocked
        assert free <= reach, (spec["seed"], spec["size"], sorted(free - reach)[:5])  # every floor cell, every door
        for o in full_objects(spec):
            assert approachable(spec, o["cells"], reach), (spec["seed"], o["class"])


def test_doors_keep_their_sides_free_and_locked_doors_have_reachable_keys():
    locked_seen = 0
    for spec in _specs(sizes=(16, 25), tasks=("goto",), seeds=range(10)):
        taken = {tuple(c) for o in full_objects(spec) if o["kind"] != "door" for c in o["cells"]}
        behind = reachable(spec, locked="blocked")
        for d in spec["house"]["doors"]:
            c, r = d["pos"]
            sides = [
                (c + dc, r + dr)
                for dc, dr in SIDES
                if (c + dc, r + dr) not in {tuple(x) for x in spec["house"]["walls"]}
            ]
            assert len(sides) == 2 and not set(sides) & taken, (spec["seed"], d)
            if d["state"] == "locked":
                locked_seen += 1
                keys = [o for o in spec["house"]["objects"] if o["type"] == "key" and o["color"] == d["color"]]
                assert len(keys) == 1
                assert approachable(spec, [keys[0]["pos"]], behind)  # reached without passing any locked door
    assert locked_seen > 0


def test_walled_off_target_is_unreachable():
    for task in ("goto", "pickup", "put"):
        spec = generate_house(2, 16, task, walled_off=True)
        assert spec["solvable"] is False
        target = spec["subgoals"][0][1]
        cells = next(o["cells"] for o in full_objects(spec) if o["class"] == target)
        assert not approachable(spec, cells, reachable(spec, locked="open"))
        fine = generate_house(2, 16, task)
        assert fine["solvable"] is True and fine["subgoals"] == spec["subgoals"]


def test_small_objects_stand_next_to_their_furniture_and_priors_show():
    near_counts = {}
    for spec in _specs(sizes=(16, 25), tasks=("goto",), seeds=range(10)):
        house = spec["house"]
        for o in house["objects"]:
            if o["near"] is not None:
                piece = {tuple(c) for c in house["furniture"][o["near"]]["cells"]}
                assert any((o["pos"][0] + dc, o["pos"][1] + dr) in piece for dc, dr in SIDES)
                key = (o["type"], house["furniture"][o["near"]]["type"])
                near_counts[key] = near_counts.get(key, 0) + 1
        for f in house["furniture"]:
            if f["type"] == "bed":
                assert spec["rooms"][f["room"]]["type"] in (
                    "bedroom",
                    "living room",
                    "office",
                    "kitchen",
                    "bathroom",
                    "corridor",
                )
    mug_counter = near_counts.get(("mug", "counter"), 0)
    mug_bed = near_counts.get(("mug", "bed"), 0)
    assert mug_counter > mug_bed  # a mug is likelier by a counter than by a bed
    beds = [
        (s["rooms"][f["room"]]["type"])
        for s in _specs(sizes=(25,), tasks=("goto",), seeds=range(10))
        for f in s["house"]["furniture"]
        if f["type"] == "bed"
    ]
    assert beds.count("bedroom") > len(beds) / 2


def test_vocabulary_restricts_and_extends():
    voc = {"rooms": ["kitchen"], "furniture": ["counter", "fridge"], "objects": ["mug", "kettle"]}
    for seed in range(5):
        spec = generate_house(seed, 10, "goto", voc)
        assert spec["room_types"] == ["kitchen"]
        assert set(spec["object_classes"]) <= {"counter", "fridge", "mug", "kettle"}
    classes = {c for seed in range(5) for c in generate_house(seed, 10, "goto", voc)["object_classes"]}
    assert {"fridge", "kettle"} <= classes
    env = make_env(generate_house(0, 10, "goto", voc))
    env.reset()
    from minigrid.core.constants import OBJECT_TO_IDX

    assert "fridge" in OBJECT_TO_IDX and "kettle" in OBJECT_TO_IDX
    with pytest.raises(ValueError, match="rooms"):
        generate_house(0, 16, "goto", {"rooms": ["garage"]})
    with pytest.raises(ValueError, match="vocabulary keys"):
        generate_house(0, 16, "goto", {"pets": ["cat"]})


def _facing(spec, kind):
    """The spec with the agent moved next to an object of ``kind``, facing it; and that object."""
    reach = reachable(spec, locked="blocked")
    for o in full_objects(spec):
        if o["kind"] != kind or o["type"] in houses.MINIGRID_TYPES:
            continue  # the house's own types
        for c, r in o["cells"]:
            for d, (dc, dr) in enumerate(((1, 0), (0, 1), (-1, 0), (0, -1))):  # MiniGrid's directions
                stand = (c - dc, r - dr)
                if stand in reach and stand not in {tuple(x) for x in o["cells"]}:
                    spec = json.loads(json.dumps(spec))
                    spec["agent"] = {"pos": list(stand), "dir": d}
                    return spec, o
    raise AssertionError(f"no {kind} to face")


def test_custom_types_appear_in_minigrid_observation_with_their_index():
    from minigrid.core.constants import IDX_TO_OBJECT, OBJECT_TO_IDX

    spec = generate_house(4, 12, "goto")
    for kind in ("furniture", "object"):
        faced, obj = _facing(spec, kind)
        env = make_env(faced)
        obs, _ = env.reset(seed=faced["seed"])
        view = env.agent_view_size
        front = obs["image"][view // 2, view - 2]  # the cell in front of the agent (bottom middle, facing up)
        assert OBJECT_TO_IDX[obj["type"]] > 10  # appended after minigrid's built-ins
        assert int(front[0]) == OBJECT_TO_IDX[obj["type"]] and IDX_TO_OBJECT[int(front[0])] == obj["type"]
        assert env.agent_sees(*env.front_pos)  # Grid.decode knows the custom types


def test_registration_is_idempotent_and_render_works():
    from minigrid.core.constants import OBJECT_TO_IDX
    from minigrid.core.grid import Grid

    from pipeline.worlds import objects

    before = dict(OBJECT_TO_IDX)
    importlib.reload(objects)
    objects.register_types(["table"], ["mug"])
    assert dict(OBJECT_TO_IDX) == before
    with pytest.raises(ValueError, match="built-in"):
        objects.register_types(["door"])
    env = make_env(generate_house(0, 8, "pickup"), render_mode="rgb_array")
    env.reset()
    grid, _ = Grid.decode(env.grid.encode())
    assert np.array_equal(grid.encode(), env.grid.encode())
    img = env.render()
    assert img.shape == (8 * 32, 8 * 32, 3) and img.std() > 0


def test_pickup_and_put_act_on_small_objects():
    from minigrid.core.actions import Actions

    faced, obj = _facing(generate_house(4, 12, "goto"), "object")
    env = make_env(faced)
    env.reset()
    env.step(Actions.pickup)
    assert env.carrying is not None and env.carrying.type == obj["type"]
    assert env.grid.get(*obj["cells"][0]) is None
    env.step(Actions.drop)
    assert env.carrying is None and env.grid.get(*obj["cells"][0]).type == obj["type"]
    faced, _furn = _facing(generate_house(4, 12, "goto"), "furniture")
    env = make_env(faced)
    env.reset()
    pos = tuple(env.agent_pos)
    env.step(Actions.pickup)
    env.step(Actions.forward)
    assert env.carrying is None and tuple(env.agent_pos) == pos  # furniture is neither picked up nor walked on


def test_same_spec_in_another_process_with_another_hash_seed():
    import os
    import subprocess
    import sys

    code = "import json; from pipeline.worlds.houses import generate_house as g; print(json.dumps(g(11, 25, 'put')))"
    env = {**os.environ, "PYTHONHASHSEED": "12345"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True).stdout
    assert json.loads(out) == generate_house(11, 25, "put")


def test_class_names_agree_with_the_semantic_map():
    """The spec's classes (oracles, scoring) are the names the agent's map gives the same cells."""
    from pipeline.worlds.semantic_map import object_name

    for spec in (generate_house(3, 25, "open"), generate_house(3, 8, "pickup")):
        env = make_env(spec)
        env.reset()
        for o in full_objects(spec):
            for cell in o["cells"]:
                assert object_name(env.grid.get(*cell)) == o["class"]


def test_instructions_are_worded_several_ways_and_name_their_objects():
    specs = _specs(sizes=(12, 16), tasks=("goto", "pickup", "put", "open"), seeds=range(40))
    by_task: dict[str, set[str]] = {}
    for spec in specs:
        words = spec["instruction"]
        for _, obj in spec["subgoals"]:
            name = obj if not obj.endswith("door") else f"{obj.split()[0]} door"
            if spec["task_type"] != "open" or obj.endswith("door"):
                assert name in words, (words, obj)
        template = words
        for _, obj in spec["subgoals"]:
            template = template.replace(obj, "X")
        by_task.setdefault(spec["task_type"], set()).add(template.split()[0])
    assert all(len(first_words) >= 2 for first_words in by_task.values()), by_task
    assert set(PHRASINGS) == {"goto", "pickup", "put", "open", "unlock"}
    assert phrase(3, "goto", x="mug") == phrase(3, "goto", x="mug")  # seeded: the same spec, the same words
