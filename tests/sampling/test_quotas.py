"""FamilyPlan: quotas per split and bin, where a problem goes, and which size is drawn next."""

from __future__ import annotations

import random
from itertools import pairwise
from pathlib import Path
from types import SimpleNamespace

from omegaconf import OmegaConf

from pipeline.families import load_family
from pipeline.sampling.bins import bin_labels, bin_of
from pipeline.sampling.quotas import FamilyPlan, family_counts, length_problems

SAMPLE = OmegaConf.create(
    {
        "n": 20,
        "eval_ratio": 0.1,
        "bins": [0, 10, 20, float("inf")],
        "train_ratio": [2, 1, 1],
        "eval_lengths": "uniform",
        "generic": {"goal_atoms": {"min": 1, "max": 12}},
        "counts": {},  # every key the sample schema requires is there, as in a composed config
        "families": {},
    }
)


def test_quotas_sizes_and_overrides_come_from_the_family_and_the_config():
    plan = FamilyPlan.for_family(load_family("bw_hard"), SAMPLE)  # family.yaml: length {max}; bins from the config
    assert plan.labels == ["0-10", "10-20", "20+"] and plan.max_length == 60
    assert plan.quotas == {"train": [9, 5, 4], "eval": [1, 1, 0]}
    assert plan.sizes == list(range(3, 25))  # family.yaml's sizes, not the generic range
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


PAPER = OmegaConf.create(
    {
        "n": 30,
        "eval_ratio": 0.1,
        "bins": [0, 10, 20, 30, float("inf")],
        "train_ratio": [6, 2, 1, 1],
        "eval_lengths": "uniform",
        "families": {},
        "generic": {"goal_atoms": {"min": 1, "max": 12}},
        # B.3.1: SFT examples per family and the held-out examples (80, 340, 227: an eval ratio of 0.1)
        "counts": {
            "bw_classic": {"train": 2038, "eval": 227},
            "bw_hard": {"train": 3048, "eval": 340},
            "bw_align": {"train": 719, "eval": 80},
        },
    }
)


def test_per_family_counts_give_the_papers_numbers():
    for name, (train, held_out) in {"bw_classic": (2038, 227), "bw_hard": (3048, 340), "bw_align": (719, 80)}.items():
        plan = FamilyPlan.for_family(load_family(name), PAPER)
        assert (sum(plan.quotas["train"]), sum(plan.quotas["eval"])) == (train, held_out), name
        assert plan.total == train + held_out
    # a family the map does not name keeps n and eval_ratio; an unseen one evaluates all of its n
    assert family_counts(load_family("bw_hard"), SAMPLE) == (18, 2)
    assert family_counts(load_family("prepare_experiment"), PAPER) == (0, 30)


def test_bw_hard_is_6_2_1_1_up_to_60():
    plan = FamilyPlan.for_family(load_family("bw_hard"), PAPER)
    assert plan.quotas["train"] == [1829, 609, 305, 305] and plan.labels == ["0-10", "10-20", "20-30", "30+"]
    assert plan.bin(60) == 3 and plan.max_length == 60


def test_bw_align_is_uniform_over_0_to_60_and_labelled_by_the_papers_intervals():
    plan = FamilyPlan.for_family(load_family("bw_align"), PAPER)
    train, held_out = plan.quotas["train"], plan.quotas["eval"]
    assert len(train) == 6 and max(train) - min(train) <= 1 and sum(train) == 719
    assert max(held_out) - min(held_out) <= 1 and sum(held_out) == 80
    assert plan.edges == [0, 10, 20, 30, 40, 50, 60]
    assert plan.bin(60) == 5 and plan.bin(61) is None  # 60 kept, in the last (closed) bin
    assert [plan.label(x) for x in (0, 9, 10, 29, 30, 45, 60)] == [
        "0-10",
        "0-10",
        "10-20",
        "20-30",
        "30+",
        "30+",
        "30+",
    ]


def test_bw_classic_is_roughly_normal_over_0_to_20_and_keeps_20():
    plan = FamilyPlan.for_family(load_family("bw_classic"), PAPER)
    train = plan.quotas["train"]
    assert plan.bin(20) == len(train) - 1 and plan.max_length == 20  # a problem of length 20 has a bin
    assert plan.label(20) == "10-20" and plan.label(8) == "0-10" and plan.label(10) == "10-20"
    peak = train.index(max(train))
    assert plan.edges[peak] == 10  # the mode is at 10 steps
    assert all(a <= b for a, b in pairwise(train[1 : peak + 1]))  # rising to the mode ...
    assert all(a >= b for a, b in pairwise(train[peak:]))  # ... falling after it
    assert train[-1] > 0 and train[0] == 0  # 18-20 (and 20) drawn; length 0 not
    # the held-out split has the training data's shape, not a uniform one
    assert plan.quotas["eval"][peak] > plan.quotas["eval"][1] > 0


def test_the_closed_last_bin_holds_its_upper_edge_only_when_asked():
    assert bin_of(20, [0, 10, 20]) is None and bin_of(20, [0, 10, 20], closed=True) == 1
    assert bin_of(21, [0, 10, 20], closed=True) is None and bin_of(10, [0, 10, 20], closed=True) == 1
    assert bin_labels([0, 10, 20]) == ["0-10", "10-20"]  # the label is the same, closed or not


def _family(**length):
    return SimpleNamespace(name="fam", path=Path("/x/fam"), length=length, unseen=False)


def test_length_settings_are_checked_with_the_file_and_key_named():
    assert length_problems(_family(bins=[0, 10, 20], train_ratio=[1, 1], closed=True, labels=[0, 20]), SAMPLE) == []
    problems = length_problems(_family(bins=[0, 10, 20], train_ratio=[1, 1, 1], eval_ratio=[1, -1], bad=1), SAMPLE)
    assert any("fam/family.yaml: length.bad: unknown key" in p for p in problems)
    assert any("length.train_ratio has 3 weights for 2 bins" in p for p in problems)
    assert any("length.eval_ratio=[1, -1]: expected weights >= 0" in p for p in problems)
    assert length_problems(_family(bins=[0, 5, 10]), SAMPLE)[0].endswith(
        "give train_ratio for them (sample.train_ratio has 3)"
    )
    straddles = length_problems(_family(bins=[0, 5, 15], train_ratio=[1, 1], labels=[0, 10, 20]), SAMPLE)
    assert straddles and "quota bin 5-15 is not inside one label bin" in straddles[0]
    # a closed last quota bin [5, 10] holds 10, which a label bin [0, 10) does not
    top = length_problems(_family(bins=[0, 5, 10], train_ratio=[1, 1], closed=True, labels=[0, 10, 20]), SAMPLE)
    assert top and "quota bin 5-10" in top[0]
    unseen = SimpleNamespace(name="u", path=Path("/x/u"), length={}, unseen=True)
    counted = OmegaConf.merge(SAMPLE, {"counts": {"u": {"train": 5, "eval": 5}}})
    assert length_problems(unseen, counted) == ["sample.counts.u.train=5: an unseen family has no training problems"]


def test_the_eval_split_is_uniform_or_shaped_like_the_training_data():
    assert FamilyPlan.for_family(load_family("bw_hard"), PAPER).quotas["eval"] == [85, 85, 85, 85]
    like_train = OmegaConf.merge(PAPER, {"eval_lengths": "train"})
    assert FamilyPlan.for_family(load_family("bw_hard"), like_train).quotas["eval"] == [204, 68, 34, 34]


SMALL = {
    "sizes": {"min": 3, "max": 5},
    "length": {
        "max": 16,
        "bins": [0, 4, 8, 12, 16],
        "closed": True,
        "train_ratio": [1, 10, 8, 1],
        "eval_ratio": [1, 1, 1, 1],
    },
}


def test_sample_families_replace_the_folders_sizes_and_length_for_sampling():
    from pipeline.sampling.quotas import as_sampled

    family = load_family("bw_classic")
    sample = OmegaConf.merge(
        PAPER, {"counts": {"bw_classic": {"train": 200, "eval": 40}}, "families": {"bw_classic": SMALL}}
    )
    sampled = as_sampled(family, sample)
    assert sampled.sizes == {"min": 3, "max": 5} and sampled.length == SMALL["length"]
    assert isinstance(sampled.length, dict) and not OmegaConf.is_config(sampled.length)  # plain, as family.yaml's
    # the same family everywhere else; the folder's own record is untouched
    assert (sampled.name, sampled.domain_file, sampled.generator, sampled.task_types) == (
        family.name,
        family.domain_file,
        family.generator,
        family.task_types,
    )
    assert family.sizes == {"min": 3, "max": 8} and family.length["max"] == 20
    plan = FamilyPlan.for_family(family, sample)
    assert plan.sizes == [3, 4, 5] and plan.max_length == 16 and plan.labels == ["0-4", "4-8", "8-12", "12-16"]
    assert plan.quotas == {"train": [10, 100, 80, 10], "eval": [10, 10, 10, 10]}
    assert plan.bin(16) == 3  # closed: 16 is kept
    # another family, or none given, is sampled as its folder says
    assert as_sampled(load_family("bw_hard"), sample) == load_family("bw_hard")
    assert as_sampled(family, PAPER) is family
    # sizes alone keep the folder's length
    only_sizes = as_sampled(
        family, OmegaConf.merge(PAPER, {"families": {"bw_classic": {"sizes": {"min": 3, "max": 3}}}})
    )
    assert only_sizes.sizes == {"min": 3, "max": 3} and only_sizes.length == family.length


def test_bad_sample_families_entries_are_reported_with_the_key_path():
    family = load_family("bw_classic")

    def problems(given):
        return length_problems(family, OmegaConf.merge(PAPER, {"families": {"bw_classic": given}}))

    assert problems(SMALL) == []
    assert problems({"sizes": {"min": 3, "max": 5}, "labeler": "optimal"}) == [
        "sample.families.bw_classic.labeler: unknown key; known: sizes, length, generator_args"
    ]
    for sizes in (
        {"min": 5, "max": 3},
        {"min": 0, "max": 3},
        {"min": 3},
        {"min": 3, "max": 4.5},
        {"min": True, "max": 3},
        {"min": 3, "max": 5, "step": 1},
    ):
        [said] = problems({"sizes": sizes})
        assert said.startswith(f"sample.families.bw_classic.sizes={sizes!r}: expected {{min: N, max: M}}"), said
    [said] = length_problems(family, OmegaConf.merge(PAPER, {"families": {"bw_classic": {"sizes": "3-5"}}}))
    assert said.startswith("sample.families.bw_classic.sizes='3-5': expected")
    # the length given is checked as family.yaml's is, under its own key path
    bad = problems({"length": {"bins": [0, 4, 8], "train_ratio": [1, 1, 1], "colour": 1}})
    assert (
        "sample.families.bw_classic.length.colour: unknown key; known: max, bins, closed, train_ratio, "
        "eval_ratio, labels" in bad
    )
    assert "sample.families.bw_classic.length.train_ratio has 3 weights for 2 bins" in bad
    assert not any("family.yaml" in p for p in bad)
    # sizes alone: the folder's length is checked, and named as the folder's
    assert problems({"sizes": {"min": 3, "max": 3}}) == []
