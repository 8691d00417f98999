"""The chessboard: what the agent knows of the house, one board cell per step, in the paper's coordinates.

R2C §3.1.3: the origin is the top-left cell, ``x`` points down and ``y`` right, both
1-indexed. The board is the house inside its outer wall (``EDGE`` cells of it on every
side, which every MiniGrid layout has): the wall is the board's edge, a move onto it a move
off the board, and a prompt need not list its cells (28 of an 8x8 room's 64, and most of its
board text). So a board cell ``[x, y]`` is MiniGrid's cell at row ``x``, column ``y``
(MiniGrid itself writes positions as ``(column, row)``, 0-indexed with the wall at 0):
:func:`to_board`, :func:`to_grid` and :func:`inside_walls` are the only places that convert.

``Board.cells`` holds one code per cell: ``UNEXPLORED``, ``FREE``, ``OBSTACLE`` (walls and
whatever blocks but has no name worth giving), or ``CLASS0 + i`` for ``classes[i]``
(furniture, small objects, doors). Which classes an agent may step onto is
:func:`passable_name`: doors are named ``"<color> <state> door"`` ("red closed door"); an open
one is floor, a closed one is opened on the way (a toggle), a locked one blocks.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

UNEXPLORED, FREE, OBSTACLE, CLASS0 = -1, 0, 1, 2
OBSTACLE_NAME = "obstacle"
# Doors by state, the end of their class name: an open door is passable like the floor, a closed one is toggled open.
PASSABLE_DOORS = ("open door", "closed door")


def passable_name(name: str) -> bool:
    """Whether a class may be moved onto: open and closed doors ("red closed door"), nothing else."""
    return name.endswith(PASSABLE_DOORS)


Cell = tuple[int, int]  # a board cell [x, y], 1-indexed: x the row (down), y the column (right)

# The four moves of the action space (R2C: adjacent cells only), in the order prompts list them.
MOVES: dict[str, Cell] = {"up": (-1, 0), "down": (1, 0), "left": (0, -1), "right": (0, 1)}


EDGE = 1  # the outer wall's thickness in cells: MiniGrid layouts are walled all round


def to_board(pos: tuple[int, int]) -> Cell:
    """MiniGrid's (column, row) position as a board cell [x, y]."""
    col, row = int(pos[0]), int(pos[1])
    return row + 1 - EDGE, col + 1 - EDGE


def to_grid(cell: Cell) -> tuple[int, int]:
    """A board cell [x, y] as MiniGrid's (column, row) position."""
    x, y = cell
    return y - 1 + EDGE, x - 1 + EDGE


def inside_walls(cells: np.ndarray) -> np.ndarray:
    """A (rows, cols) array of the whole grid less its outer wall: the board's cells."""
    return cells[EDGE : cells.shape[0] - EDGE, EDGE : cells.shape[1] - EDGE]


def board_of_grid(board):
    """The chessboard of a board the size of the whole grid (what M2C gives): the house inside its outer wall."""
    return Board(np.ascontiguousarray(inside_walls(board.cells)), board.classes)


def direction(frm: Cell, to: Cell) -> str:
    """Where ``to`` lies seen from ``frm``, in the paper's eight words (up, down, left, right, leftup, ...); 'here'."""
    dx, dy = to[0] - frm[0], to[1] - frm[1]
    vertical = "up" if dx < 0 else "down" if dx > 0 else ""
    horizontal = "left" if dy < 0 else "right" if dy > 0 else ""
    if vertical and horizontal:
        return horizontal + vertical  # leftup, rightdown: the paper's spelling
    return vertical or horizontal or "here"


@dataclass(frozen=True, eq=False)
class Board:
    cells: np.ndarray  # (rows, cols) int16 codes
    classes: tuple[str, ...]  # the name of code CLASS0 + i

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, Board)
            and self.classes == other.classes
            and self.cells.shape == other.cells.shape
            and bool((self.cells == other.cells).all())
        )

    __hash__ = None  # mutable array inside: not hashable

    @property
    def size(self) -> tuple[int, int]:
        return int(self.cells.shape[0]), int(self.cells.shape[1])

    def inside(self, cell: Cell) -> bool:
        x, y = cell
        rows, cols = self.size
        return 1 <= x <= rows and 1 <= y <= cols

    def code(self, cell: Cell) -> int:
        return int(self.cells[cell[0] - 1, cell[1] - 1])

    def name(self, cell: Cell) -> str | None:
        """The class at a cell: a class name, 'obstacle', None for free floor, 'unexplored'."""
        c = self.code(cell)
        if c == FREE:
            return None
        if c == UNEXPLORED:
            return "unexplored"
        if c == OBSTACLE:
            return OBSTACLE_NAME
        return self.classes[c - CLASS0]

    def passable(self, cell: Cell) -> bool:
        """Whether the agent may move onto a cell: on the board, explored, and free floor or a passable door."""
        if not self.inside(cell):
            return False
        c = self.code(cell)
        return c == FREE or (c >= CLASS0 and passable_name(self.classes[c - CLASS0]))

    def cells_of(self, name: str) -> list[Cell]:
        """Every cell of a class, row by row."""
        if name == OBSTACLE_NAME:
            code = OBSTACLE
        elif name in self.classes:
            code = CLASS0 + self.classes.index(name)
        else:
            return []
        rows, cols = np.nonzero(self.cells == code)
        return [(int(r) + 1, int(c) + 1) for r, c in zip(rows, cols, strict=False)]

    def occupancy(self) -> dict[str, list[Cell]]:
        """Class name -> its cells, for every class on the board (obstacle first, then the classes in order)."""
        out = {}
        for name in (OBSTACLE_NAME, *self.classes):
            cells = self.cells_of(name)
            if cells:
                out[name] = cells
        return out

    def neighbours(self, cell: Cell) -> Iterator[tuple[str, Cell]]:
        """The four candidate moves from a cell (on the board or not), in MOVES order."""
        for move, (dx, dy) in MOVES.items():
            yield move, (cell[0] + dx, cell[1] + dy)


# ---- a board as text lines (solutions.jsonl keeps every step's board) ---------------------------------
_CHARS = {UNEXPLORED: "?", FREE: ".", OBSTACLE: "#"}
_CODES = {v: k for k, v in _CHARS.items()}
_CLASS_CHARS = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789"


def encode(board: Board) -> list[str]:
    """``[classes line, row 1, row 2, ...]``: one character a cell ('?' unexplored, '.' free, '#' obstacle,
    'A'.. the classes in order)."""
    if len(board.classes) > len(_CLASS_CHARS):
        raise ValueError(f"a board of {len(board.classes)} classes cannot be encoded (at most {len(_CLASS_CHARS)})")
    table = {**_CHARS, **{CLASS0 + i: ch for i, ch in enumerate(_CLASS_CHARS[: len(board.classes)])}}
    rows = ["".join(table[int(c)] for c in row) for row in board.cells]
    return ["|".join(board.classes), *rows]


def decode(lines: list[str]) -> Board:
    """The board :func:`encode` wrote; a malformed one raises ValueError saying what was expected."""
    if not lines or len(lines) < 2:
        raise ValueError("an encoded board is a classes line and at least one row")
    classes = tuple(lines[0].split("|")) if lines[0] else ()
    codes = {**_CODES, **{ch: CLASS0 + i for i, ch in enumerate(_CLASS_CHARS[: len(classes)])}}
    width = len(lines[1])
    cells = np.empty((len(lines) - 1, width), dtype=np.int16)
    for r, row in enumerate(lines[1:]):
        if len(row) != width:
            raise ValueError(f"encoded board row {r + 1} has {len(row)} cells, expected {width}")
        for c, ch in enumerate(row):
            if ch not in codes:
                raise ValueError(f"encoded board row {r + 1}, cell {c + 1}: unknown character {ch!r}")
            cells[r, c] = codes[ch]
    return Board(cells, classes)
