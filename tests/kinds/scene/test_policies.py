"""The planners that are not an LLM, each on small hand-made graphs."""

from __future__ import annotations

import random

import pytest
from kinds.scene.planner_fixture import PRIOR, Reg, house, inst, truth, view

from pipeline.kinds.scene import policies
from pipeline.kinds.scene.commands import OBJECT_MAP, Command
from pipeline.kinds.scene.graph import build_graph
from pipeline.kinds.scene.policies import (
    expert,
    frontier_search,
    goto_if_seen,
    object_map_rule,
    observe,
    oracle,
    random_valid,
    valid_commands,
)

EXPLORE = Command("explore_globally")


@pytest.fixture(autouse=True)
def prior(monkeypatch):
    monkeypatch.setattr(policies, "room_prior", lambda: PRIOR)


def test_expert_goes_to_a_seen_target_with_its_room():
    d = expert(view(house()), truth())
    assert d.command == Command("goto", ("kitchen-1", "mug-1"))
    assert (
        d.facts["seen"] == ["mug-1"] and d.facts["seen_in"] == {"mug-1": "kitchen-1"} and d.facts["policy"] == "expert"
    )


def test_expert_goes_to_an_object_in_no_room_by_its_id_alone():
    d = expert(view(house(), target="red ball"), truth())
    assert d.command == Command("goto", ("red ball-1",))


def test_expert_does_not_repeat_a_goto_that_failed():
    v = view(house(), history=["goto(kitchen-1, mug-1)"], searched=["kitchen-1"])
    d = expert(v, truth(target_rooms=[1]))
    assert d.facts["tried"] == ["mug-1"]
    assert d.command == EXPLORE  # no unsearched room makes a mug likely (office 0.94x the average, bedroom 0.24x)
    v = view(house(), history=["goto(kitchen-1, mug-1)"], searched=["kitchen-1"], explored_all=True)
    assert expert(v, truth()).command == Command("search_room", ("office-1",))  # mapped: the likeliest left


def test_expert_searches_a_room_whose_label_makes_the_target_likely_else_explores():
    g = house(with_mug=False)
    d = expert(view(g), truth(target_rooms=[2]))  # kitchen: 2.35x the average room's chance of a mug
    assert d.command == Command("search_room", ("kitchen-1",)) and d.facts["likely"] == "kitchen-1"
    assert expert(view(g, searched=["kitchen-1"]), truth()).command == EXPLORE  # frontiers left: explore
    assert expert(view(g, search_ratio=0.9, searched=["kitchen-1"])).command == Command("search_room", ("office-1",))
    # the whole house mapped: the likeliest rooms left, in turn
    mapped = view(g, explored_all=True, history=["search_room(kitchen-1)", "search_room(office-1)"])
    d = expert(mapped, truth(target_rooms=[2]))
    assert d.command == Command("search_room", ("bedroom-1",)) and d.facts["searched"] == ["kitchen-1", "office-1"]


def test_expert_decides_from_its_view_alone():
    g = house(with_mug=False)
    for t in (truth(target_rooms=[0]), truth(target_rooms=[2]), truth(target_rooms=[5]), None):
        assert expert(view(g), t).command == Command("search_room", ("kitchen-1",))


def test_expert_searches_the_nearest_of_the_likely_rooms():
    objs = [inst("counter-1", (2, 2)), inst("counter-2", (20, 2)), inst("bed-1", (10, 10))]
    regions = [
        ("kitchen", Reg(frozenset(), ("counter-1",), (2.0, 2.0))),
        ("kitchen", Reg(frozenset(), ("counter-2",), (20.0, 2.0))),
        ("bedroom", Reg(frozenset(), ("bed-1",), (10.0, 10.0))),
    ]
    g = build_graph(regions, objs)
    assert expert(view(g, agent=(18, 3))).command == Command("search_room", ("kitchen-2",))
    assert expert(view(g, agent=(3, 3))).command == Command("search_room", ("kitchen-1",))


def test_expert_room_query_goes_to_a_room_of_that_label_or_explores():
    assert expert(view(house(), target="office", kind="room"), truth()).command == Command("goto", ("office-1",))
    assert expert(view(house(), target="bathroom", kind="room"), truth()).command == EXPLORE
    tried = view(house(), target="office", kind="room", history=["goto(office-1)"])
    assert expert(tried, truth()).command == EXPLORE


def test_oracle_reads_the_full_graph():
    partial = house(with_mug=False)
    d = oracle(view(partial), truth(full=house()))
    assert d.command == Command("goto", ("kitchen-1", "mug-1")) and d.facts["graph"] == "full"
    assert oracle(view(partial), truth(full=partial)).command == EXPLORE
    with pytest.raises(ValueError, match="full_graph"):
        oracle(view(partial), truth())


def test_frontier_search_only_explores_as_the_paper_runs_it():
    assert frontier_search(view(house(with_mug=False)), None).command == EXPLORE
    assert frontier_search(view(house()), None).command == EXPLORE  # no goto: its map is checked afterwards


def test_goto_if_seen_explores_until_the_target_is_seen():
    assert goto_if_seen(view(house(with_mug=False)), None).command == EXPLORE
    assert goto_if_seen(view(house()), None).command == Command("goto", ("kitchen-1", "mug-1"))


def test_oracle_goes_to_the_nearest_instance():
    objs = [inst("mug-1", (2, 2)), inst("mug-2", (20, 2))]
    regions = [("kitchen", Reg(frozenset(), ("mug-1",), (2.0, 2.0))), ("office", Reg(frozenset(), ("mug-2",), (20, 2)))]
    full = build_graph(regions, objs)
    near_two = {**truth(full=full), "distance": {"mug-1": 30, "mug-2": 4}}
    assert oracle(view(full), near_two).command == Command("goto", ("office-1", "mug-2"))
    assert oracle(view(full), truth(full=full)).command == Command("goto", ("kitchen-1", "mug-1"))  # no distances


def test_random_valid_draws_valid_commands_from_its_rng():
    v = view(house())
    options = valid_commands(v)
    assert EXPLORE in options and Command("search_room", ("bedroom-1",)) in options
    assert Command("goto", ("kitchen-1", "mug-1")) in options and Command("goto", ("red ball-1",)) in options
    assert len(options) == 1 + 7 + 2 * 3  # explore, a goto per object, a goto and a search per room
    draws = [random_valid(v, {"rng": random.Random(3)}).command for _ in range(3)]
    assert len(set(draws)) == 1  # the rng decides
    many = {random_valid(v, {"rng": rng}).command for rng in [random.Random(1)] for _ in range(200)}
    assert many == set(options)
    with pytest.raises(ValueError, match="rng"):
        random_valid(v, {})


def test_object_map_rule_goes_next_to_the_furniture_the_target_is_likeliest_by():
    g = house(with_mug=False)  # a mug's near weights: counter 5, table 2, desk 2
    d = object_map_rule(view(g, allowed=OBJECT_MAP, graph_kind="objects"), None)
    assert d.command == Command("search_object", ("counter-1",)) and d.facts["near"] == "counter-1"
    d = object_map_rule(view(g, history=["search_object(counter-1)"]), None)
    assert d.command.name == "search_object" and d.command.args[0] in ("table-1", "desk-1")
    d = object_map_rule(view(g, searched=["counter-1"], agent=(11, 2)), None)
    assert d.command == Command("search_object", ("desk-1",))  # equal weights: the nearer one
    d = object_map_rule(view(g, searched=["counter-1", "table-1", "desk-1"]), None)
    assert d.command == EXPLORE
    assert object_map_rule(view(house()), None).command == Command("goto", ("mug-1",))  # no rooms on this map


def test_observe_reads_the_view():
    f = observe(view(house(), history=["search_room(office-1)", "(unparsable)"], searched=["bedroom-1"]))
    assert f["searched"] == ["bedroom-1", "office-1"] and f["unsearched"] == ["kitchen-1"]
    with pytest.raises(ValueError, match="'kind' object|room"):
        observe(view(house(), kind="thing"))


def test_policies_on_an_empty_graph_explore():
    empty = build_graph([], [])
    for policy in (expert, frontier_search, object_map_rule):
        assert policy(view(empty), truth()).command == EXPLORE


def test_get_names_the_known_policies():
    assert policies.get("oracle") is oracle
    with pytest.raises(ValueError, match="expected one of"):
        policies.get("random")


def test_expert_with_the_real_room_prior(monkeypatch):
    monkeypatch.undo()  # labels.ROOM_PRIOR itself, not the stand-in
    from pipeline.kinds.scene.labels import ROOM_PRIOR

    assert policies.room_prior() is ROOM_PRIOR
    g = house(with_mug=False)
    assert expert(view(g), truth(target_rooms=[2])).command == Command("search_room", ("kitchen-1",))
    assert policies.likelihood("room", "mug") == 0.0  # an unlabelled room: no prior
