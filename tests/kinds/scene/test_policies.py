"""The planners that are not an LLM, each on small hand-made graphs."""

from __future__ import annotations

import pytest
from kinds.scene.planner_fixture import PRIOR, house, truth, view

from pipeline.kinds.scene import policies
from pipeline.kinds.scene.commands import OBJECT_MAP, Command
from pipeline.kinds.scene.graph import build_graph
from pipeline.kinds.scene.policies import expert, frontier_search, object_map_search, observe, oracle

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
    d = expert(view(house(), history=["goto(kitchen-1, mug-1)"], searched=["kitchen-1"]), truth(target_rooms=[1]))
    assert d.facts["tried"] == ["mug-1"]
    assert d.command == Command("search_room", ("office-1",))  # office likelier than bedroom for a mug


def test_expert_searches_the_likeliest_unsearched_room_when_the_target_is_in_a_known_room():
    g = house(with_mug=False)
    d = expert(view(g), truth(target_rooms=[2]))  # the mug is truly in the bedroom, but the prior says kitchen
    assert d.command == Command("search_room", ("kitchen-1",)) and d.facts["likely"] == "kitchen-1"
    d = expert(view(g, searched=["kitchen-1"]), truth(target_rooms=[2]))
    assert d.command == Command("search_room", ("office-1",))
    d = expert(view(g, history=["search_room(kitchen-1)", "search_room(office-1)"]), truth(target_rooms=[2]))
    assert d.command == Command("search_room", ("bedroom-1",)) and d.facts["searched"] == ["kitchen-1", "office-1"]


def test_expert_explores_when_no_room_of_the_graph_holds_the_target():
    g = house(with_mug=False)
    assert expert(view(g), truth(target_rooms=[5])).command == EXPLORE
    assert expert(view(g, searched=["kitchen-1"]), truth(target_rooms=[0])).command == EXPLORE  # searched already
    # the whole house explored: searching the likeliest room left is all there is to do
    assert expert(view(g, explored_all=True), truth(target_rooms=[5])).command == Command("search_room", ("kitchen-1",))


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


def test_frontier_search_explores_until_the_target_is_seen():
    assert frontier_search(view(house(with_mug=False)), None).command == EXPLORE
    assert frontier_search(view(house()), None).command == Command("goto", ("kitchen-1", "mug-1"))


def test_object_map_search_goes_next_to_the_furniture_the_target_is_likeliest_by():
    g = house(with_mug=False)  # a mug's near weights: counter 5, table 2, desk 2
    d = object_map_search(view(g, allowed=OBJECT_MAP, graph_kind="objects"), None)
    assert d.command == Command("search_object", ("counter-1",)) and d.facts["near"] == "counter-1"
    d = object_map_search(view(g, history=["search_object(counter-1)"]), None)
    assert d.command.name == "search_object" and d.command.args[0] in ("table-1", "desk-1")
    d = object_map_search(view(g, searched=["counter-1"], agent=(11, 2)), None)
    assert d.command == Command("search_object", ("desk-1",))  # equal weights: the nearer one
    d = object_map_search(view(g, searched=["counter-1", "table-1", "desk-1"]), None)
    assert d.command == EXPLORE
    assert object_map_search(view(house()), None).command == Command("goto", ("mug-1",))  # no rooms on this map


def test_observe_reads_the_view():
    f = observe(view(house(), history=["search_room(office-1)", "(unparsable)"], searched=["bedroom-1"]))
    assert f["searched"] == ["bedroom-1", "office-1"] and f["unsearched"] == ["kitchen-1"]
    with pytest.raises(ValueError, match="'kind' object|room"):
        observe(view(house(), kind="thing"))


def test_policies_on_an_empty_graph_explore():
    empty = build_graph([], [])
    for policy in (expert, frontier_search, object_map_search):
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
