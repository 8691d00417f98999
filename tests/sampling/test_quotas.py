"""FamilyPlan: quotas per split and bin, where a problem goes, and which size is drawn next."""

from __future__ import annotations

import random
from types import SimpleNamespace

from omegaconf import OmegaConf

from pipeline.families import load_family
from pipeline.sampling.quotas import FamilyPlan

SAMPLE = OmegaConf.create({"n": 20, "eval_ratio": 0.1, "bins": [0, 10, 20, float("inf")], "train_ratio": [2, 1, 1],
                           "generic": {"goal_atoms": {"min": 1, "max": 12}}})  # fmt: skip


def test_quotas_sizes_and_overrides_come_from_the_family_and_the_config():
    plan = FamilyPlan.for_family(load_family("bw_classic"), SAMPLE)  # family.yaml: length {max, bins, train_ratio}
    assert plan.labels == ["0-10", "10-20"] and plan.max_length == 20
    assert plan.quotas == {"train": [9, 9], "eval": [1, 1]}
    assert plan.sizes == list(range(3, 9))  # family.yaml's sizes, not the generic range
    generic = SimpleNamespace(length={}, unseen=True, size_range=lambda default: default)
    plan = FamilyPlan.for_family(generic, SAMPLE)
    assert plan.labels == ["0-10", "10-20", "20+"] and plan.max_length is None
    assert plan.quotas == {"train": [0, 0, 0], "eval": [7, 7, 6]}
    assert plan.sizes == list(range(1, 13))  # the config's generic range


def test_a_bin_fills_eval_first_then_train_and_is_full_after():
    plan = FamilyPlan([0, 10, float("inf")], {"train": [2, 0], "eval": [1, 1]}, range(1, 3), None)
    order = []
    while (split := plan.place(0)) is not None:
        order.append(split)
        plan.fill(split, 0)
    assert order == ["eval", "train", "train"]
    assert plan.unfilled() == {"eval": {"10+": 1}} and not plan.done()
    plan.fill("eval", 1)
    assert plan.done() and plan.unfilled() == {}
    assert plan.by_label(plan.filled) == {"train": {"0-10": 2, "10+": 0}, "eval": {"0-10": 1, "10+": 1}}


def test_steering_draws_the_sizes_that_land_in_the_missing_bins():
    plan = FamilyPlan([0, 10, float("inf")], {"train": [0, 5], "eval": [0, 0]}, range(1, 5), None)
    for _ in range(20):  # small sizes gave short plans, size 4 long ones
        for size in (1, 2, 3):
            plan.record(size, 3)
        plan.record(4, 15)
    plan.record(4, None)  # an unlabelled draw counts as a try that hit no bin
    rng = random.Random(0)
    picks = [plan.choose_size(rng) for _ in range(200)]
    assert picks.count(4) > 190
