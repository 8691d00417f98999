"""The semantic map: class names, egocentric views into the world frame, rewrites of changed cells, the full map."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("minigrid")

from minigrid.core.actions import Actions
from minigrid.core.world_object import Ball, Door, Key, Wall
from minigrid.envs import EmptyEnv, FetchEnv, MultiRoomEnv

from pipeline.worlds.board import OBSTACLE_NAME
from pipeline.worlds.semantic_map import SemanticMap, class_name, full_map, object_name


def cells_of(smap: SemanticMap, name: str) -> set[tuple[int, int]]:
    """MiniGrid (col, row) cells of a class (scale 1)."""
    if name not in smap.classes:
        return set()
    rows, cols = np.nonzero(smap.channels[smap.classes.index(name)])
    return {(int(c), int(r)) for r, c in zip(rows, cols, strict=False)}


def observe(env, smap: SemanticMap) -> None:
    smap.update(env.gen_obs()["image"], env.agent_pos, env.agent_dir)


def empty_env(size: int = 9, pos=(1, 1), direction: int = 0) -> EmptyEnv:
    env = EmptyEnv(size=size, agent_start_pos=pos, agent_start_dir=direction)
    env.see_through_walls = False  # EmptyEnv sees through walls by default; a house's agent does not
    env.reset(seed=0)
    return env


def assert_agrees_with_grid(env, smap: SemanticMap) -> None:
    """Every explored pixel says what env.grid says there (walls, named classes, floor)."""
    truth = full_map(env, smap.scale)
    seen = smap.explored
    assert seen.any()
    np.testing.assert_array_equal(smap.obstacle[seen], truth.obstacle[seen])
    for name in set(smap.classes) | set(truth.classes):
        mine = smap.channels[smap.classes.index(name)] if name in smap.classes else np.zeros_like(seen)
        true = truth.channels[truth.classes.index(name)] if name in truth.classes else np.zeros_like(seen)
        np.testing.assert_array_equal(mine[seen], true[seen], err_msg=name)


def test_class_names():
    assert class_name("wall", "grey", 0) == OBSTACLE_NAME
    assert class_name("lava", "red", 0) == OBSTACLE_NAME
    for free in ("empty", "floor", "goal", "unseen"):
        assert class_name(free, "green", 0) is None
    assert class_name("door", "red", 0) == "red open door"
    assert class_name("door", "red", 1) == "red closed door"
    assert class_name("door", "blue", 2) == "blue locked door"
    assert class_name("door", "blue", "locked") == "blue locked door"  # the spec's state names work too
    assert class_name("key", "yellow", 0) == "yellow key"
    assert class_name("ball", "red", 0) == "red ball"
    assert class_name("box", "purple", 0) == "purple box"
    assert class_name("table", "grey", 0) == "table"  # the house's own types: their type name
    with pytest.raises(ValueError, match="door state"):
        class_name("door", "red", 3)
    with pytest.raises(ValueError, match="door state"):
        class_name("door", "red", "ajar")
    assert object_name(Key("yellow")) == "yellow key"
    assert object_name(Door("red", is_locked=True)) == "red locked door"
    assert object_name(None) is None


def test_ball_seen_lands_where_the_grid_has_it_after_turning():
    env = empty_env(size=9, pos=(4, 4), direction=0)
    env.grid.set(2, 4, Ball("red"))  # two columns left of the agent: behind it
    smap = SemanticMap(env.width, env.height)
    observe(env, smap)
    assert "red ball" not in smap.classes  # facing right, the view starts at the agent's column
    assert not smap.explored[:, :4].any()
    env.step(Actions.left)
    env.step(Actions.left)  # now facing left
    assert env.agent_dir == 2
    observe(env, smap)
    assert cells_of(smap, "red ball") == {(2, 4)}
    assert smap.explored[4, 4] and not smap.obstacle[4, 4]  # the agent's own cell: explored floor
    assert_agrees_with_grid(env, smap)


@pytest.mark.parametrize("direction", range(4))
def test_every_heading_maps_the_view_into_the_world(direction):
    env = empty_env(size=11, pos=(5, 5), direction=direction)
    balls = {"red": (5, 2), "green": (8, 5), "blue": (5, 8), "yellow": (2, 5)}  # 3 up, right, down, left
    for color, (col, row) in balls.items():
        env.grid.set(col, row, Ball(color))
    smap = SemanticMap(env.width, env.height)
    observe(env, smap)
    behind = {0: "yellow", 1: "red", 2: "green", 3: "blue"}[direction]
    # The 7×7 view reaches 6 cells ahead and 3 to each side: three balls in sight, each where the grid has it.
    for color, cell in balls.items():
        assert cells_of(smap, f"{color} ball") == (set() if color == behind else {cell}), color
    assert_agrees_with_grid(env, smap)


def test_cells_behind_a_wall_stay_unexplored():
    env = empty_env(size=11, pos=(2, 5), direction=0)
    for row in range(1, 10):
        env.grid.set(4, row, Wall())  # a full wall two cells ahead of the agent
    env.grid.set(6, 5, Ball("red"))  # behind the wall, inside the 7×7 view's reach
    smap = SemanticMap(env.width, env.height)
    observe(env, smap)
    assert smap.explored[5, 4] and smap.obstacle[5, 4]  # the wall itself is seen
    assert not smap.explored[:, 5:].any()  # nothing behind it
    assert "red ball" not in smap.classes
    assert_agrees_with_grid(env, smap)


def test_view_cells_off_the_grid_are_dropped():
    env = empty_env(size=6, pos=(1, 1), direction=3)  # facing the top wall: most of the view is off the grid
    smap = SemanticMap(env.width, env.height)
    observe(env, smap)
    assert smap.explored[0, 0:4].all() and smap.obstacle[0, 0:4].all()  # the wall row it sees
    assert_agrees_with_grid(env, smap)


def test_picked_up_object_disappears_and_the_carrier_cell_is_free():
    env = empty_env(size=7, pos=(2, 2), direction=0)
    env.grid.set(3, 2, Key("yellow"))
    smap = SemanticMap(env.width, env.height)
    observe(env, smap)
    assert cells_of(smap, "yellow key") == {(3, 2)}
    env.step(Actions.pickup)
    assert env.carrying is not None
    observe(env, smap)  # MiniGrid draws the carried key at the agent's cell in the view
    assert cells_of(smap, "yellow key") == set()
    assert smap.explored[2, 3] and not smap.obstacle[2, 3]
    assert_agrees_with_grid(env, smap)


def test_door_that_opens_changes_class():
    env = empty_env(size=7, pos=(2, 2), direction=0)
    env.grid.set(3, 2, Door("red", is_open=False))
    smap = SemanticMap(env.width, env.height)
    observe(env, smap)
    assert cells_of(smap, "red closed door") == {(3, 2)}
    env.step(Actions.toggle)
    observe(env, smap)
    assert cells_of(smap, "red closed door") == set()
    assert cells_of(smap, "red open door") == {(3, 2)}
    assert smap.classes == ["red closed door", "red open door"]  # first sight order; the old channel stays, empty


@pytest.mark.parametrize(
    "make", [lambda: FetchEnv(size=8, numObjs=4), lambda: MultiRoomEnv(minNumRooms=2, maxNumRooms=3)]
)
def test_random_walk_map_always_agrees_with_the_grid(make):
    env = make()
    env.reset(seed=3)
    rng = np.random.default_rng(0)
    smap = SemanticMap(env.width, env.height)
    observe(env, smap)
    actions = [Actions.left, Actions.right, Actions.forward, Actions.forward, Actions.toggle, Actions.pickup]
    for _ in range(60):
        env.step(actions[rng.integers(len(actions))])
        observe(env, smap)
        assert_agrees_with_grid(env, smap)


def test_scale_fills_every_pixel_of_a_cell():
    env = empty_env(size=7, pos=(2, 2), direction=0)
    env.grid.set(3, 2, Ball("red"))
    smap = SemanticMap(env.width, env.height, scale=5)
    assert smap.shape == (35, 35)
    observe(env, smap)
    ball = smap.channels[smap.classes.index("red ball")]
    assert ball[10:15, 15:20].all() and ball.sum() == 25
    assert smap.obstacle[0:5, 10:].all() and not smap.explored[:, :10].any()  # top wall from col 2, 5 px deep
    assert_agrees_with_grid(env, smap)


def test_full_map_is_the_grid_everything_explored():
    env = FetchEnv(size=8, numObjs=3)
    env.reset(seed=1)
    smap = full_map(env)
    assert smap.explored.all()
    for col in range(env.width):
        for row in range(env.height):
            obj = env.grid.get(col, row)
            name = object_name(obj)
            assert bool(smap.obstacle[row, col]) == (name == OBSTACLE_NAME)
            named = {c for c in smap.classes if smap.channels[smap.classes.index(c), row, col]}
            assert named == ({name} if name not in (None, OBSTACLE_NAME) else set())


def test_bad_input_is_refused_with_a_clear_message():
    smap = SemanticMap(5, 5)
    with pytest.raises(ValueError, match="view, view, 3"):
        smap.update(np.zeros((7, 6, 3), dtype=np.uint8), (2, 2), 0)
    with pytest.raises(ValueError, match="agent_dir"):
        smap.update(np.zeros((7, 7, 3), dtype=np.uint8), (2, 2), 4)
    with pytest.raises(ValueError, match="IDX_TO_OBJECT"):
        smap.write(np.array([1]), np.array([1]), np.array([[250, 0, 0]]))
    with pytest.raises(ValueError, match="scale"):
        SemanticMap(5, 5, scale=0)


def test_house_views_carry_the_house_classes():
    """A procedural house (custom furniture and object types registered into minigrid): a random walk's map
    agrees with the grid everywhere it has seen, and names the house's own classes."""
    world = pytest.importorskip("pipeline.worlds.houses")
    spec = world.generate_house(1, 16, "pickup")
    env = world.make_env(spec)
    env.reset()
    grid_env = env.unwrapped
    smap = SemanticMap(grid_env.width, grid_env.height)
    rng = np.random.default_rng(1)
    actions = [Actions.left, Actions.right, Actions.forward, Actions.forward, Actions.forward, Actions.toggle]
    for _ in range(80):
        env.step(actions[rng.integers(len(actions))])
        observe(grid_env, smap)
    assert_agrees_with_grid(grid_env, smap)
    house = {o["class"] for o in world.full_objects(spec)}
    assert set(smap.classes) & (house - {o for o in house if o.endswith("door")}), smap.classes
