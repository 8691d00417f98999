"""Pictures of a few scene-graph search episodes: each row's final map, rooms, frontiers and path (matplotlib, Agg).

One PNG per episode (query), one panel per evaluation row: the row's final occupancy map (metrics["occupancy"]:
'?' unknown, '.' free, '#' occupied), the cells of the rooms it found coloured by their labels, the house's true
rooms' wall boxes outlined, the last frontier centroids, the trajectory from start (circle) to end (cross) and the
target's true cells outlined. The episodes are taken one scenario after another (the first query of A, B, C, D,
then the second of each, ...), so a few pictures show every scenario; an answer with nothing to draw is skipped
with a note, never a crash.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # before pyplot: the pipeline runs on headless machines
import matplotlib.pyplot as plt
import numpy as np
from matplotlib import patheffects
from matplotlib.collections import PatchCollection
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Rectangle

from pipeline.kinds.scene.report import scenario_of, scenario_order, scene_answers
from pipeline.records import EvalAnswer
from pipeline.report.episodes import Pictures, model_order, write_episode_pictures
from pipeline.report.plots import _save

FILE = "scene_episode_{}.png"
PATTERN = "scene_episode_*.png"  # every file this module may have written (stale ones are removed)
CODES = {"?": -1, ".": 0, "#": 1}  # the occupancy rows' characters -> UNKNOWN / FREE / OCCUPIED
RGB = {-1: (0.78, 0.78, 0.78), 0: (0.98, 0.98, 0.98), 1: (0.17, 0.17, 0.17)}
REGION_ALPHA = 0.85  # near opaque: the regions of the object clustering are object (occupied, dark) cells
UNLABELLED_HATCH = (0.35, 0.35, 0.35, 0.9)  # a found room without a label: hatched, not a colour (grey is unknown)
ROOM_EDGE, PATH_COLOR, TARGET_COLOR, FRONTIER_COLOR = "#1f3fbf", "#e6007e", "#ffb000", "#00a0a0"
PANELS_PER_LINE = 3
MAP_INCHES = 4.0  # the longer side of one panel's map

# The label the scene kind gives a room it could not label ("room", ids room-<n>): drawn hatched as unlabelled.
UNLABELLED_NAMES = ("room",)

Cell = tuple[int, int]


def _label(value) -> str | None:
    text = str(value).strip() if value is not None else ""
    return None if not text or text in UNLABELLED_NAMES or re.fullmatch(r"room-\d+", text) else text


@dataclass
class Panel:
    """One row's answer to the episode, ready to draw (``why`` says why it cannot be)."""

    model: str
    answer: EvalAnswer
    occ: np.ndarray | None = None  # [row, col] codes
    regions: list[tuple[list[Cell], str | None]] = field(default_factory=list)  # (cells, label)
    rooms: list[tuple[str, tuple[int, int, int, int]]] = field(default_factory=list)  # (type, wall box)
    frontiers: list[tuple[float, float]] = field(default_factory=list)
    path: list[Cell] = field(default_factory=list)
    targets: list[Cell] = field(default_factory=list)
    target_rooms: list[tuple[int, int, int, int]] = field(default_factory=list)  # a room query's true rooms
    why: str | None = None


def _cell(value) -> Cell | None:
    if (
        isinstance(value, (list, tuple))
        and len(value) == 2
        and all(isinstance(v, int) and not isinstance(v, bool) for v in value)
    ):
        return int(value[0]), int(value[1])
    return None


def _point(value) -> tuple[float, float] | None:
    if (
        isinstance(value, (list, tuple))
        and len(value) == 2
        and all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value)
    ):
        return float(value[0]), float(value[1])
    return None


def occupancy(rows) -> np.ndarray:
    """metrics["occupancy"] as an int8 [row, col] array; ValueError saying what is wrong."""
    if not isinstance(rows, list) or not rows or not all(isinstance(r, str) for r in rows):
        raise ValueError("expected a non-empty list of row strings")
    if len({len(r) for r in rows}) != 1 or not rows[0]:
        raise ValueError(f"its rows are not all of one non-zero length ({sorted({len(r) for r in rows})})")
    bad = sorted(set("".join(rows)) - set(CODES))
    if bad:
        raise ValueError(f"unexpected characters {''.join(bad)!r} (expected '?', '.', '#')")
    return np.array([[CODES[ch] for ch in r] for r in rows], dtype=np.int8)


def _cells(value, what: str) -> list[Cell]:
    if value is None:
        return []
    cells = [_cell(c) for c in value] if isinstance(value, list) else [None]
    if None in cells:
        raise ValueError(f"its {what} is not a list of [col, row] cells")
    return cells


def panel(answer: EvalAnswer) -> Panel:
    m = answer.metrics
    p = Panel(answer.model, answer)
    if not m.get("occupancy"):
        p.why = "no occupancy map recorded"
        return p
    try:
        p.occ = occupancy(m["occupancy"])
        p.path = _cells(m.get("trajectory"), "trajectory")
        p.targets = _cells(m.get("targets"), "targets")
        regions = m.get("regions") or []
        regions = regions if isinstance(regions, list) else [regions]  # a non-list fails as its one bad region
        labels = m.get("region_labels") if isinstance(m.get("region_labels"), list) else []
        p.regions = [
            (_cells(r, f"region {i}"), _label(labels[i]) if i < len(labels) else None) for i, r in enumerate(regions)
        ]
    except ValueError as exc:
        p.why = str(exc)
        p.occ = None
        return p
    h, w = p.occ.shape
    size = m.get("size")
    if isinstance(size, list) and len(size) == 2 and list(size) != [w, h]:
        p.why = f"its occupancy map is {w}x{h} but its size is {size[0]}x{size[1]}"
        return p
    outside = [
        c
        for c in p.path + p.targets + [c for cells, _ in p.regions for c in cells]
        if not (0 <= c[0] < w and 0 <= c[1] < h)
    ]
    if outside:
        p.why = f"a cell {list(outside[0])} lies outside the {w}x{h} map"
        return p
    # The courtesies (true rooms, frontiers): a malformed entry is only not drawn.
    for room in m.get("true_rooms") or []:
        box = room.get("box") if isinstance(room, dict) else None
        if isinstance(box, list) and len(box) == 4 and all(isinstance(v, int) for v in box):
            p.rooms.append((str(room.get("type") or "room"), tuple(box)))
    if m.get("query_kind") == "room":
        p.target_rooms = [box for kind, box in p.rooms if kind == m.get("target")]
    p.frontiers = [pt for pt in (_point(f) for f in (m.get("frontiers") or [])) if pt is not None]
    return p


def _palette(labels: list[str]) -> dict[str, tuple]:
    """One color per room label, the same in every panel (tab10 without its grey)."""
    cmap = plt.get_cmap("tab10")
    colors = [cmap(i)[:3] for i in range(cmap.N) if i != 7]
    return {name: colors[i % len(colors)] for i, name in enumerate(labels)}


def _title(p: Panel) -> str:
    m = p.answer.metrics
    verdict = "success" if bool(m.get("success", p.answer.success)) else "failed"
    return (
        f"{p.model}: {verdict}\n{m.get('calls', '?')} planner calls, {m.get('steps', '?')} steps, "
        f"path {m.get('path_length', '?')}"
    )


def _draw_panel(ax, p: Panel, palette: dict[str, tuple]) -> None:
    h, w = p.occ.shape
    rgb = np.empty((h, w, 3))
    for code, color in RGB.items():
        rgb[p.occ == code] = color
    extent = (-0.5, w - 0.5, h - 0.5, -0.5)  # cell (col, row) centred at x=col, y=row, row 0 on top
    ax.imshow(rgb, extent=extent, interpolation="nearest")
    for cells, label in p.regions:
        boxes = [Rectangle((c - 0.5, r - 0.5), 1, 1) for c, r in cells]
        if label:
            ax.add_collection(
                PatchCollection(boxes, facecolor=palette[label], alpha=REGION_ALPHA, edgecolor="none", zorder=2)
            )
        else:
            ax.add_collection(
                PatchCollection(
                    boxes, facecolor="none", edgecolor=UNLABELLED_HATCH, hatch="////", linewidth=0, zorder=2
                )
            )
    for kind, (c0, r0, c1, r1) in p.rooms:  # the wall box's interior outlined: neighbours share their wall line
        ax.add_patch(
            Rectangle(
                (c0 + 0.5, r0 + 0.5),
                c1 - c0 - 1,
                r1 - r0 - 1,
                facecolor="none",
                edgecolor=ROOM_EDGE,
                linewidth=1.4,
                linestyle="--",
                zorder=3,
            )
        )
        ax.text(
            (c0 + c1) / 2,
            r0 + 0.9,
            kind,
            ha="center",
            va="top",
            fontsize=6,
            color=ROOM_EDGE,
            zorder=6,
            path_effects=[patheffects.withStroke(linewidth=2, foreground="white")],
        )
    for c0, r0, c1, r1 in p.target_rooms:
        ax.add_patch(
            Rectangle(
                (c0 + 0.5, r0 + 0.5),
                c1 - c0 - 1,
                r1 - r0 - 1,
                facecolor="none",
                edgecolor=TARGET_COLOR,
                linewidth=2.2,
                zorder=3,
            )
        )
    if p.targets:
        boxes = [Rectangle((c - 0.5, r - 0.5), 1, 1) for c, r in p.targets]
        ax.add_collection(PatchCollection(boxes, facecolor="none", edgecolor=TARGET_COLOR, linewidth=2.2, zorder=4))
    if p.frontiers:
        ax.scatter(
            [c for c, _ in p.frontiers],
            [r for _, r in p.frontiers],
            marker="*",
            s=60,
            color=FRONTIER_COLOR,
            edgecolors="black",
            linewidths=0.5,
            zorder=5,
        )
    if p.path:
        xs, ys = [c for c, _ in p.path], [r for _, r in p.path]
        halo = [patheffects.Stroke(linewidth=3.5, foreground="white"), patheffects.Normal()]
        ax.plot(xs, ys, color=PATH_COLOR, linewidth=1.6, zorder=5, path_effects=halo)
        ax.plot(xs[:1], ys[:1], marker="o", markersize=7, color="#2ca02c", markeredgecolor="black", zorder=6)
        ax.plot(xs[-1:], ys[-1:], marker="X", markersize=8, color="#d62728", markeredgecolor="black", zorder=6)
    ax.set_xlim(-0.5, w - 0.5)
    ax.set_ylim(h - 0.5, -0.5)
    ax.tick_params(labelsize=6)
    ax.set_xlabel("col", fontsize=7)
    ax.set_ylabel("row", fontsize=7)
    ax.set_title(_title(p), fontsize=8)


def _legend(fig, labels: list[str], palette: dict[str, tuple], unlabelled: bool) -> None:
    handles = [
        Patch(facecolor=RGB[1], label="occupied"),
        Patch(facecolor=RGB[0], edgecolor="#999", label="free"),
        Patch(facecolor=RGB[-1], label="unknown"),
    ]
    handles += [Patch(facecolor=palette[n], alpha=REGION_ALPHA, label=f"found: {n}") for n in labels]
    if unlabelled:
        handles.append(
            Patch(facecolor="none", edgecolor=UNLABELLED_HATCH, hatch="////", linewidth=0, label="found: unlabelled")
        )
    handles += [
        Patch(facecolor="none", edgecolor=ROOM_EDGE, linestyle="--", label="true room"),
        Patch(facecolor="none", edgecolor=TARGET_COLOR, linewidth=2.0, label="target"),
        Line2D([], [], marker="*", linestyle="", color=FRONTIER_COLOR, markeredgecolor="black", label="frontier"),
        Line2D([], [], color=PATH_COLOR, linewidth=1.6, label="trajectory"),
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
    rows, cols = max(p.occ.shape[0] for p in drawable), max(p.occ.shape[1] for p in drawable)
    inch = MAP_INCHES / max(rows, cols)
    ncols = min(len(panels), PANELS_PER_LINE)
    nrows = math.ceil(len(panels) / ncols)
    fig, axes = plt.subplots(
        nrows, ncols, squeeze=False, figsize=(ncols * (cols * inch + 0.8), nrows * (rows * inch + 1.0) + 0.6)
    )
    labels = sorted({label for p in drawable for _, label in p.regions if label})
    palette = _palette(labels)
    for ax, p in zip(axes.flat, panels, strict=False):
        if p.why is None:
            _draw_panel(ax, p, palette)
        else:
            ax.axis("off")
            ax.text(0.5, 0.5, f"{p.model}: not drawn\n({p.why})", ha="center", va="center", fontsize=8, wrap=True)
    for ax in list(axes.flat)[len(panels) :]:
        ax.axis("off")
    unlabelled = any(label is None for p in drawable for _, label in p.regions)
    _legend(fig, labels, palette, unlabelled)
    fig.suptitle(_caption(problem_id, drawable[0].answer), fontsize=9)
    _save(fig, path, dpi)


def _caption(problem_id: str, answer: EvalAnswer) -> str:
    query = answer.metrics.get("query") or ""
    head = f"{problem_id} (scenario {scenario_of(answer)})"
    return f"{head}: {query}" if query else head


def episodes(answers: list[EvalAnswer], models: list[str]) -> dict[str, list[Panel]]:
    """Per query, a panel per row (each row's first sample of it); the queries one scenario after another (the
    first of each scenario in A, B, C, D order, then the second of each, ...), each scenario's in evaluate's order."""
    chosen: dict[str, dict[str, EvalAnswer]] = {}
    for a in answers:
        rows = chosen.setdefault(a.problem_id, {})
        if a.model not in rows or a.sample < rows[a.model].sample:
            rows[a.model] = a
    per_scenario: dict[str, list[str]] = {s: [] for s in scenario_order(answers)}
    for pid, rows in chosen.items():
        per_scenario[scenario_of(next(iter(rows.values())))].append(pid)
    ordered = [
        pid
        for i in range(max(map(len, per_scenario.values()), default=0))
        for pids in per_scenario.values()
        if i < len(pids)
        for pid in [pids[i]]
    ]
    return {pid: [panel(chosen[pid][m]) for m in models if m in chosen[pid]] for pid in ordered}


def _alt(pid: str, panels: list[Panel]) -> str:
    a = panels[0].answer
    query = a.metrics.get("query") or ""
    said = f" ({query})" if query else ""
    return (
        f"Episode {pid}, scenario {scenario_of(a)}{said}: each row's final map with the rooms it found "
        "coloured by label, the true rooms outlined, the frontiers, its path and the target"
    )


def write_all(answers: list[EvalAnswer], out_dir: Path, count: int, dpi: int, models=()) -> Pictures:
    """Draw the first ``count`` drawable episodes into out_dir as scene_episode_<i>.png (report.scene_episodes);
    removes the episode pictures an earlier report wrote and this one did not."""
    scenes = scene_answers(answers)
    return write_episode_pictures(
        episodes(scenes, model_order(scenes, models)),
        out_dir,
        count,
        dpi,
        setting="report.scene_episodes",
        file=FILE,
        pattern=PATTERN,
        draw_one=draw,
        alt=_alt,
        lacks="a map",
    )
