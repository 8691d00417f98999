"""The semantic map (R2C §3.1.2): what the agent has seen of the house, accumulated from its egocentric views.

The paper's map is an allocentric ``(C + 2) × M × M`` binary grid: one channel per object
class seen so far, one for obstacles, one for explored space. Ours is the same at ``scale``
map pixels per MiniGrid cell (``M = cells × scale``; the paper's ``M / W`` is 5): every pixel
of a cell carries that cell's content, so ``scale`` only matters to the chessboard's
dilation and pooling (the grid kind's environment filter, M2C). Arrays are indexed
``[row, column]`` (pixel rows down, columns right), the board's orientation.

:meth:`SemanticMap.update` reads only MiniGrid's partial observation (``obs["image"]``) and
the agent's pose, never ``env.grid``: full-state access is for oracles and scoring, through
:func:`full_map`. :func:`class_name` is the one place that names things.
"""

from __future__ import annotations

import numpy as np

from pipeline.worlds.board import OBSTACLE_NAME

# MiniGrid types that block without a name worth giving, and those that are floor.
OBSTACLE_TYPES = frozenset({"wall", "lava"})
FREE_TYPES = frozenset({"empty", "floor", "goal", "unseen", "agent"})
DOOR_STATES = ("open", "closed", "locked")  # MiniGrid's door state in the encoding: 0, 1, 2
COLORED_TYPES = frozenset({"key", "ball", "box"})  # named "<color> <type>" as BabyAI's instructions do

# MiniGrid's DIR_TO_VEC: 0 right (+col), 1 down (+row), 2 left, 3 up; (dcol, drow).
DIR_VEC = ((1, 0), (0, 1), (-1, 0), (0, -1))


def view_positions(agent_pos, agent_dir: int, view: int) -> tuple[np.ndarray, np.ndarray]:
    """(world columns, world rows) of every cell of an egocentric ``view`` x ``view`` observation, each indexed
    ``[view column, view row]`` as ``obs["image"]`` is.

    The agent stands at view cell ``[view // 2, view - 1]`` facing up (decreasing view row): view cell ``(vx, vy)``
    lies at ``agent + forward·(view-1-vy) + right·(vx - view//2)``, forward being :data:`DIR_VEC` of ``agent_dir``
    and right MiniGrid's ``right_vec``. Positions off the grid are not dropped here."""
    ax, ay = int(agent_pos[0]), int(agent_pos[1])
    dx, dy = DIR_VEC[int(agent_dir)]
    rx, ry = -dy, dx  # MiniGrid's right_vec
    vx, vy = np.meshgrid(np.arange(view), np.arange(view), indexing="ij")  # image[vx, vy]
    ahead, side = view - 1 - vy, vx - view // 2
    return ax + dx * ahead + rx * side, ay + dy * ahead + ry * side


def class_name(type_name: str, color: str, state: int | str) -> str | None:
    """The class a cell's content is called on a board and in a prompt.

    ``"obstacle"`` (:data:`board.OBSTACLE_NAME`) for walls and lava; None for floor, empty
    cells, goal squares and unseen cells; ``"<color> open|closed|locked door"`` for doors (``state``
    as MiniGrid encodes it, 0 open, 1 closed, 2 locked, or by that name); ``"<color> <type>"`` for
    MiniGrid's keys, balls and boxes ("yellow key"); any other type (the house's furniture and
    small objects, registered into minigrid's ``OBJECT_TO_IDX`` by :mod:`pipeline.worlds.objects`)
    is its type name ("table", "mug").
    """
    if type_name in OBSTACLE_TYPES:
        return OBSTACLE_NAME
    if type_name in FREE_TYPES:
        return None
    if type_name == "door":
        if state in DOOR_STATES:
            return f"{color} {state} door"
        if isinstance(state, str) or not 0 <= int(state) < len(DOOR_STATES):
            raise ValueError(f"door state {state!r}: expected 0 (open), 1 (closed), 2 (locked) or one of those names")
        return f"{color} {DOOR_STATES[int(state)]} door"
    if type_name in COLORED_TYPES:
        return f"{color} {type_name}"
    return type_name


def object_name(obj) -> str | None:
    """The class of a MiniGrid ``WorldObj`` (e.g. what the agent carries); None for no object."""
    if obj is None:
        return None
    return name_of(tuple(int(v) for v in obj.encode()))


def name_of(code: tuple[int, int, int]) -> str | None:
    """The class of an encoded cell ``(type idx, color idx, state)``.

    minigrid's tables are read at call time, not cached by index: :mod:`pipeline.worlds.objects` may register new
    types into ``OBJECT_TO_IDX`` after this module is imported.
    """
    from minigrid.core.constants import IDX_TO_COLOR, IDX_TO_OBJECT

    t, c, s = (int(v) for v in code)
    if t not in IDX_TO_OBJECT:
        raise ValueError(f"object type index {t} is not registered in minigrid's IDX_TO_OBJECT")
    # Custom objects may carry any colour index; only doors, keys, balls and boxes are named by it.
    return class_name(IDX_TO_OBJECT[t], IDX_TO_COLOR.get(c, str(c)), s)


class SemanticMap:
    """``C`` class channels + obstacle + explored, boolean, at ``scale`` pixels per MiniGrid cell.

    ``classes`` grows in order of first sight; ``channels[i]`` is ``classes[i]``'s
    ``(height·scale, width·scale)`` occupancy. Seen cells are rewritten on every update, so an
    object picked up vanishes and a door that opens changes class.
    """

    def __init__(self, width: int, height: int, scale: int = 1):
        if int(width) < 1 or int(height) < 1:
            raise ValueError(f"a semantic map needs a positive width and height, got {width}×{height}")
        if int(scale) < 1:
            raise ValueError(
                f"semantic map scale is map pixels per MiniGrid cell: expected an integer ≥ 1, got {scale}"
            )
        self.width, self.height, self.scale = int(width), int(height), int(scale)
        shape = (self.height * self.scale, self.width * self.scale)
        self.classes: list[str] = []
        self.channels = np.zeros((0, *shape), dtype=bool)
        self.obstacle = np.zeros(shape, dtype=bool)
        self.explored = np.zeros(shape, dtype=bool)

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, columns) of map pixels."""
        return self.obstacle.shape

    def class_index(self, name: str) -> int:
        """The channel of a class, added (empty) at first sight."""
        if name not in self.classes:
            self.classes.append(name)
            self.channels = np.concatenate([self.channels, np.zeros((1, *self.shape), dtype=bool)])
        return self.classes.index(name)

    def areas(self) -> np.ndarray:
        """Pixels occupied by each class, in ``classes`` order (the aggregation puts small ones on top)."""
        return self.channels.sum(axis=(1, 2))

    def copy(self) -> SemanticMap:
        other = SemanticMap(self.width, self.height, self.scale)
        other.classes = list(self.classes)
        other.channels, other.obstacle, other.explored = (
            self.channels.copy(),
            self.obstacle.copy(),
            self.explored.copy(),
        )
        return other

    # ---- writing cells ------------------------------------------------------------------------------------
    def write(self, cols: np.ndarray, rows: np.ndarray, codes: np.ndarray) -> None:
        """Rewrite MiniGrid cells ``(cols[i], rows[i])`` from their ``(type, color, state)`` codes ``(n, 3)``.

        Each cell's pixels become explored, lose whatever they held and take the cell's class
        (or the obstacle channel, or nothing for floor).
        """
        cols, rows = np.asarray(cols, dtype=np.intp), np.asarray(rows, dtype=np.intp)
        codes = np.asarray(codes, dtype=np.int64).reshape(-1, 3)
        if not len(cols):
            return
        # One name look-up per distinct code (a 7×7 view holds a handful), not one per cell.
        keys = (codes[:, 0] << 16) | (codes[:, 1] << 8) | codes[:, 2]
        uniq, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
        # Channel per distinct code: -2 floor, -1 obstacle, i >= 0 class channel i; new classes are added in the
        # order the cells are given (first sight), not in code order.
        slot = np.empty(len(uniq), dtype=np.intp)
        for k in np.argsort(first, kind="stable").tolist():
            key = int(uniq[k])
            name = name_of((key >> 16, (key >> 8) & 0xFF, key & 0xFF))
            slot[k] = -2 if name is None else -1 if name == OBSTACLE_NAME else self.class_index(name)
        cell_slot = slot[inverse.reshape(-1)]
        # Pixel indices of every cell's scale×scale block: (n, s, s).
        s = self.scale
        offs = np.arange(s)
        pr = (rows[:, None, None] * s + offs[None, :, None]).repeat(s, axis=2)
        pc = (cols[:, None, None] * s + offs[None, None, :]).repeat(s, axis=1)
        self.explored[pr, pc] = True
        self.obstacle[pr, pc] = (cell_slot == -1)[:, None, None]
        self.channels[:, pr, pc] = False
        named = cell_slot >= 0
        if named.any():
            ch = np.broadcast_to(cell_slot[named][:, None, None], pr[named].shape)
            self.channels[ch, pr[named], pc[named]] = True

    def update(self, image: np.ndarray, agent_pos, agent_dir: int, view_size: int | None = None) -> None:
        """Write one egocentric observation into the map.

        ``image`` is MiniGrid's ``obs["image"]``: ``(view, view, 3)`` indexed ``[view column,
        view row]`` with the agent at ``[view // 2, view - 1]`` facing up (decreasing view row);
        :func:`view_positions` says where each view cell lies in the world. Unseen cells (type
        'unseen', occluded or behind walls) are left as they were; view cells off the grid
        (MiniGrid pads them with walls) are dropped. The
        agent's own cell is not read (MiniGrid draws what it carries there, and hides an open
        door the agent stands in): it keeps what an earlier view saw, or is free floor if never seen.
        """
        image = np.asarray(image)
        view = int(view_size or image.shape[0])
        if image.shape[:2] != (view, view) or image.ndim != 3 or image.shape[2] != 3:
            raise ValueError(f"an observation image is (view, view, 3) with view {view}, got shape {image.shape}")
        if int(agent_dir) not in range(4):
            raise ValueError(f"agent_dir is MiniGrid's 0 right, 1 down, 2 left, 3 up; got {agent_dir!r}")
        ax, ay = int(agent_pos[0]), int(agent_pos[1])
        cols, rows = view_positions(agent_pos, agent_dir, view)
        seen = image[:, :, 0] != 0  # OBJECT_TO_IDX["unseen"] == 0: not visible
        seen &= (cols >= 0) & (cols < self.width) & (rows >= 0) & (rows < self.height)
        seen[view // 2, view - 1] = False  # the agent's cell, written below as free floor
        self.write(cols[seen], rows[seen], image[seen])
        if not self.explored[ay * self.scale, ax * self.scale]:
            self.write(np.array([ax]), np.array([ay]), np.array([[1, 0, 0]]))  # OBJECT_TO_IDX["empty"] == 1

    def __repr__(self) -> str:
        return (
            f"SemanticMap({self.width}×{self.height} cells, scale {self.scale}, {len(self.classes)} classes, "
            f"{int(self.explored.sum())} explored pixels)"
        )


def full_map(env, scale: int = 1) -> SemanticMap:
    """The map of the whole grid, everything explored, from ``env.grid`` (the full-map ablation; oracles, scoring)."""
    grid = env.unwrapped.grid if hasattr(env, "unwrapped") else env.grid
    smap = SemanticMap(grid.width, grid.height, scale)
    codes = grid.encode().transpose(1, 0, 2)  # encode() is indexed [column, row]: now [row, column]
    rows, cols = np.meshgrid(np.arange(grid.height), np.arange(grid.width), indexing="ij")
    smap.write(cols.ravel(), rows.ravel(), codes.reshape(-1, 3))  # row by row: classes in reading order
    return smap
