from __future__ import annotations

import random
from collections import Counter

from support.paths import REPO

from pipeline.generators.blocksworld import (
    canonical,
    generate,
    generate_align,
    lah_weights,
    random_towers,
    sample_task,
    state_count,
    uniform_towers,
)
from pipeline.pddl import domain_task, parse_task

BW = (REPO / "domains" / "bw_hard" / "domain.pddl").read_text()
ALIGN = (REPO / "domains" / "bw_align" / "domain.pddl").read_text()


class _Family:
    name = "test"


def test_state_counts_are_the_known_sequence():
    # Sets of lists (OEIS A000262): 1, 3, 13, 73, 501, 4051.
    assert [state_count(n) for n in range(1, 7)] == [1, 3, 13, 73, 501, 4051]
    assert lah_weights(3) == (6, 6, 1)


def test_uniform_towers_are_uniform_and_naive_ones_are_not():
    blocks = ["a", "b", "c"]
    n = 13_000
    uniform = Counter(canonical(uniform_towers(blocks, random.Random(i))) for i in range(n))
    assert len(uniform) == 13
    # Each state expects 1000 draws; 5 standard deviations is about 150.
    assert all(850 < c < 1150 for c in uniform.values()), uniform
    naive = Counter(canonical(random_towers(blocks, random.Random(i))) for i in range(n))
    assert max(naive.values()) > 1.3 * min(naive.values())


def test_task_types():
    rng = random.Random(0)
    init, goal = sample_task(rng, 6, "stack")
    assert all(len(t) == 1 for t in init) and canonical(init) != canonical(goal)
    init, goal = sample_task(rng, 6, "unstack")
    assert all(len(t) == 1 for t in goal) and canonical(init) != canonical(goal)
    init, goal = sample_task(rng, 6, "reorder")
    assert canonical(init) != canonical(goal)


def test_drafts_parse_and_match_their_atoms():
    """The structured atoms of a draft equal what unified-planning reads from its text."""
    for gen, domain in ((generate, BW), (generate_align, ALIGN)):
        dom = domain_task(domain)
        for seed in range(5):
            d = gen(random.Random(seed), 4 + seed, "reorder", _Family)
            parsed = parse_task(domain, d.problem).strips
            built = dom.instance(d.objects, d.init, d.goal_pos, d.goal_neg)
            assert parsed.init_atoms == built.init_atoms
            assert set(parsed.goal_pos) == set(built.goal_pos)
            assert parsed.objects == built.objects
            assert {a.text for a in parsed.ground_actions()} == {a.text for a in built.ground_actions()}


def test_generation_is_deterministic():
    a = generate(random.Random(3), 8, "reorder", _Family).problem
    b = generate(random.Random(3), 8, "reorder", _Family).problem
    assert a == b
