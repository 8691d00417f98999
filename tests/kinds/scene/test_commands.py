"""The command language: strict parsing of an answer, and checking a command against the scene graph."""

from __future__ import annotations

import pytest
from kinds.scene.planner_fixture import house

from pipeline.kinds.scene.commands import OBJECT_MAP, Command, CommandError, check, diagnose, parse_answer, read


@pytest.mark.parametrize(
    "text,name,args",
    [
        ("Reasoning: the mug is in the kitchen.\nCommand: goto(kitchen-1, mug-1)", "goto", ("kitchen-1", "mug-1")),
        ("Command: goto(living room-1)", "goto", ("living room-1",)),
        ("Command: search_room('office-1')", "search_room", ("office-1",)),
        ("- a claim\nCommand:   explore_globally()  ", "explore_globally", ()),
        ('Command: goto("kitchen-1", "red ball-1")', "goto", ("kitchen-1", "red ball-1")),
    ],
)
def test_parse_answer_reads_good_commands(text, name, args):
    reasoning, command = parse_answer(text)
    assert command == Command(name, args)
    assert "Command" not in reasoning and not reasoning.startswith("Reasoning:")


def test_command_text_is_the_call():
    assert Command("goto", ("kitchen-1", "mug-1")).text() == "goto(kitchen-1, mug-1)"
    assert Command("explore_globally").text() == "explore_globally()"
    assert parse_answer("Command: " + Command("goto", ("living room-1", "tv stand-2")).text())[1].args == (
        "living room-1",
        "tv stand-2",
    )


@pytest.mark.parametrize(
    "text,reason",
    [
        ("I would go to the kitchen.", "syntax"),  # no command line
        ("Command: goto(kitchen-1)\nCommand: explore_globally()", "syntax"),  # two
        ("Command: goto kitchen-1", "syntax"),  # not a call
        ("Command: goto(kitchen-1,)", "syntax"),  # an empty argument
        ("Command: goto(the kitchen)", "syntax"),  # not a node id
        ("Command: goto(kitchen-1)\nand then I look around", "syntax"),  # text after the command
        ("Command: fly_to(kitchen-1)", "unknown primitive"),
    ],
)
def test_parse_answer_refuses_bad_syntax(text, reason):
    with pytest.raises(CommandError) as e:
        parse_answer(text)
    assert e.value.reason == reason and str(e.value)


@pytest.mark.parametrize(
    "call,reason,words",
    [
        ("goto(kitchen-9)", "unknown room", "kitchen-9 is neither a room nor an object"),
        ("goto(kitchen-9, mug-1)", "unknown room", "kitchen-9 is not in the scene graph"),
        ("goto(mug-1, kitchen-1)", "unknown room", "mug-1 is an object, not a room"),
        ("goto(kitchen-1, mug-7)", "unknown object", "mug-7 is not an object"),
        ("goto(office-1, mug-1)", "object not in room", "mug-1 is not in office-1: it is in kitchen-1"),
        ("goto(kitchen-1, red ball-1)", "object not in room", "in no room"),
        ("search_room(table-1)", "unknown room", "table-1 is an object, not a room"),
        ("search_room(kitchen-1, mug-1)", "wrong arity", "takes 1 argument"),
        ("explore_globally(kitchen-1)", "wrong arity", "takes 0 argument"),
        ("goto()", "wrong arity", "takes 1 or 2"),
        ("search_object(counter-1)", "not allowed", "search_object() is not available"),
    ],
)
def test_check_gives_feedback_for_commands_that_cannot_run(call, reason, words):
    _, command = parse_answer(f"Command: {call}")
    found = diagnose(command, house())
    assert found is not None and found[0] == reason and words in found[1]
    assert check(command, house()) == found[1]


@pytest.mark.parametrize(
    "call",
    [
        "goto(kitchen-1, mug-1)",
        "goto(kitchen-1)",
        "goto(red ball-1)",
        "goto(mug-1)",
        "search_room(bedroom-1)",
        "explore_globally()",
    ],
)
def test_check_accepts_commands_that_run(call):
    assert check(parse_answer(f"Command: {call}")[1], house()) is None


def test_search_object_only_when_allowed_and_on_an_object():
    flat = house().object_map()
    assert check(Command("search_object", ("counter-1",)), flat, OBJECT_MAP) is None
    assert diagnose(Command("search_object", ("kitchen-1",)), house(), OBJECT_MAP)[0] == "unknown object"
    assert diagnose(Command("search_room", ("kitchen-1",)), house(), OBJECT_MAP)[0] == "not allowed"


def test_read_parses_and_checks_in_one_go():
    ok = read("Reasoning: x\nCommand: goto(kitchen-1, mug-1)", house())
    assert ok.ok and ok.command == Command("goto", ("kitchen-1", "mug-1")) and ok.reasoning == "x"
    bad = read("Command: goto(office-1, mug-1)", house())
    assert not bad.ok and bad.reason == "object not in room" and bad.command is not None
    junk = read("no command", house())
    assert junk.reason == "syntax" and junk.command is None and "no 'Command: <call>' line" in junk.feedback
