"""Task decomposition records: the prompt, the answer, reading it back and checking it against the spec."""

from __future__ import annotations

import pytest

from pipeline.kinds.grid.achieve import decomposition_problem
from pipeline.kinds.grid.decompose import read_subgoals, td_answer, td_prompt
from pipeline.kinds.grid.state import ACTIONS
from pipeline.kinds.groups import group_config
from pipeline.worlds.houses import generate_house

PUT = [["GOTO", "mug"], ["PICKUP", "mug"], ["GOTO", "tv stand"], ["PUT", "tv stand"]]


@pytest.mark.parametrize("fmt", ["paper", "compact"])
def test_round_trip(fmt):
    text = td_answer(PUT, fmt)
    got = read_subgoals(text)
    assert got == [tuple(s) for s in PUT]


def test_answer_lines():
    assert td_answer(PUT).splitlines() == ["1. GOTO mug", "2. PICKUP mug", "3. GOTO tv stand", "4. PUT tv stand"]
    assert td_answer([("OPEN", "red locked door")], "compact") == "OPEN red locked door"
    with pytest.raises(ValueError, match="ACTION"):
        td_answer([["CLEAN", "mug"]])
    with pytest.raises(ValueError, match="fmt"):
        td_answer(PUT, "yaml")


def test_read_subgoals_refuses_what_is_not_a_decomposition():
    assert read_subgoals("1. GOTO mug\n2. CLEAN mug") is None  # unknown action
    assert read_subgoals("Sure! Here it is:\n1. GOTO mug") is None  # a line that is not a subgoal
    assert read_subgoals("1. GOTO mug\n3. PICKUP mug") is None  # numbering skips
    assert read_subgoals("1. GOTO mug\nPICKUP mug") is None  # numbered only in part
    assert read_subgoals("GOTO") is None  # no object
    assert read_subgoals("") is None and read_subgoals(None) is None
    assert read_subgoals("  1) goto mug.\n\n2) pickup mug") == [("GOTO", "mug"), ("PICKUP", "mug")]


def test_prompts():
    msgs = td_prompt("put the mug next to the tv stand", objects=["mug", "tv stand"])
    assert [m["role"] for m in msgs] == ["system", "user"]
    assert all(a in msgs[0]["content"] for a in ACTIONS)
    assert "Instruction: put the mug next to the tv stand" in msgs[1]["content"]
    assert "Objects you may use: mug, tv stand." in msgs[1]["content"]
    compact = td_prompt("pick up the mug", "compact")
    assert compact == [{"role": "system", "content": "Decompose."}, {"role": "user", "content": "pick up the mug"}]
    with pytest.raises(ValueError, match="fmt"):
        td_prompt("pick up the mug", "yaml")


def _house(task: str, size: int, want=lambda spec: True) -> dict:
    for seed in range(60):
        try:
            spec = generate_house(seed, size, task)
        except ValueError:
            continue
        if want(spec):
            return spec
    raise AssertionError(f"no {task} house")


def test_a_decomposition_is_judged_by_what_it_achieves_not_by_its_text():
    grid = group_config("grid")
    spec = _house("open", 16, lambda s: s["subgoals"][0][1].endswith("key"))  # a locked door and its key
    (_, key), *_, (_, door) = spec["subgoals"]
    assert decomposition_problem(spec, [tuple(x) for x in spec["subgoals"]], grid) is None
    assert decomposition_problem(spec, [("PICKUP", key), ("OPEN", door)], grid) is None  # the GOTOs are walked anyway
    locked = decomposition_problem(spec, [("GOTO", door), ("OPEN", door)], grid)  # no key: the door stays locked
    assert locked == f"subgoal 2 (OPEN {door}) was not done"
    assert "cannot be done in this house" in decomposition_problem(spec, [("GOTO", "bed"), ("OPEN", door)], grid)
    assert decomposition_problem(spec, None, grid) == "no subgoals could be read"
    put = _house("put", 12)
    x, y = put["subgoals"][0][1], put["subgoals"][3][1]
    half = decomposition_problem(put, [("GOTO", x), ("PICKUP", x)], grid)
    assert half == f"its subgoals do not achieve the task: not the {x} lies next to the {y}"
