"""Map to chessboard (R2C §3.1.2) and the board as text (§3.1.3).

``M2C = A ∘ K_dila ∘ K_pool``: the dilation kernel expands every occupied pixel of an
obstacle or object outward by ``δ`` (a square, Chebyshev-distance structuring element), the
max-pooling kernel brings the ``M × M`` map down to one board cell per MiniGrid cell (the
agent's step), and the goal-aware aggregation ``A`` merges the object layers into one:
layers are stacked bottom to top as obstacle, then classes from the largest to the smallest
pixel area (a class's total in the semantic map, all its instances; ties: the class seen later
on top), then the current subgoal's object, and the top occupied layer of a cell names it.
The kernels run in the order the paper's text gives (the first kernel dilates, the second
pools: δ is in map pixels); its formula, read right to left, would pool first. At ``scale=1``
the two orders are the same.

Dilation grows blocking layers only (walls, furniture, objects, locked doors; not open or
closed doors, which the agent walks through) and only into explored pixels: a margin is
kept from what was seen, nothing is claimed about what was not. **The default δ is 0 on
MiniGrid**: the agent occupies exactly one cell and moves cell to cell, so there is no body
to keep clear of obstacles, and at ``scale=1`` a δ of one pixel makes every cell next to a
wall an obstacle, which closes every doorway's approach and every one-cell corridor. ``δ``
and ``scale`` stay settings (at ``scale=5``, ``δ < 5`` pixels never fills a whole cell but
max pooling still marks every cell the margin touches).

The text is the paper's *object occupancy coordinate sets*: ``name: {[x, y], ...}``, 1-indexed,
origin top-left, ``x`` down, ``y`` right (:mod:`pipeline.worlds.board`), one line per
class, obstacle first; free and unexplored cells are not listed. ``fmt="compact"`` writes
each class's cells as rows of column ranges (``obstacle: 1:1-8 2:1,8``); both parse back with
:func:`parse_board_text`.

:func:`m2c_loops` is the same filter written with plain loops, the reference the vectorized
one is tested and timed against (``benchmarks/r2c_filter.py``).
"""

from __future__ import annotations

import re

import numpy as np

from pipeline.worlds.board import CLASS0, FREE, OBSTACLE, OBSTACLE_NAME, UNEXPLORED, Board, Cell, passable_name
from pipeline.worlds.semantic_map import SemanticMap

KEEPS = ("relevant", "all")
FORMATS = ("paper", "compact")


def _check(smap: SemanticMap, dilation: int, keep: str) -> None:
    if keep not in KEEPS:
        raise ValueError(f"m2c keep={keep!r}: expected one of {', '.join(KEEPS)}")
    if not isinstance(dilation, (int, np.integer)) or dilation < 0:
        raise ValueError(f"m2c dilation (δ, map pixels) must be an integer ≥ 0, got {dilation!r}")


def _order(smap: SemanticMap, target: str | None) -> list[int]:
    """Layer indices (0 obstacle, 1 + i class i) bottom to top: obstacle, classes by falling area, the target."""
    areas = smap.areas().tolist()
    classes = sorted(range(len(smap.classes)), key=lambda i: (-areas[i], i))
    if target in smap.classes:
        t = smap.classes.index(target)
        classes.remove(t)
        classes.append(t)
    return [0] + [1 + i for i in classes]


def _board(smap: SemanticMap, winner: np.ndarray, explored: np.ndarray, target: str | None, keep: str) -> Board:
    """Board codes from the top layer of each cell (-1 none) and the pooled explored mask."""
    present = set(np.unique(winner).tolist())
    if keep == "all":
        classes = tuple(c for i, c in enumerate(smap.classes) if 1 + i in present)
    else:
        classes = (target,) if target in smap.classes and 1 + smap.classes.index(target) in present else ()
    lut = np.empty(len(smap.classes) + 2, dtype=np.int16)  # lut[layer + 1]; lut[0] is "no layer"
    lut[0], lut[1] = FREE, OBSTACLE
    for i, name in enumerate(smap.classes):
        if name in classes:
            lut[2 + i] = CLASS0 + classes.index(name)
        else:  # keep="relevant": what the subgoal does not need is an obstacle or floor
            lut[2 + i] = FREE if passable_name(name) else OBSTACLE
    cells = lut[winner + 1]
    cells[~explored] = UNEXPLORED
    return Board(cells.astype(np.int16), classes)


def m2c(smap: SemanticMap, target: str | None, dilation: int = 0, keep: str = "relevant") -> Board:
    """The chessboard of a semantic map for the current subgoal's object ``target`` (one cell per MiniGrid cell).

    ``keep="relevant"``: only ``target`` keeps its name; other blocking classes become
    OBSTACLE, passable ones (open and closed doors) FREE. ``keep="all"``: every class keeps its
    name (the board lists the classes present, in order of first sight). Unexplored cells are
    UNEXPLORED; explored cells with nothing in them FREE.
    """
    from scipy.ndimage import grey_dilation
    from skimage.measure import block_reduce

    _check(smap, dilation, keep)
    s = smap.scale
    layers = np.concatenate([smap.obstacle[None], smap.channels])  # (L, M_rows, M_cols): obstacle, classes
    order = _order(smap, target)
    rank = np.empty(len(layers), dtype=np.int16)  # a layer's place in the stack, 1 = bottom
    rank[order] = np.arange(1, len(layers) + 1)
    blocking = np.array([True] + [not passable_name(c) for c in smap.classes])
    # Per pixel, the rank of its top occupied layer (0: none). Taking the top layer commutes with both kernels
    # (each is a max over pixels), so the map is reduced to one rank image before them, not pooled layer by
    # layer: the same board (m2c_loops works layer by layer) at a fraction of the memory traffic.
    top = (layers[blocking] * rank[blocking, None, None]).max(axis=0)
    if dilation > 0:  # K_dila on the blocking layers: the grey dilation of their rank image is the top layer of
        k = 2 * int(dilation) + 1  # each one dilated by a (2δ+1)² square; only into explored pixels
        top = grey_dilation(top, size=(k, k), mode="constant", cval=0) * smap.explored
    if not blocking.all():
        top = np.maximum(top, (layers[~blocking] * rank[~blocking, None, None]).max(axis=0))
    if s > 1:  # K_pool: max pooling of scale × scale pixels down to one cell
        top = block_reduce(top, (s, s), np.max)
        explored = block_reduce(smap.explored, (s, s), np.max)
    else:
        explored = smap.explored
    # A: the cell's top layer names it (rank back to layer index; -1 none).
    layer_of = np.array([-1, *order], dtype=np.intp)
    return _board(smap, layer_of[top], explored, target, keep)


def _dilate_loops(layer: list, explored: list, d: int) -> list:
    """One blocking layer grown by a (2δ+1)² square into explored pixels, pixel by pixel."""
    rows, cols = len(layer), len(layer[0]) if layer else 0
    grown = [[False] * cols for _ in range(rows)]
    for r in range(rows):
        for c in range(cols):
            if explored[r][c]:
                grown[r][c] = any(
                    layer[rr][cc]
                    for rr in range(max(0, r - d), min(rows, r + d + 1))
                    for cc in range(max(0, c - d), min(cols, c + d + 1))
                )
    return grown


def _order_loops(smap: SemanticMap, target: str | None) -> list[int]:
    """:func:`_order` counting each class's pixels in Python."""
    areas = [sum(1 for row in ch for v in row if v) for ch in smap.channels.tolist()]
    order = [0] + [1 + i for i in sorted(range(len(smap.classes)), key=lambda i: (-areas[i], i))]
    if target in smap.classes:
        order.remove(1 + smap.classes.index(target))
        order.append(1 + smap.classes.index(target))
    return order


def _pool_loops(layers: list, explored: list, order: list[int], s: int) -> tuple[list, list]:
    """(winner, seen) per board cell: the top occupied layer of its scale × scale pixels (-1 none), and whether any of
    them is explored."""
    h, w = len(explored) // s, (len(explored[0]) if explored else 0) // s
    winner = [[-1] * w for _ in range(h)]
    seen = [[False] * w for _ in range(h)]
    for x in range(h):
        for y in range(w):
            pixels = [(r, c) for r in range(x * s, x * s + s) for c in range(y * s, y * s + s)]
            seen[x][y] = any(explored[r][c] for r, c in pixels)
            for li in order:  # bottom to top: the last occupied layer wins
                if any(layers[li][r][c] for r, c in pixels):
                    winner[x][y] = li
    return winner, seen


def _cell_code_loops(smap: SemanticMap, li: int, classes: tuple[str, ...]) -> int:
    """The board code of a cell whose top layer is ``li`` (-1 none, 0 obstacle, 1 + i class i)."""
    if li == -1:
        return FREE
    if li == 0:
        return OBSTACLE
    name = smap.classes[li - 1]
    if name in classes:
        return CLASS0 + classes.index(name)
    return FREE if passable_name(name) else OBSTACLE


def m2c_loops(smap: SemanticMap, target: str | None, dilation: int = 0, keep: str = "relevant") -> Board:
    """:func:`m2c` with plain Python loops over pixels and cells (no numpy vectorization): the reference."""
    _check(smap, dilation, keep)
    s, d = smap.scale, int(dilation)
    rows, cols = smap.shape
    explored = smap.explored.tolist()
    layers = [smap.obstacle.tolist()] + [ch.tolist() for ch in smap.channels]
    blocking = [True] + [not passable_name(c) for c in smap.classes]
    if d > 0:
        layers = [_dilate_loops(layer, explored, d) if blocking[li] else layer for li, layer in enumerate(layers)]
    winner, seen = _pool_loops(layers, explored, _order_loops(smap, target), s)
    h, w = rows // s, cols // s
    present = {v for row in winner for v in row}
    if keep == "all":
        classes = tuple(c for i, c in enumerate(smap.classes) if 1 + i in present)
    else:
        classes = (target,) if target in smap.classes and 1 + smap.classes.index(target) in present else ()
    cells = [
        [_cell_code_loops(smap, winner[x][y], classes) if seen[x][y] else UNEXPLORED for y in range(w)]
        for x in range(h)
    ]
    return Board(np.array(cells, dtype=np.int16).reshape(h, w), classes)


# ---- the board as text ------------------------------------------------------------------------------------
def cells_text(name: str, cells: list[Cell], fmt: str = "paper") -> str:
    """One class's line: ``name: {[x, y], ...}`` (paper) or ``name: x,y x,y ...`` (compact)."""
    if fmt == "paper":
        return f"{name}: {{" + ", ".join(f"[{x}, {y}]" for x, y in cells) + "}"
    if fmt == "compact":
        # Every cell spelled out, as the paper's sets are: whether a cell is taken is then a lookup of "x,y"
        # in the text, where row runs ("4:1-2,7") would ask a small model to compare numbers.
        return f"{name}: " + " ".join(f"{x},{y}" for x, y in cells)
    raise ValueError(f"board text fmt={fmt!r}: expected one of {', '.join(FORMATS)}")


def board_text(board: Board, fmt: str = "paper") -> str:
    """The board's object occupancy coordinate sets, one line per class present (obstacle first)."""
    if fmt not in FORMATS:
        raise ValueError(f"board text fmt={fmt!r}: expected one of {', '.join(FORMATS)}")
    return "\n".join(cells_text(name, cells, fmt) for name, cells in board.occupancy().items())


_PAPER_CELL = re.compile(r"\[\s*(\d+)\s*,\s*(\d+)\s*\]")
_PAPER_LINE = re.compile(r"^([^:{}]+):\s*\{(.*)\}\s*$")
_COMPACT_CELL = re.compile(r"^(\d+),(\d+)$")


def parse_board_text(text: str, fmt: str = "paper") -> dict[str, list[Cell]]:
    """Class name -> cells (sorted) of a text :func:`board_text` wrote; ValueError naming the bad line."""
    if fmt not in FORMATS:
        raise ValueError(f"board text fmt={fmt!r}: expected one of {', '.join(FORMATS)}")
    out: dict[str, list[Cell]] = {}
    for n, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        if fmt == "paper":
            m = _PAPER_LINE.match(line.strip())
            if not m:
                raise ValueError(f"board text line {n}: expected 'name: {{[x, y], ...}}', got {line!r}")
            name, body = m.group(1).strip(), m.group(2)
            cells = [(int(a), int(b)) for a, b in _PAPER_CELL.findall(body)]
            if _PAPER_CELL.sub("", body).replace(",", "").strip():
                raise ValueError(f"board text line {n}: stray text between the cells of {name!r}")
        else:
            name, sep, body = line.partition(": ")
            if not sep or not name.strip():
                raise ValueError(f"board text line {n}: expected 'name: x,y x,y ...', got {line!r}")
            cells = []
            for group in body.split():
                m = _COMPACT_CELL.match(group)
                if not m:
                    raise ValueError(f"board text line {n}: expected a cell 'x,y', got {group!r}")
                cells.append((int(m.group(1)), int(m.group(2))))
            name = name.strip()
        if name in out:
            raise ValueError(f"board text line {n}: class {name!r} listed twice")
        out[name] = sorted(cells)
    return out


_TOKEN = re.compile(r"\w+|[^\w\s]")


def count_tokens(text: str) -> int:
    """A rough token count: every run of letters/digits and every punctuation character is one token.

    ``"[12, 34],"`` is 6 (``[ 12 , 34 ] ,``): close to a BPE tokenizer on coordinate lists,
    which splits numbers and brackets alike; words count one each (a tokenizer may split long
    ones). Good for comparing formats and board sizes, not for billing.
    """
    return len(_TOKEN.findall(text))


__all__ = ["OBSTACLE_NAME", "board_text", "cells_text", "count_tokens", "m2c", "m2c_loops", "parse_board_text"]
