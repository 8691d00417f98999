"""The house's own MiniGrid object types: furniture (multi-cell obstacles) and small pickable objects.

Every name is registered as a MiniGrid object type (appended to ``OBJECT_TO_IDX`` /
``IDX_TO_OBJECT`` after the built-ins), so MiniGrid's own egocentric encoding
(``obs["image"]``: type index, color index, state) carries the class and the agent's map
is built from that view alone. Registration is idempotent and extends the same dicts
minigrid imported everywhere; the built-in vocabulary is registered in a fixed order at
import, so its indices are the same in every process. ``WorldObj.decode`` is extended
too, so ``Grid.decode`` (and ``MiniGridEnv.agent_sees``) understand the new types.

This module imports minigrid: import it lazily from code other task kinds load.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from minigrid.core import constants
from minigrid.core.world_object import WorldObj
from minigrid.utils.rendering import fill_coords, point_in_circle, point_in_rect

from pipeline.worlds import vocabulary

# The registered names, kept on minigrid's constants module so a reload of this module keeps them
if not hasattr(constants, "house_types"):
    constants.house_types = {"furniture": set(), "small": set()}
FURNITURE_TYPES: set[str] = constants.house_types["furniture"]
SMALL_TYPES: set[str] = constants.house_types["small"]
BUILTIN_TYPES = frozenset(("unseen", "empty", "wall", "floor", "door", "key", "ball", "box", "goal", "lava", "agent"))


def _register(name: str, kind: set[str], other: set[str]) -> None:
    if name in BUILTIN_TYPES:
        raise ValueError(f"{name!r} is a built-in MiniGrid object type: a house object needs a name of its own")
    if name in other:
        raise ValueError(f"{name!r} is registered both as furniture and as a small object")
    kind.add(name)
    if name not in constants.OBJECT_TO_IDX:
        idx = max(constants.OBJECT_TO_IDX.values()) + 1
        if idx > 255:  # the encoding is uint8
            raise ValueError(f"cannot register {name!r}: MiniGrid's uint8 encoding holds at most 256 object types")
        constants.OBJECT_TO_IDX[name] = idx
        constants.IDX_TO_OBJECT[idx] = name


def register_types(furniture: Iterable[str] = (), objects: Iterable[str] = ()) -> None:
    """Register furniture and small-object names (beyond the built-in vocabulary) as MiniGrid types; idempotent."""
    for name in furniture:
        _register(name, FURNITURE_TYPES, SMALL_TYPES)
    for name in objects:
        if name not in ("key", "ball", "box"):
            _register(name, SMALL_TYPES, FURNITURE_TYPES)


class Furniture(WorldObj):
    """One cell of a furniture piece: blocks the agent, cannot be picked up, does not hide what is behind it."""

    def __init__(self, type: str, color: str | None = None):
        register_types(furniture=[type])
        super().__init__(type, color or vocabulary.furniture_info(type)["color"])

    def render(self, img: np.ndarray) -> None:
        fill_coords(img, point_in_rect(0.03, 1, 0.03, 1), vocabulary.furniture_info(self.type)["rgb"])


class SmallObject(WorldObj):
    """A small house object (a mug, a book): one cell, blocks the agent, can be picked up and put down."""

    def __init__(self, type: str, color: str | None = None):
        register_types(objects=[type])
        super().__init__(type, color or vocabulary.object_info(type)["color"])

    def can_pickup(self) -> bool:
        return True

    def render(self, img: np.ndarray) -> None:
        rgb = vocabulary.object_info(self.type)["rgb"]
        fill_coords(img, point_in_circle(0.5, 0.5, 0.3), rgb)
        fill_coords(img, point_in_rect(0.3, 0.7, 0.72, 0.82), (255, 255, 255))  # a base, to tell it from a ball


if "_builtin_decode" not in WorldObj.__dict__:  # minigrid's own decode, kept once however often this module loads
    WorldObj._builtin_decode = staticmethod(WorldObj.decode)
_builtin_decode = WorldObj._builtin_decode


def _decode(type_idx: int, color_idx: int, state: int) -> WorldObj | None:
    name = constants.IDX_TO_OBJECT[type_idx]
    if name in FURNITURE_TYPES:
        return Furniture(name, constants.IDX_TO_COLOR[color_idx])
    if name in SMALL_TYPES:
        return SmallObject(name, constants.IDX_TO_COLOR[color_idx])
    return _builtin_decode(type_idx, color_idx, state)


WorldObj.decode = staticmethod(_decode)

register_types(vocabulary.FURNITURE, vocabulary.SMALL_OBJECTS)


def make_object(type: str, color: str, state: str | None = None) -> WorldObj:
    """The MiniGrid object for a house entry: furniture, a small object, a key/ball/box, a wall or a door."""
    from minigrid.core.world_object import Ball, Box, Door, Key, Wall

    if type == "wall":
        return Wall(color or "grey")
    if type == "door":
        if state not in ("open", "closed", "locked"):
            raise ValueError(f"a door's state must be open, closed or locked, got {state!r}")
        return Door(color, is_open=state == "open", is_locked=state == "locked")
    builtin = {"key": Key, "ball": Ball, "box": Box}
    if type in builtin:
        return builtin[type](color)
    if type in FURNITURE_TYPES:
        return Furniture(type, color)
    if type in SMALL_TYPES:
        return SmallObject(type, color)
    raise ValueError(f"unknown house object type {type!r}: register it first (objects.register_types)")
