"""The planner answers: templated from the facts, every claim checked against the graph, worse answers."""

from __future__ import annotations

import random

import pytest
from kinds.scene.planner_fixture import PRIOR, house, truth, view

from pipeline.kinds.scene import policies
from pipeline.kinds.scene.answers import REJECTED_KINDS, answer_text, check_answer, rejected_answers
from pipeline.kinds.scene.commands import OBJECT_MAP, parse_answer
from pipeline.kinds.scene.policies import expert, object_map_rule, oracle


@pytest.fixture(autouse=True)
def prior(monkeypatch):
    monkeypatch.setattr(policies, "room_prior", lambda: PRIOR)


def test_paper_and_compact_answers_read_as_documented():
    d = expert(view(house()), truth())
    assert answer_text(d, "paper") == (
        "Reasoning:\n- Objects of class mug in the scene graph: mug-1 in kitchen-1.\n- Rooms searched: none.\n"
        "- Rooms not searched yet: kitchen-1, office-1, bedroom-1.\n- So I go to mug-1 in kitchen-1.\n"
        "Command: goto(kitchen-1, mug-1)"
    )
    assert answer_text(d, "compact") == (
        "seen mug-1@kitchen-1\nsearched none\nopen kitchen-1,office-1,bedroom-1\nCommand: goto(kitchen-1, mug-1)"
    )
    with pytest.raises(ValueError, match="expected one of"):
        answer_text(d, "json")


CASES = {
    "goto": ({}, truth()),
    "goto loose": ({"target": "red ball"}, truth()),
    "search": ({"with_mug": False}, truth(target_rooms=[1])),
    "search after tries": ({"history": ["goto(kitchen-1, mug-1)", "search_room(kitchen-1)"]}, truth([2])),
    "explore": ({"with_mug": False, "searched": ["kitchen-1"]}, truth(target_rooms=[7])),
    "room": ({"target": "bedroom", "kind": "room"}, truth()),
    "room unseen": ({"target": "bathroom", "kind": "room"}, truth()),
}


def _view(opts: dict):
    opts = dict(opts)
    g = house(with_mug=opts.pop("with_mug", True))
    return view(g, **opts)


@pytest.mark.parametrize("fmt", ["paper", "compact"])
@pytest.mark.parametrize("case", sorted(CASES))
def test_check_answer_accepts_the_experts_answers(case, fmt):
    opts, t = CASES[case]
    v = _view(opts)
    text = answer_text(expert(v, t), fmt)
    assert check_answer(text, v) is None, text
    assert check_answer(text, v, fmt=fmt) is None


@pytest.mark.parametrize("fmt", ["paper", "compact"])
def test_check_answer_accepts_the_object_map_and_oracle_answers(fmt):
    v = view(house(with_mug=False), allowed=OBJECT_MAP, graph_kind="objects")
    text = answer_text(object_map_rule(v, None), fmt)
    assert "counter-1" in text and check_answer(text, v) is None, text
    full = house()
    d = oracle(view(house(with_mug=False)), truth(full=full))
    assert check_answer(answer_text(d, fmt), view(full)) is None  # the oracle's claims hold on the true map
    assert check_answer(answer_text(d, fmt), view(house(with_mug=False))) is not None  # not on the agent's


SEARCH_VIEW = {"with_mug": False, "searched": ["office-1"]}  # the expert: search_room(kitchen-1)


@pytest.mark.parametrize(
    "old,new,problem",
    [
        ("mug-1 in kitchen-1.", "mug-1 in office-1.", "seen: rooms"),
        ("mug-1 in kitchen-1.", "none.", "seen: says []"),
        ("Rooms searched: none.", "Rooms searched: office-1.", "searched: says"),
        ("kitchen-1, office-1, bedroom-1.", "kitchen-1, office-1.", "unsearched: says"),
        ("- So I go to mug-1 in kitchen-1.", "- So I explore to find new rooms and objects.", "so:"),
        ("- Rooms searched: none.\n", "", "claim 'searched' missing"),
        ("- Rooms searched: none.\n", "- Rooms searched: none.\n- Rooms searched: none.\n", "given twice"),
        ("- Rooms searched: none.\n", "- Rooms searched: none.\n- The mug is surely there.\n", "unrecognised claim"),
        ("Objects of class mug", "Objects of class cup", "about 'cup'"),
        ("Command: goto(kitchen-1, mug-1)", "Command: goto(office-1, mug-1)", "mug-1 is not in office-1"),
        ("Command: goto(kitchen-1, mug-1)", "Command: goto(kitchen-1, table-1)", "table-1 is not a mug"),
        ("Command: goto(kitchen-1, mug-1)", "Command: goto kitchen", "command: Syntax error"),
    ],
)
def test_check_answer_rejects_each_false_claim_paper(old, new, problem):
    v = view(house())
    good = answer_text(expert(v, truth()), "paper")
    assert old in good
    bad = good.replace(old, new)
    found = check_answer(bad, v)
    assert found is not None and problem in found, found


@pytest.mark.parametrize(
    "old,new,problem",
    [
        ("likely kitchen-1", "likely bedroom-1", "less likely"),
        ("likely kitchen-1", "likely office-1", "not an unsearched room"),
        ("searched office-1", "searched none", "searched: says"),
        ("Command: search_room(kitchen-1)", "Command: search_room(bedroom-1)", "the claims point to kitchen-1"),
        ("Command: search_room(kitchen-1)", "Command: explore_globally()", "claim 'likely' does not apply"),
        ("open kitchen-1,bedroom-1\n", "open kitchen-1,bedroom-1\ntried mug-1\n", "tried: says"),
    ],
)
def test_check_answer_rejects_each_false_claim_compact(old, new, problem):
    v = _view(SEARCH_VIEW)
    good = answer_text(expert(v, truth(target_rooms=[0])), "compact")
    assert good.endswith("Command: search_room(kitchen-1)") and old in good
    found = check_answer(good.replace(old, new), v)
    assert found is not None and problem in found, found


def test_check_answer_requires_the_tried_claim_and_refuses_repeating_a_failed_goto():
    v = view(house(), history=["goto(kitchen-1, mug-1)"])
    good = answer_text(expert(v, truth(target_rooms=[1])), "compact")
    assert "tried mug-1" in good and check_answer(good, v) is None
    found = check_answer(good.replace("tried mug-1\n", ""), v)
    assert "claim 'tried' missing" in found
    _, command = parse_answer(good)
    repeat = good.replace(f"Command: {command.text()}", "Command: goto(kitchen-1, mug-1)")
    assert "visited already" in check_answer(repeat, v)


def test_check_answer_near_claim_checks_the_furniture_and_the_distance():
    v = view(house(with_mug=False), allowed=OBJECT_MAP, graph_kind="objects", searched=["counter-1"], agent=(11, 2))
    good = answer_text(object_map_rule(v, None), "compact")
    assert "near desk-1" in good and check_answer(good, v) is None
    farther = good.replace("desk-1", "table-1")
    assert "likelier or nearer" in check_answer(farther, v)
    wrong = good.replace("desk-1", "bed-1")
    assert "no unsearched object a mug stands next to" in check_answer(wrong, v)


REJECT_CASES = {
    "target known": ({}, truth()),
    "search": (SEARCH_VIEW, truth(target_rooms=[0])),
    "search, the target in the far room": ({"with_mug": False}, truth(target_rooms=[2])),
    "explore": ({"with_mug": False}, truth(target_rooms=[7])),
    "room query": ({"target": "kitchen", "kind": "room"}, truth()),
}


@pytest.mark.parametrize("fmt", ["paper", "compact"])
@pytest.mark.parametrize("case", sorted(REJECT_CASES))
def test_rejected_answers_are_really_worse(case, fmt):
    opts, t = REJECT_CASES[case]
    v = _view(opts)
    best = answer_text(expert(v, t), fmt)
    rejected = rejected_answers(v, t, random.Random(0), fmt)
    assert rejected, case
    for text, why in rejected:
        kind = why.split(":")[0]
        assert kind in REJECTED_KINDS and text != best
        _, command = parse_answer(text)
        if kind in ("explore instead of search", "search without it"):
            # true claims, worse by the truth: the answer is what check_answer lets through, the truth is not
            assert check_answer(text, v) is None
            rooms_holding = [r for r, i in t["room_of_region"].items() if i in t["target_rooms"]]
            unsearched = [r for r in v.graph.rooms() if r not in v.searched]
            if kind == "explore instead of search":
                assert command.name == "explore_globally" and set(rooms_holding) & set(unsearched)
            else:
                assert command.name == "search_room" and command.args[0] not in rooms_holding
        else:
            assert check_answer(text, v) is not None, (why, text)


def test_rejected_answers_cover_the_issues_two_kinds():
    known = [why for _, why in rejected_answers(view(house()), truth(), random.Random(1))]
    assert any(w.startswith("known elsewhere: searches") for w in known)  # an unexplored room, the room known
    v = _view(SEARCH_VIEW)
    labels = [why for _, why in rejected_answers(v, truth(target_rooms=[0]), random.Random(1))]
    assert any(w.startswith("wrong label: bedroom-1's label (bedroom)") for w in labels)
    room = [why for _, why in rejected_answers(view(house(), target="kitchen", kind="room"), truth(), random.Random(1))]
    assert any(w.startswith("wrong label:") and "not kitchen" in w for w in room)
