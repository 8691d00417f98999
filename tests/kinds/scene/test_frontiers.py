"""Frontiers on hand-made occupancy grids: detection, the three score rules, the blacklist, the random free goal."""

import math
import random

import numpy as np
import pytest

from pipeline.kinds.scene.frontiers import SCORES, Blacklist, Frontier, choose, find_frontiers, random_free_goal, score
from pipeline.kinds.scene.mapping import FREE, OCCUPIED, UNKNOWN

CODES = {"?": UNKNOWN, ".": FREE, "#": OCCUPIED}


def grid(*rows: str) -> np.ndarray:
    return np.array([[CODES[ch] for ch in row] for row in rows], dtype=np.int8)


# Agent at (1, 1). Three frontiers: a single unknown cell at (8, 1) (d = 7, n = 1), a 4x4 unknown block whose
# ten cells next to free floor are the frontier (the block's four inner cells and two right-edge cells behind the
# wall side are not), and a single far unknown cell at (10, 9) (d ~ 12.04, n = 1).
HOUSE = grid(
    "############",
    "#.......?..#",
    "#..........#",
    "#..........#",
    "#......????#",
    "#......????#",
    "#......????#",
    "#......????#",
    "#..........#",
    "#.........?#",
    "############",
)
AGENT = (1, 1)


def by_cell(frontiers, cell):
    return next(f for f in frontiers if cell in f.cells)


def test_find_frontiers_groups_unknown_cells_next_to_free_space():
    fs = find_frontiers(HOUSE, AGENT)
    assert len(fs) == 3
    near, block, far = by_cell(fs, (8, 1)), by_cell(fs, (7, 4)), by_cell(fs, (10, 9))
    assert near.cells == {(8, 1)} and near.size == 1 and near.distance == pytest.approx(7.0)
    ring = {(c, r) for c in range(7, 11) for r in range(4, 8)} - {(8, 5), (9, 5), (8, 6), (9, 6), (10, 5), (10, 6)}
    assert block.cells == ring and block.size == 10
    cols, rows = zip(*ring, strict=False)
    assert block.centroid == pytest.approx((sum(cols) / 10, sum(rows) / 10))
    assert block.distance == pytest.approx(math.hypot(block.centroid[0] - 1, block.centroid[1] - 1))
    assert far.distance == pytest.approx(math.hypot(9, 8))
    assert [f.distance for f in fs] == sorted(f.distance for f in fs)  # nearest first


def test_frontier_cells_are_grouped_8_connected():
    occ = grid(
        "#####",
        "#.?.#",
        "#..?#",
        "#####",
    )
    fs = find_frontiers(occ, (1, 1))
    assert len(fs) == 1 and fs[0].cells == {(2, 1), (3, 2)}  # diagonal neighbours: one frontier


def test_no_frontier_on_a_fully_known_map_and_unknown_behind_walls_is_none():
    occ = grid(
        "#####??",
        "#...#??",
        "#####??",
    )
    assert find_frontiers(occ, (1, 1)) == []


@pytest.mark.parametrize("rule, expected", [("intent", (8, 1)), ("printed", (10, 9)), ("mexplore", (7, 4))])
def test_each_score_rule_picks_its_frontier(rule, expected):
    fs = find_frontiers(HOUSE, AGENT)
    # The rules by hand: intent n - 50d (highest), printed 50d + n (highest), mexplore 3d - n (lowest).
    hand = {
        "intent": max(fs, key=lambda f: f.size - 50 * f.distance),
        "printed": max(fs, key=lambda f: 50 * f.distance + f.size),
        "mexplore": min(fs, key=lambda f: 3 * f.distance - f.size),
    }
    chosen = choose(fs, rule, 50.0)
    assert expected in chosen.cells and chosen is hand[rule]


def test_the_three_rules_disagree_on_this_map_and_alpha_matters():
    fs = find_frontiers(HOUSE, AGENT)
    assert len({choose(fs, rule, 50.0).centroid for rule in SCORES}) == 3
    assert (7, 4) in choose(fs, "intent", 0.0).cells  # without the distance term the largest frontier wins
    assert score(fs[0], "mexplore", 50.0) == pytest.approx(-(3 * fs[0].distance - fs[0].size))


def test_unknown_rule_is_an_error_naming_the_rules():
    with pytest.raises(ValueError, match="intent, printed, mexplore"):
        choose(find_frontiers(HOUSE, AGENT), "closest", 50.0)


def test_blacklisted_frontier_is_skipped_then_none_left():
    fs = find_frontiers(HOUSE, AGENT)
    black = Blacklist()
    black.add(by_cell(fs, (8, 1)))
    assert (7, 4) in choose(fs, "intent", 50.0, black).cells  # the next closest
    black.add(by_cell(fs, (7, 4)))
    black.add(by_cell(fs, (10, 9)))
    assert len(black) == 3
    assert choose(fs, "intent", 50.0, black) is None
    assert choose([], "intent", 50.0) is None


def test_blacklist_matches_a_recomputed_frontier_by_half_its_cells():
    black = Blacklist()
    black.add(Frontier(frozenset({(1, 1), (1, 2)}), (1.0, 1.5), 1.0, 2))
    half = Frontier(frozenset({(1, 1), (5, 5)}), (3.0, 3.0), 2.0, 2)
    less = Frontier(frozenset({(1, 2), (5, 5), (6, 6)}), (4.0, 4.0), 2.0, 3)
    assert black.excludes(half) and not black.excludes(less)


def test_random_free_goal_is_a_reachable_free_cell_or_none():
    occ = grid(
        "######",
        "#..#.#",
        "#?.#.#",
        "######",
    )
    reach = {(1, 1), (2, 1), (2, 2)}
    goals = {random_free_goal(occ, reach, random.Random(s), exclude={(1, 1)}) for s in range(30)}
    assert goals == {(2, 1), (2, 2)}  # never the unknown cell, the unreachable pocket or the excluded cell
    assert random_free_goal(occ, None, random.Random(0)) in {(1, 1), (2, 1), (2, 2), (4, 1), (4, 2)}
    assert random_free_goal(occ, {(1, 1)}, random.Random(0), exclude={(1, 1)}) is None
    a = random_free_goal(occ, None, random.Random(5))
    assert a == random_free_goal(occ, None, random.Random(5))  # seeded
