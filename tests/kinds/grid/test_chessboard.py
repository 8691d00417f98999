"""M2C on hand-made maps (dilation, pooling, aggregation, what keep= drops), the board's text and its parser."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.kinds.grid.chessboard import board_text, count_tokens, m2c, m2c_loops, parse_board_text
from pipeline.worlds.board import CLASS0, FREE, OBSTACLE, UNEXPLORED, Board
from pipeline.worlds.semantic_map import SemanticMap


def explored_map(width: int, height: int, scale: int = 1) -> SemanticMap:
    smap = SemanticMap(width, height, scale)
    smap.explored[:] = True
    return smap


def put(smap: SemanticMap, name: str, rows, cols) -> None:
    """Set pixels of a class (or the obstacle channel) by pixel slices/indices."""
    if name == "obstacle":
        smap.obstacle[rows, cols] = True
    else:
        i = smap.class_index(name)  # first: adding a class replaces the channels array
        smap.channels[i, rows, cols] = True


def test_dilation_grows_an_obstacle_one_pixel_each_side():
    smap = explored_map(7, 7)
    put(smap, "obstacle", 3, 3)
    assert m2c(smap, None, dilation=0).cells_of("obstacle") == [(4, 4)]
    grown = m2c(smap, None, dilation=1)
    assert sorted(grown.cells_of("obstacle")) == [(x, y) for x in (3, 4, 5) for y in (3, 4, 5)]
    assert len(m2c(smap, None, dilation=2).cells_of("obstacle")) == 25


def test_dilation_grows_objects_but_not_doors_and_never_into_unexplored_pixels():
    smap = explored_map(7, 7)
    put(smap, "red ball", 1, 1)
    put(smap, "red closed door", 5, 5)
    smap.explored[:, 3:] = False  # the right part is unseen ...
    smap.explored[5, 5] = True  # ... but for the door itself
    board = m2c(smap, "red ball", dilation=1, keep="all")
    assert sorted(board.cells_of("red ball")) == [(x, y) for x in (1, 2, 3) for y in (1, 2, 3)]
    assert board.cells_of("red closed door") == [(6, 6)]  # a door is walked through: no margin around it
    assert board.code((1, 4)) == UNEXPLORED and board.code((6, 5)) == UNEXPLORED


def test_pooling_one_pixel_makes_the_cell_occupied():
    smap = explored_map(4, 3, scale=5)
    assert smap.shape == (15, 20)
    put(smap, "obstacle", 7, 13)  # pixel row 7, column 13: cell row 1, column 2 (0-indexed)
    board = m2c(smap, None)
    assert board.size == (3, 4)
    assert board.cells_of("obstacle") == [(2, 3)]
    # One explored pixel is enough to call its cell explored.
    smap.explored[:] = False
    smap.explored[0, 19] = True
    board = m2c(smap, None)
    assert board.code((1, 4)) == FREE and (board.cells == UNEXPLORED).sum() == 11


def test_aggregation_smaller_on_top_and_the_target_above_all():
    smap = explored_map(3, 3, scale=5)
    put(smap, "table", slice(0, 10), slice(0, 10))  # a 2×2-cell table
    put(smap, "mug", 2, 2)  # a one-pixel mug on it, in cell [1, 1]
    put(smap, "book", slice(5, 8), slice(5, 8))  # a 3×3-pixel book on cells [2, 2]
    board = m2c(smap, None, keep="all")
    assert board.name((1, 1)) == "mug" and board.name((2, 2)) == "book"  # smaller on top of bigger
    assert board.name((1, 2)) == "table" and board.name((2, 1)) == "table"
    # The table as the subgoal's object: on top of the smaller objects in its cells.
    on_top = m2c(smap, "table", keep="all")
    assert all(on_top.name(c) == "table" for c in [(1, 1), (1, 2), (2, 1), (2, 2)])
    # Objects over the obstacle channel: a wall under a mug is the mug.
    put(smap, "obstacle", slice(0, 15), slice(0, 5))
    assert m2c(smap, None, keep="all").name((1, 1)) == "mug"
    assert m2c(smap, None, keep="all").name((3, 1)) == "obstacle"


def test_keep_relevant_names_only_the_target_and_frees_passable_doors():
    smap = explored_map(5, 1)
    put(smap, "table", 0, 0)
    put(smap, "red closed door", 0, 1)
    put(smap, "blue locked door", 0, 2)
    put(smap, "mug", 0, 3)
    board = m2c(smap, "mug")
    assert board.classes == ("mug",)
    assert board.cells.tolist() == [[OBSTACLE, FREE, OBSTACLE, CLASS0, FREE]]
    door = m2c(smap, "red closed door")
    assert door.classes == ("red closed door",) and door.name((1, 2)) == "red closed door"
    assert m2c(smap, "apple").classes == ()  # a target not seen yet: not on the board
    everything = m2c(smap, "mug", keep="all")
    assert everything.classes == ("table", "red closed door", "blue locked door", "mug")
    assert [everything.name((1, y)) for y in range(1, 6)] == [*everything.classes, None]


def test_orientation_a_minigrid_cell_col3_row1_is_board_2_4():
    minigrid = pytest.importorskip("minigrid")
    del minigrid
    from minigrid.core.world_object import Ball
    from minigrid.envs import EmptyEnv

    from pipeline.worlds.semantic_map import full_map

    env = EmptyEnv(size=8)
    env.reset(seed=0)
    env.grid.set(3, 1, Ball("red"))  # MiniGrid (column 3, row 1)
    board = m2c(full_map(env), "red ball")
    text = board_text(board)
    assert "red ball: {[2, 4]}" in text.splitlines()
    assert text.splitlines()[0].startswith("obstacle: {[1, 1], [1, 2], ")
    assert parse_board_text(board_text(board, "compact"), "compact")["red ball"] == [(2, 4)]


def test_text_lists_neither_free_nor_unexplored_cells():
    cells = np.array([[OBSTACLE, FREE, UNEXPLORED], [CLASS0, FREE, OBSTACLE]], dtype=np.int16)
    board = Board(cells, ("red ball",))
    assert board_text(board) == "obstacle: {[1, 1], [2, 3]}\nred ball: {[2, 1]}"
    assert board_text(board, "compact") == "obstacle: 1,1 2,3\nred ball: 2,1"
    wall = Board(np.array([[OBSTACLE] * 2 + [FREE, OBSTACLE]], dtype=np.int16), ())
    assert board_text(wall, "compact") == "obstacle: 1,1 1,2 1,4"  # every cell spelled out


def random_board(rng: np.random.Generator, rows: int, cols: int) -> Board:
    classes = ("apple", "red closed door", "table", "mug")[: rng.integers(0, 4)]
    cells = rng.integers(UNEXPLORED, CLASS0 + len(classes), size=(rows, cols)).astype(np.int16)
    return Board(cells, tuple(classes))


@pytest.mark.parametrize("fmt", ["paper", "compact"])
def test_text_round_trip(fmt):
    rng = np.random.default_rng(1)
    for _ in range(30):
        board = random_board(rng, int(rng.integers(1, 12)), int(rng.integers(1, 12)))
        assert parse_board_text(board_text(board, fmt), fmt) == board.occupancy()


def test_parser_rejects_malformed_text():
    with pytest.raises(ValueError, match="line 2"):
        parse_board_text("obstacle: {[1, 1]}\nmug [1, 2]", "paper")
    with pytest.raises(ValueError, match="stray"):
        parse_board_text("mug: {[1, 2], 7}", "paper")
    with pytest.raises(ValueError, match="'1-'"):
        parse_board_text("mug: 1-", "compact")
    with pytest.raises(ValueError, match="'1:2'"):
        parse_board_text("mug: 1:2", "compact")
    with pytest.raises(ValueError, match="twice"):
        parse_board_text("mug: 1,1\nmug: 2,2", "compact")
    with pytest.raises(ValueError, match="fmt"):
        board_text(Board(np.zeros((1, 1), dtype=np.int16), ()), "json")


def test_count_tokens():
    assert count_tokens("obstacle: {[12, 34], [1, 2]}") == 15
    assert count_tokens("") == 0


def test_bad_settings_are_refused():
    smap = explored_map(3, 3)
    with pytest.raises(ValueError, match="keep"):
        m2c(smap, None, keep="some")
    with pytest.raises(ValueError, match="dilation"):
        m2c(smap, None, dilation=-1)


def random_map(rng: np.random.Generator, scale: int) -> SemanticMap:
    width, height = int(rng.integers(3, 10)), int(rng.integers(3, 10))
    smap = SemanticMap(width, height, scale)
    smap.explored[:] = rng.random(smap.shape) < 0.7
    smap.obstacle[:] = (rng.random(smap.shape) < 0.15) & smap.explored
    for name in ("table", "red closed door", "mug", "blue locked door")[: rng.integers(0, 5)]:
        i = smap.class_index(name)
        smap.channels[i] = (rng.random(smap.shape) < 0.1) & smap.explored
    return smap


def test_vectorized_filter_equals_the_loop_reference_on_random_maps():
    rng = np.random.default_rng(7)
    for trial in range(40):
        scale = int(rng.choice([1, 2, 5]))
        smap = random_map(rng, scale)
        target = rng.choice([None, "mug", "red closed door", "apple", *smap.classes])
        for dilation in (0, 1, 3):
            for keep in ("relevant", "all"):
                fast = m2c(smap, target, dilation, keep)
                slow = m2c_loops(smap, target, dilation, keep)
                assert fast == slow, (trial, scale, target, dilation, keep)
