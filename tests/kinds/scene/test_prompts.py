"""The planner prompt: Fig. 4's parts in both formats, for the scene graph and the flat object map."""

from __future__ import annotations

import pytest
from kinds.scene.planner_fixture import house

from pipeline.kinds.scene.graph import SceneGraph
from pipeline.kinds.scene.prompts import planner_prompt, system_prompt


def test_paper_prompt_has_role_primitives_map_format_and_the_task():
    system, user = planner_prompt("find a mug", house(), [], None)
    assert system["role"] == "system" and user["role"] == "user"
    s = system["content"]
    for part in (
        "planner of a robot",
        "goto(<room id>, <object id>)",
        "goto(office-2, printer-1)",
        "search_room(",
        "explore_globally()",
        "Map format:",
        "Command: <one command>",
    ):
        assert part in s, part
    assert "search_object" not in s
    u = user["content"]
    assert u.startswith("Map:\n") and u.endswith("Task: find a mug")
    assert "Command history" not in u and "Feedback" not in u  # the first call has neither (Fig. 4)
    assert SceneGraph.from_json(u.split("\n")[1]) == house()  # the map is the graph's JSON, readable back


def test_later_calls_carry_history_and_feedback():
    _, user = planner_prompt(
        "find a mug", house(), ["explore_globally()", "goto(kitchen-1)"], "Task has not been accomplished."
    )
    lines = user["content"].split("\n")
    assert lines[2:] == [
        "Command history: explore_globally(); goto(kitchen-1)",
        "Feedback: Task has not been accomplished.",
        "Task: find a mug",
    ]


@pytest.mark.parametrize("style", ["nested", "node_link"])
def test_json_style_is_chosen_and_explained(style):
    system, user = planner_prompt("find a mug", house(), [], None, style=style)
    assert ("node-link" in system["content"]) == (style == "node_link")
    assert SceneGraph.from_json(user["content"].split("\n")[1]) == house()


def test_object_map_prompt_offers_search_object_and_shows_no_rooms():
    system, user = planner_prompt("find a mug", house(), [], None, graph_kind="objects")
    assert "search_object(<object id>)" in system["content"] and "search_room" not in system["content"]
    graph = SceneGraph.from_json(user["content"].split("\n")[1])
    assert graph.rooms() == [] and len(graph.objects()) == len(house().objects())


def test_compact_prompt_is_short():
    system, user = planner_prompt(
        "find a mug", house(), ["explore_globally()"], "Task has not been accomplished.", fmt="compact"
    )
    assert system["content"] == "Plan: goto search_room explore_globally"
    assert user["content"] == (
        "map\n"
        + house().compact(object_locations=False)
        + "\nhist explore_globally()\nfb Task has not been accomplished.\ntask find a mug"
    )
    _, more = planner_prompt("find a mug", house(), [], None, fmt="compact", searched=[], frontiers=2, robot=(3.0, 4))
    assert more["content"].splitlines()[-4:] == ["at 3, 4", "srch none", "front 2", "task find a mug"]
    _, more = planner_prompt("find a mug", house(), [], None, searched=["kitchen-1"], frontiers=0, robot=(3, 4))
    assert "\nRobot at: [3, 4]\nRooms searched: kitchen-1\nFrontiers left: 0\nTask: find a mug" in more["content"]
    paper = planner_prompt("find a mug", house(), ["explore_globally()"], "Task has not been accomplished.")
    assert 5 * len(user["content"]) < len(paper[1]["content"])
    assert len(user["content"].split()) < 40
    assert system_prompt("compact", "objects") == "Plan: goto search_object explore_globally"


@pytest.mark.parametrize(
    "kw,words",
    [({"fmt": "json"}, "format 'json'"), ({"graph_kind": "rooms2"}, "graph_kind"), ({"style": "yaml"}, "style 'yaml'")],
)
def test_bad_options_are_refused(kw, words):
    with pytest.raises(ValueError, match=words):
        planner_prompt("find a mug", house(), [], None, **kw)
