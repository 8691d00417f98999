"""BabyAI levels as episode specs: snapshots rebuild to the level's grid, subgoals from the instruction tree."""

import json

import numpy as np
import pytest

from pipeline.worlds.babyai import generate_level, level_env
from pipeline.worlds.houses import full_objects, make_env

CASES = [("GoToLocal", 8), ("PickupLoc", 8), ("PutNextLocal", 8), ("GoTo", 16), ("Open", 22)]


def _first(task_type, size, seeds=range(40)):
    """The first seed's spec the level is not refused on, and the refusals met on the way."""
    refused = []
    for seed in seeds:
        try:
            return generate_level(seed, size, task_type), refused
        except ValueError as e:
            refused.append(str(e))
    raise AssertionError(f"{task_type}: every seed refused: {refused[:3]}")


@pytest.mark.parametrize("task_type,size", CASES)
def test_snapshot_rebuilds_the_levels_grid_and_view(task_type, size):
    spec, _ = _first(task_type, size)
    assert spec["source"] == "babyai" and spec["level"] == task_type
    spec = json.loads(json.dumps(spec))  # as Problem.data stores it
    level = level_env(spec)
    env = make_env(spec)
    obs, _ = env.reset(seed=spec["seed"])
    assert np.array_equal(level.grid.encode(), env.grid.encode())
    assert tuple(env.agent_pos) == tuple(level.agent_pos) and env.agent_dir == level.agent_dir
    assert np.array_equal(level.gen_obs()["image"], obs["image"])
    assert spec["instruction"] == level.mission == env.mission
    assert generate_level(spec["seed"], size, task_type) == spec  # deterministic


@pytest.mark.parametrize("task_type,size", CASES)
def test_subgoals_name_unique_classes_that_match_the_mission(task_type, size):
    spec, _ = _first(task_type, size)
    counts = {}
    for o in full_objects(spec):
        counts[o["class"]] = counts.get(o["class"], 0) + 1
    actions = [a for a, _ in spec["subgoals"]]
    expected = {
        "GoToLocal": ["GOTO"],
        "GoTo": ["GOTO"],
        "PickupLoc": ["GOTO", "PICKUP"],
        "PutNextLocal": ["GOTO", "PICKUP", "GOTO", "PUT"],
        "Open": ["GOTO", "OPEN"],
    }[task_type]
    assert actions == expected
    for _, cls in spec["subgoals"]:
        assert counts[cls] == 1
        color = cls.split()[0]
        assert color in spec["instruction"] or task_type == "PickupLoc"  # PickupLoc may say "the ball on your left"
    if task_type == "Open":
        assert spec["subgoals"][0][1].endswith("closed door")


def test_ambiguous_levels_are_refused_naming_level_and_seed():
    more = []
    for seed in range(40):
        try:
            generate_level(seed, 8, "GoToLocal")
        except ValueError as e:
            more.append((seed, str(e)))
    assert more, "GoToLocal with 8 distractors should meet a repeated object in 40 seeds"
    seed, msg = more[0]
    assert msg.startswith(f"BabyAI GoToLocal seed {seed}:") and ("not one" in msg or "not unique" in msg)


def test_vocabulary_objects_restrict_targets_and_bad_inputs_are_refused():
    spec, _ = _first("PutNextLocal", 8)
    kinds = {cls.split()[-1] for _, cls in spec["subgoals"]}
    other = [k for k in ("ball", "box", "key") if k not in kinds]
    if other:
        with pytest.raises(ValueError, match="not in the vocabulary"):
            generate_level(spec["seed"], 8, "PutNextLocal", {"objects": other})
    assert generate_level(spec["seed"], 8, "PutNextLocal", {"objects": sorted(kinds)}) == spec
    with pytest.raises(ValueError, match="task_type"):
        generate_level(0, 8, "Fly")
    with pytest.raises(ValueError, match="too small"):
        generate_level(0, 15, "GoTo")
