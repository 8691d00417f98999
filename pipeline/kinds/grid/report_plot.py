"""Pictures of a few grid episodes: the full board with every row's trajectory on it (matplotlib, Agg backend).

One PNG per episode (problem), one panel per evaluation row: the full-state board (walls and obstacles dark,
each class its color, named in the legend), the target's cells outlined, the cells still unexplored on the
row's final map greyed, and the cells visited drawn as a line from the start (circle) to the end (cross).
The episodes are the first ``count`` problems in evaluate's order that have a board to draw; an answer with no
board or no trajectory is skipped with a note, never a crash.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # before pyplot: the pipeline runs on headless machines
import matplotlib.pyplot as plt
import numpy as np
from matplotlib import patheffects
from matplotlib.collections import PatchCollection
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Rectangle
from matplotlib.ticker import MaxNLocator

from pipeline.kinds.grid.report import grid_answers
from pipeline.records import EvalAnswer
from pipeline.report.episodes import Pictures, model_order, write_episode_pictures
from pipeline.report.plots import _save
from pipeline.worlds.board import CLASS0, OBSTACLE, UNEXPLORED, Board, decode

FILE = "grid_episode_{}.png"
PATTERN = "grid_episode_*.png"  # every file this module may have written (stale ones are removed)
FREE_RGB, OBSTACLE_RGB, UNKNOWN_RGB = (0.97, 0.97, 0.97), (0.17, 0.17, 0.17), (0.75, 0.75, 0.75)
GREY_OUT, HATCH_COLOR = (0.5, 0.5, 0.5, 0.55), (0.3, 0.3, 0.3, 0.9)  # over cells the row's final map never explored
PATH_COLOR, TARGET_COLOR = "#e6007e", "#ffb000"
PANELS_PER_LINE = 3
BOARD_INCHES = 4.0  # the longer side of one panel's board


Cell = tuple[int, int]


@dataclass
class Panel:
    """One row's answer to the episode, ready to draw (``why`` says why it cannot be)."""

    model: str
    answer: EvalAnswer
    board: Board | None = None
    explored: Board | None = None  # the row's final map, when it has the full board's shape
    path: list[Cell] | None = None
    why: str | None = None


def _cell(value) -> Cell | None:
    if isinstance(value, (list, tuple)) and len(value) == 2 and all(isinstance(v, int) for v in value):
        return int(value[0]), int(value[1])
    return None


def panel(answer: EvalAnswer) -> Panel:
    m = answer.metrics
    p = Panel(answer.model, answer)
    if not m.get("full_board"):
        p.why = "no full_board recorded"
        return p
    try:
        p.board = decode(list(m["full_board"]))
    except (ValueError, TypeError) as exc:
        p.why = f"its full_board does not decode ({exc})"
        return p
    trajectory = m.get("trajectory") or []
    cells = [_cell(c) for c in trajectory] if isinstance(trajectory, list) else [None]
    if not cells or None in cells:
        p.why = "no trajectory recorded" if not cells else "its trajectory is not a list of [x, y] cells"
        return p
    start = _cell(m.get("start"))
    path = [start, *cells] if start is not None and start != cells[0] else cells
    outside = [c for c in path if not p.board.inside(c)]
    if outside:
        p.why = f"its trajectory leaves the {p.board.size[0]}x{p.board.size[1]} board at {list(outside[0])}"
        return p
    p.path = path
    try:
        explored = decode(list(m["board"])) if m.get("board") else None
    except (ValueError, TypeError):
        explored = None  # the grey-out is a courtesy: an unreadable final map only loses it
    p.explored = explored if explored is not None and explored.size == p.board.size else None
    return p


def _words(text: str) -> str:
    return " " + " ".join(re.findall(r"[a-z0-9]+", text.lower())) + " "


def _variants(name: str) -> list[str]:
    """A class and how an instruction may call it: "red closed door" is also "red door"."""
    out = [name]
    door = re.fullmatch(r"(.*) (?:open|closed|locked) door", name)
    if door:
        out.append(f"{door.group(1)} door")
    return out


def targets(board: Board, metrics: dict) -> list[str]:
    """The classes the episode is about: metrics["targets"/"target"] when recorded (a door by its color, since its
    state may have changed by the end: "red locked door" is the final board's "red open door"), else the classes
    its instruction names (the most specific: "red ball" rather than "ball")."""
    given = metrics.get("targets") or metrics.get("target")
    if given:
        names = [given] if isinstance(given, str) else [str(g) for g in given]
        wanted = {v for n in names for v in _variants(n)[-1:]}  # a door's "<color> door", any other its name
        return [n for n in board.classes if _variants(n)[-1] in wanted]
    text = _words(str(metrics.get("instruction") or ""))
    found = [n for n in board.classes if any(_words(v) in text for v in _variants(n))]
    return [n for n in found if not any(n != o and _words(n) in _words(o) for o in found)]


def _palette(names: list[str]) -> dict[str, tuple]:
    """One color per class name, the same in every panel; tab20 without its greys (those mean obstacle/unknown)."""
    cmap = plt.get_cmap("tab20")
    colors = [cmap(i)[:3] for i in range(cmap.N) if i not in (14, 15)]
    return {name: colors[i % len(colors)] for i, name in enumerate(names)}


def _rgb(board: Board, palette: dict[str, tuple]) -> np.ndarray:
    rgb = np.empty((*board.size, 3))
    rgb[:] = FREE_RGB
    rgb[board.cells == OBSTACLE] = OBSTACLE_RGB
    rgb[board.cells == UNEXPLORED] = UNKNOWN_RGB
    for i, name in enumerate(board.classes):
        rgb[board.cells == CLASS0 + i] = palette[name]
    return rgb


def _runs(mask: np.ndarray) -> list[Rectangle]:
    """The masked cells as one rectangle per horizontal run (a 64x64 board greys out in ~100 patches, not ~4,000)."""
    boxes = []
    for r, row in enumerate(mask):
        padded = np.concatenate(([False], row, [False])).astype(np.int8)
        edges = np.flatnonzero(np.diff(padded))
        for start, stop in zip(edges[::2], edges[1::2], strict=False):
            boxes.append(Rectangle((start + 0.5, r + 0.5), stop - start, 1))  # columns start+1..stop, row r+1
    return boxes


def _title(p: Panel) -> str:
    m = p.answer.metrics
    verdict = (
        "success" if p.answer.success else f"failed ({m.get('subgoals_done', '?')}/{m.get('subgoals', '?')} subgoals)"
    )
    return f"{p.model}: {verdict}\n{m.get('steps', '?')} steps, {m.get('failed_moves', '?')} failed moves"


def _draw_panel(ax, p: Panel, palette: dict[str, tuple]) -> bool:
    """Draws one panel; True when it greyed out unexplored cells (the legend then says what grey means)."""
    rows, cols = p.board.size
    extent = (0.5, cols + 0.5, rows + 0.5, 0.5)  # cell [x, y] centred at (y, x): x down, y right, 1-indexed
    ax.imshow(_rgb(p.board, palette), extent=extent, interpolation="nearest")
    greyed = p.explored is not None and bool((p.explored.cells == UNEXPLORED).any())
    if greyed:
        ax.add_collection(
            PatchCollection(
                _runs(p.explored.cells == UNEXPLORED),
                facecolor=GREY_OUT,
                edgecolor=HATCH_COLOR,
                linewidth=0,
                hatch="////",
                zorder=2,
            )
        )
    cells = [c for name in targets(p.board, p.answer.metrics) for c in p.board.cells_of(name)]
    if cells:
        boxes = [Rectangle((y - 0.5, x - 0.5), 1, 1) for x, y in cells]
        ax.add_collection(PatchCollection(boxes, facecolor="none", edgecolor=TARGET_COLOR, linewidth=2.0, zorder=3))
    xs, ys = [y for _, y in p.path], [x for x, _ in p.path]
    halo = [patheffects.Stroke(linewidth=3.5, foreground="white"), patheffects.Normal()]
    ax.plot(xs, ys, color=PATH_COLOR, linewidth=1.8, zorder=4, path_effects=halo)
    ax.plot(xs[:1], ys[:1], marker="o", markersize=8, color="#2ca02c", markeredgecolor="black", zorder=5)
    ax.plot(xs[-1:], ys[-1:], marker="X", markersize=9, color="#d62728", markeredgecolor="black", zorder=5)
    ax.set_xlim(0.5, cols + 0.5)
    ax.set_ylim(rows + 0.5, 0.5)
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_locator(MaxNLocator(integer=True, nbins=6))
    ax.tick_params(labelsize=7)
    ax.set_xlabel("y (right)", fontsize=7)
    ax.set_ylabel("x (down)", fontsize=7)
    ax.set_title(_title(p), fontsize=8)
    return greyed


def _legend(fig, names: list[str], palette: dict[str, tuple], greyed: bool) -> None:
    handles = [
        Patch(facecolor=OBSTACLE_RGB, label="wall / obstacle"),
        Patch(facecolor=FREE_RGB, edgecolor="#999", label="free"),
    ]
    handles += [Patch(facecolor=palette[n], label=n) for n in names]
    if greyed:
        handles.append(
            Patch(facecolor=GREY_OUT, edgecolor=HATCH_COLOR, linewidth=0, hatch="////", label="unexplored at the end")
        )
    handles += [
        Patch(facecolor="none", edgecolor=TARGET_COLOR, linewidth=2.0, label="target"),
        Line2D([], [], color=PATH_COLOR, linewidth=1.8, label="trajectory"),
        Line2D([], [], marker="o", linestyle="", color="#2ca02c", markeredgecolor="black", label="start"),
        Line2D([], [], marker="X", linestyle="", color="#d62728", markeredgecolor="black", label="end"),
    ]
    fig.legend(
        handles=handles,
        loc="upper center",
        bbox_to_anchor=(0.5, 0.0),
        ncol=min(len(handles), 5),
        fontsize=7,
        frameon=False,
    )


def draw(problem_id: str, panels: list[Panel], path: Path, dpi: int) -> None:
    """One episode's PNG: a panel per row (the undrawable ones say why)."""
    drawable = [p for p in panels if p.why is None]
    rows, cols = drawable[0].board.size
    inch = BOARD_INCHES / max(rows, cols)
    ncols = min(len(panels), PANELS_PER_LINE)
    nrows = math.ceil(len(panels) / ncols)
    fig, axes = plt.subplots(
        nrows, ncols, squeeze=False, figsize=(ncols * (cols * inch + 0.8), nrows * (rows * inch + 1.0) + 0.6)
    )
    names = sorted({n for p in drawable for n in p.board.classes})
    palette = _palette(names)
    greyed = False
    for ax, p in zip(axes.flat, panels, strict=False):
        if p.why is None:
            greyed = _draw_panel(ax, p, palette) or greyed
        else:
            ax.axis("off")
            ax.text(0.5, 0.5, f"{p.model}: not drawn\n({p.why})", ha="center", va="center", fontsize=8, wrap=True)
    for ax in list(axes.flat)[len(panels) :]:
        ax.axis("off")
    on_board = sorted({n for p in drawable for n in p.board.occupancy() if n in palette})
    _legend(fig, on_board, palette, greyed)
    instruction = drawable[0].answer.metrics.get("instruction") or ""
    fig.suptitle(f"{problem_id}: {instruction}" if instruction else problem_id, fontsize=9)
    _save(fig, path, dpi)


def episodes(answers: list[EvalAnswer], models: list[str]) -> dict[str, list[Panel]]:
    """Per problem (evaluate's order), a panel per row: each row's first sample of it."""
    chosen: dict[str, dict[str, EvalAnswer]] = {}
    for a in answers:
        rows = chosen.setdefault(a.problem_id, {})
        if a.model not in rows or a.sample < rows[a.model].sample:
            rows[a.model] = a
    return {pid: [panel(rows[m]) for m in models if m in rows] for pid, rows in chosen.items()}


def _alt(pid: str, panels: list[Panel]) -> str:
    instruction = panels[0].answer.metrics.get("instruction") or ""
    said = f" ({instruction})" if instruction else ""
    return f"Episode {pid}{said}: the full board with each row's trajectory from start (circle) to end (cross)"


def write_all(answers: list[EvalAnswer], out_dir: Path, count: int, dpi: int, models: list[str] = ()) -> Pictures:
    """Draw the first ``count`` drawable episodes into out_dir as grid_episode_<i>.png (report.grid_episodes);
    removes the episode pictures an earlier report wrote and this one did not."""
    grid = grid_answers(answers)
    return write_episode_pictures(
        episodes(grid, model_order(grid, models)),
        out_dir,
        count,
        dpi,
        setting="report.grid_episodes",
        file=FILE,
        pattern=PATTERN,
        draw_one=draw,
        alt=_alt,
        lacks="a board and trajectory",
    )
