"""Room labels: the vocabulary's prior and its naive Bayes label, the LLM's prompt and strict reader, the truth."""

from __future__ import annotations

import pytest

from pipeline.kinds.scene.labels import (
    LABEL_ERRORS,
    ROOM_PRIOR,
    class_likelihood,
    label_accuracy,
    label_answer,
    label_prompt,
    prior_label,
    read_label,
    true_label,
)
from pipeline.kinds.scene.mapping import Instance
from pipeline.kinds.scene.rooms import Region
from pipeline.worlds.vocabulary import ROOM_TYPES

ROOMS = list(ROOM_TYPES)


def test_the_prior_follows_the_vocabulary():
    assert set(ROOM_PRIOR) == set(ROOM_TYPES)
    for row in ROOM_PRIOR.values():
        assert sum(row.values()) == pytest.approx(1.0)
        assert all(p > 0 for p in row.values())
    assert max(ROOMS, key=lambda r: ROOM_PRIOR[r]["bed"]) == "bedroom"
    assert max(ROOMS, key=lambda r: ROOM_PRIOR[r]["bathtub"]) == "bathroom"
    # a small object through the furniture it stands near: a mug by a counter, a towel by a bathtub
    assert ROOM_PRIOR["kitchen"]["mug"] > ROOM_PRIOR["bedroom"]["mug"]
    assert max(ROOMS, key=lambda r: ROOM_PRIOR[r]["towel"]) == "bathroom"
    assert max(ROOMS, key=lambda r: ROOM_PRIOR[r]["laptop"]) == "office"
    assert "red ball" not in ROOM_PRIOR["kitchen"]  # no evidence: the same everywhere
    assert class_likelihood("red ball", "kitchen") == class_likelihood("red ball", "office") > 0
    with pytest.raises(ValueError, match="garage"):
        class_likelihood("mug", "garage")


@pytest.mark.parametrize(
    "classes, room",
    [
        (["bed", "pillow", "wardrobe"], "bedroom"),
        (["counter", "mug", "plate", "table"], "kitchen"),
        (["bathtub", "toilet", "towel"], "bathroom"),
        (["desk", "laptop", "book"], "office"),
        (["sofa", "tv stand", "pillow", "plant"], "living room"),
        (["shelf", "wardrobe"], "corridor"),
    ],
)
def test_prior_labels_clean_rooms(classes, room):
    assert prior_label(classes, ROOMS) == room


def test_prior_label_edge_cases():
    # the combination decides: a pillow alone is bedroom or living room; with a bed a bedroom
    assert prior_label(["sofa", "pillow"], ROOMS) == "living room"
    assert prior_label(["bed", "pillow"], ROOMS) == "bedroom"
    # only the candidates count
    assert prior_label(["bed", "pillow"], ["kitchen", "living room"]) == "living room"
    # no telling object: a corridor, else the first candidate
    assert prior_label([], ROOMS) == prior_label(["red ball", "grey box"], ROOMS) == "corridor"
    assert prior_label([], ["office", "kitchen"]) == "office"
    # each instance counts: a bed with a desk is a bedroom, three laptops more make it an office
    assert prior_label(["desk", "bed"], ROOMS) == "bedroom"
    assert prior_label(["desk", "bed", "laptop", "laptop"], ROOMS) == "bedroom"
    assert prior_label(["desk", "bed", "laptop", "laptop", "laptop"], ROOMS) == "office"
    with pytest.raises(ValueError, match="garage"):
        prior_label(["bed"], ["bedroom", "garage"])
    with pytest.raises(ValueError, match="non-empty"):
        prior_label(["bed"], [])


def test_the_prompt_has_the_objects_the_candidates_and_the_answer_format():
    paper = label_prompt(["table", "mug", "mug", "counter"], ["kitchen", "office"])
    assert [m["role"] for m in paper] == ["system", "user"]
    assert "Label: <room label>" in paper[0]["content"] and "Guidelines" in paper[0]["content"]
    assert "counter, mug (2), table" in paper[1]["content"]
    assert "Candidate room labels: kitchen, office." in paper[1]["content"]
    compact = label_prompt(["table"], ["kitchen", "office"], fmt="compact")
    assert compact[1]["content"] == "objects table\nrooms kitchen, office"
    assert len(compact[0]["content"]) < len(paper[0]["content"]) // 3
    assert "none" in label_prompt([], ROOMS)[1]["content"]
    with pytest.raises(ValueError, match="fmt"):
        label_prompt(["table"], ROOMS, fmt="long")


@pytest.mark.parametrize(
    "text, label",
    [
        ("Label: kitchen", "kitchen"),
        ("label: Kitchen.", "kitchen"),
        ("The bed and pillows say bedroom.\nLabel: bedroom", "bedroom"),
        ("**Label:** living room", "living room"),
        ("Label: 'living  room'", "living room"),
    ],
)
def test_read_label_good_answers(text, label):
    assert read_label(text, ROOMS) == (label, None)


@pytest.mark.parametrize(
    "text, reason",
    [
        ("", "empty answer"),
        (None, "empty answer"),
        ("Label:", "empty answer"),
        ("kitchen", "no label"),
        ("Label: garage", "unknown label"),
        ("Label: the kitchen area", "unknown label"),
        ("Label: kitchen or office", "two labels"),
        ("Label: kitchen, living room", "two labels"),
        ("Label: kitchen\nLabel: office", "two labels"),
    ],
)
def test_read_label_bad_answers(text, reason):
    label, error = read_label(text, ROOMS)
    assert label is None and error.startswith(reason) and reason in LABEL_ERRORS


def test_a_label_outside_the_candidates_is_unknown():
    assert read_label("Label: bathroom", ["kitchen", "office"])[1].startswith("unknown label")


def test_the_answer_reads_back():
    for fmt in ("paper", "compact"):
        for room in ROOMS:
            assert read_label(label_answer(room, fmt), ROOMS) == (room, None)
    with pytest.raises(ValueError, match="garage"):
        label_answer("garage")


SPEC = {"rooms": [{"id": 0, "type": "kitchen", "box": [0, 0, 5, 5]}, {"id": 1, "type": "office", "box": [5, 0, 10, 5]}]}


def test_true_labels_and_accuracy():
    a, b, c = (
        Instance("mug-1", "mug", {(1, 1)}),
        Instance("plate-1", "plate", {(2, 2)}),
        Instance("desk-1", "desk", {(7, 1)}),
    )
    mixed = Region(frozenset(), ("desk-1", "mug-1", "plate-1"), (3.0, 1.0))
    assert true_label(mixed, [a, b, c], SPEC) == "kitchen"  # most members stand in the kitchen
    tie = Region(frozenset(), ("desk-1", "mug-1"), (4.0, 1.0))
    assert true_label(tie, [a, c], SPEC) == "kitchen"  # a tie: the lower room index
    empty = Region(frozenset({(6, 1), (7, 2), (8, 3), (2, 2)}), (), (6.0, 2.0))
    assert true_label(empty, [], SPEC) == "office"  # no members: where most of its cells are
    assert true_label(Region(frozenset({(5, 2)}), (), (5.0, 2.0)), [], SPEC) is None  # on the wall
    assert label_accuracy([("kitchen", "kitchen"), ("office", "kitchen"), (None, "office"), ("office", None)]) == 1 / 3
    assert label_accuracy([("office", None)]) is None


def test_prior_labels_on_generated_houses():
    pytest.importorskip("sklearn")
    from pipeline.kinds.scene.mapping import true_object_map, true_occupancy
    from pipeline.kinds.scene.rooms import connectivity_regions
    from pipeline.worlds import houses

    pairs = []
    for seed in range(6):
        spec = houses.generate_house(seed, 16, "goto")
        instances = true_object_map(spec, {"large": 1.5}).instances()
        by_id = {i.id: i for i in instances}
        for region in connectivity_regions(*true_occupancy(spec), instances):
            pairs.append(
                (prior_label([by_id[m].cls for m in region.members], ROOMS), true_label(region, instances, spec))
            )
    assert len(pairs) == 18 and all(t is not None for _, t in pairs)
    # the houses put some furniture in rooms it is unlikely in (a toilet in a corridor): not perfect, far above
    # chance (1/6)
    assert label_accuracy(pairs) >= 0.6
