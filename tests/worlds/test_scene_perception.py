"""The scene kind's noisy detector: zero rates keep every detection, misses and ghosts follow their rates, the
object map's association precision and recall fall with the noise (benchmarks/orion_perception.py)."""

from __future__ import annotations

import random
from dataclasses import replace

import pytest

pytest.importorskip("minigrid")

from support.paths import load_benchmark

from pipeline.kinds.groups import group_config
from pipeline.kinds.scene.mapping import Detection, Instance, association_scores, size_class
from pipeline.worlds.perception import noisy_detections

SCENE = group_config("scene")
ZERO = replace(SCENE.noise, miss_near=0.0, miss_far=0.0, small_miss=0.0, confusion=0.0, jitter=0.0, false_positive=0.0)
CLASSES = ["mug", "cup", "book", "sofa", "table"]
FOUND = [Detection("mug", (3, 3)), Detection("sofa", (5, 3)), Detection("sofa", (6, 3))]
FREE = {(2, 3), (3, 4), (4, 4)}


def _noisy(noise, seed=0):
    return noisy_detections(FOUND, FREE, (3, 5), 6, noise, CLASSES, size_class, random.Random(seed), Detection)


def test_zero_rates_keep_every_detection_and_full_miss_drops_them():
    assert _noisy(ZERO) == FOUND
    assert _noisy(replace(ZERO, miss_near=1.0, miss_far=1.0)) == []
    ghosts = _noisy(replace(ZERO, false_positive=1.0))
    assert ghosts[:3] == FOUND and {d.cell for d in ghosts[3:]} == FREE  # one on each free cell in view


def test_confusion_stays_within_the_size_class_and_jitter_moves_to_free_cells():
    confused = _noisy(replace(ZERO, confusion=1.0))
    assert [size_class(d.cls) for d in confused] == [size_class(d.cls) for d in FOUND]
    assert all(d.cls != f.cls for d, f in zip(confused, FOUND, strict=True) if size_class(f.cls) != "other")
    moved = _noisy(replace(ZERO, jitter=1.0))
    assert moved[0].cell in FREE and moved[0].cls == "mug"  # the mug's free neighbours
    assert moved[1:] == FOUND[1:]  # the sofa cells have no free neighbour in view: they stay


def test_association_counts_a_split_object_and_a_ghost_against_precision():
    spec = {
        "house": {
            "furniture": [{"type": "sofa", "color": "grey", "cells": [[5, 3], [6, 3]], "room": 0}],
            "objects": [{"type": "mug", "color": "grey", "pos": [3, 3]}],
            "doors": [],
            "walls": [],
        }
    }
    right = [Instance("sofa-1", "sofa", {(5, 3), (6, 3)}), Instance("mug-1", "mug", {(3, 3)})]
    known = {(3, 3), (5, 3), (6, 3)}
    assert association_scores(right, spec, known) == {"association_precision": 1.0, "association_recall": 1.0}
    split = [
        Instance("sofa-1", "sofa", {(5, 3)}),
        Instance("sofa-2", "sofa", {(6, 3)}),
        Instance("cup-1", "cup", {(3, 3)}),
    ]
    got = association_scores(split, spec, known)
    assert got == {"association_precision": round(1 / 3, 4), "association_recall": 0.5}


def test_the_benchmark_sees_association_fall_with_noise():
    bench = load_benchmark("orion_perception")
    rows = bench.measure([0.0, 2.0], episodes=3, size=14, steps=60)
    clean, noisy = rows
    assert clean["precision"] == clean["recall"] == 1.0  # ground truth: every instance right, every object found
    assert noisy["precision"] < clean["precision"] and noisy["recall"] < clean["recall"]
