"""``HouseEnv``: a MiniGrid env that rebuilds an episode spec's layout exactly, whatever made the spec.

Both task sources (procedural houses and BabyAI snapshots) write the same ``spec["house"]``
data (walls, doors, furniture, objects; positions ``(column, row)``), so the rest of the
pipeline drives one env class. The layout does not depend on the reset seed: every reset
gives the spec's state. This module imports minigrid: import it lazily.
"""

from __future__ import annotations

from minigrid.core.grid import Grid
from minigrid.core.mission import MissionSpace
from minigrid.minigrid_env import MiniGridEnv

from pipeline.worlds.objects import make_object, register_types


def build_grid(house: dict, width: int, height: int) -> Grid:
    """The MiniGrid grid of a spec's ``house`` data."""
    grid = Grid(width, height)
    for c, r in house["walls"]:
        grid.set(c, r, make_object("wall", house.get("wall_color", "grey")))
    for d in house["doors"]:
        grid.set(*d["pos"], make_object("door", d["color"], d["state"]))
    for f in house["furniture"]:
        for c, r in f["cells"]:
            grid.set(c, r, make_object(f["type"], f["color"]))
    for o in house["objects"]:
        grid.set(*o["pos"], make_object(o["type"], o["color"]))
    return grid


class HouseEnv(MiniGridEnv):
    """The env of one episode spec. ``self.episode`` is the spec (gymnasium's ``Env.spec`` is something else)."""

    def __init__(
        self, episode: dict, agent_view_size: int = 7, max_steps: int | None = None, render_mode=None, **kwargs
    ):
        try:
            width, height = (int(v) for v in episode["size"])
            house = episode["house"]
            instruction = episode["instruction"]
        except (KeyError, TypeError, ValueError) as e:
            raise ValueError(f"not an episode spec (needs size [w, h], house, instruction): {e!r}") from e
        register_types(furniture=[f["type"] for f in house["furniture"]], objects=[o["type"] for o in house["objects"]])
        self.episode = episode
        # the session's own step limit (Rules.max_steps) ends episodes; MiniGrid's is only a backstop
        steps = max_steps if max_steps is not None else 10 * width * height
        super().__init__(
            mission_space=MissionSpace(mission_func=lambda: instruction),
            width=width,
            height=height,
            max_steps=steps,
            see_through_walls=False,
            agent_view_size=agent_view_size,
            render_mode=render_mode,
            **kwargs,
        )

    def _gen_grid(self, width: int, height: int) -> None:
        self.grid = build_grid(self.episode["house"], width, height)
        self.agent_pos = tuple(int(v) for v in self.episode["agent"]["pos"])
        self.agent_dir = int(self.episode["agent"]["dir"])
        self.carrying = None
        self.mission = self.episode["instruction"]
