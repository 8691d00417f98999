"""Task decomposition records: the prompt, the answer, reading it back and checking it against the spec."""

from __future__ import annotations

import pytest

from pipeline.kinds.grid.decompose import check_subgoals, read_subgoals, td_answer, td_prompt
from pipeline.kinds.grid.state import ACTIONS

PUT = [["GOTO", "mug"], ["PICKUP", "mug"], ["GOTO", "tv stand"], ["PUT", "tv stand"]]


@pytest.mark.parametrize("fmt", ["paper", "compact"])
def test_round_trip(fmt):
    text = td_answer(PUT, fmt)
    got = read_subgoals(text)
    assert got == [tuple(s) for s in PUT]
    assert check_subgoals(got, PUT) is None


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


def test_check_subgoals_names_the_first_difference():
    assert check_subgoals(None, PUT) == "no subgoals could be read"
    assert (
        check_subgoals([("GOTO", "mug"), ("PICKUP", "apple")], PUT) == "subgoal 2 is PICKUP apple, expected PICKUP mug"
    )
    assert check_subgoals([("GOTO", "mug")], PUT) == "1 subgoals, expected 4"
    assert check_subgoals([tuple(s) for s in PUT] + [("GOTO", "bed")], PUT) == "5 subgoals, expected 4"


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
