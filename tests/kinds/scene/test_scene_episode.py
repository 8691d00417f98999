"""Algorithm 1 closed loop: bad answers become feedback and counted errors, the reference rows finish every
scenario, the oracle needs one call, and the score carries what the report draws."""

from __future__ import annotations

import random

import pytest
from kinds.scene.small_houses import SMALL

from pipeline.kinds.groups import group_config
from pipeline.kinds.scene.episode import NOT_DONE, SceneEpisode
from pipeline.kinds.scene.scenarios import make_scene_episode


def _settings(**scene):
    return {"scene": group_config("scene", scene), "format": "paper"}


def _play(episode, row, rng=None):
    rng = rng or random.Random(0)
    while episode.messages() is not None:
        episode.feed(episode.reference_answer(row, rng).output)
    return episode.score()


@pytest.mark.parametrize("scenario", ["A", "B", "C", "prebuilt"])
def test_bad_answers_are_feedback_and_counted_then_the_expert_finishes(scenario):
    spec = make_scene_episode(2, 14, scenario, **SMALL)
    ep = SceneEpisode(spec, _settings(labeler="prior", max_calls=16, step_budget=10.0))
    assert ep.messages() is not None
    ep.feed("I would look around first.")  # no Command line
    assert ep.feedback.startswith("Syntax error") and ep.errors == {"syntax": 1}
    ep.messages()
    ep.feed("Reasoning: the kitchen.\nCommand: search_room(kitchen-9)")  # no such room
    assert "kitchen-9" in ep.feedback and ep.errors["unknown room"] == 1
    ep.messages()
    ep.feed("Command: search_object(table-1)")  # a primitive the scene graph planner does not have
    assert ep.errors["not allowed"] == 1
    assert ep.history[:3] == ["(unparsable)", "search_room(kitchen-9)", "search_object(table-1)"]
    score = _play(ep, "expert")
    assert score.success and score.metrics["success"]
    m = score.metrics
    assert m["calls"] == len(m["commands"]) >= 4 and sum(m["errors"].values()) == 3
    assert m["scenario"] == scenario and m["steps"] > 0 and m["trajectory"][0] == spec["agent"]["pos"]
    assert len(m["occupancy"]) == spec["size"][1] and all(len(r) == spec["size"][0] for r in m["occupancy"])
    assert m["feedback"][:3] == [ep.feedbacks[0], ep.feedbacks[1], ep.feedbacks[2]]
    assert score.first_invalid_step == 0 and not score.valid


@pytest.mark.parametrize("scenario", ["A", "B", "C", "prebuilt"])
def test_the_oracle_with_the_true_map_finds_the_target_in_one_call(scenario):
    for seed in range(3):
        score = _play(SceneEpisode(make_scene_episode(seed, 14, scenario, **SMALL), _settings()), "planner")
        assert score.success and score.metrics["calls"] == 1 and score.metrics["errors"] == {}
        assert score.metrics["label_calls"] <= 1  # at most the question asked before the row answered
        assert score.metrics["label_accuracy"] in (None, 1.0)


def test_an_answer_that_never_finds_the_target_runs_out_of_calls():
    settings = _settings(labeler="prior", max_calls=3, step_budget=50.0)  # the calls run out before the steps
    ep = SceneEpisode(make_scene_episode(1, 14, "B", **SMALL), settings)
    while ep.messages() is not None:
        ep.feed("Command: explore_globally()")
    score = ep.score()
    assert ep.calls == 3 and ep.feedbacks == [NOT_DONE] * 3 and not score.success
    assert score.reason == "not found in 3 planner calls" and score.metrics["errors"] == {}


def test_the_llm_labeller_asks_each_new_room_once_and_a_bad_label_falls_back_to_the_prior():
    ep = SceneEpisode(make_scene_episode(0, 14, "A", **SMALL), _settings(labeler="llm"))
    first = ep.messages()
    assert (
        ep.pending is not None
        and "kitchen" in first[-1]["content"]
        and "Label" in first[0]["content"] + first[-1]["content"]
    )
    asked = ep.pending
    ep.feed("a very nice room")  # names no candidate
    assert ep.errors["room label"] == 1 and ep.labels[asked] in (
        "kitchen",
        "bedroom",
        "office",
        "living room",
        "bathroom",
        "corridor",
    )
    while ep.messages() is not None and ep.pending is not None:
        assert ep.pending != asked  # answered once, never asked again
        ep.feed("Label: kitchen")
    assert ep.label_calls == len(ep.labels)


def test_the_object_map_rule_sees_no_rooms_and_uses_search_object():
    score = _play(SceneEpisode(make_scene_episode(0, 14, "prebuilt", **SMALL), _settings()), "object_map_rule")
    assert score.metrics["label_calls"] == 0
    assert all(not c.startswith("search_room") for c in score.metrics["commands"])


def test_a_room_query_is_done_only_inside_a_room_of_that_type():
    spec = make_scene_episode(0, 14, "C", **SMALL)
    ep = SceneEpisode(spec, _settings(labeler="prior"))
    ep.messages()
    start_room = ep.state().graph.rooms()[0]
    ep.feed(f"Command: goto({start_room})")  # the start room is never of the asked type
    assert not ep.success and ep.feedback == NOT_DONE
