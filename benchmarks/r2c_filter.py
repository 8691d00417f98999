"""The R2C environment filter's cost per step at W=64, against its plain-loop reference, and prompt size against W.

    python benchmarks/r2c_filter.py [--steps 300] [--loop-maps 5] [--json PATH]
    python benchmarks/r2c_filter.py --render benchmarks/results/r2c_filter.json

Part 1, milliseconds per step on a 64×64-cell house (W=64): the board build
(``chessboard.m2c``: dilation, max-pool, goal-aware aggregation) plus its text
(``board_text``, the paper's format), side by side with ``chessboard.m2c_loops`` (the same
filter in plain Python loops) plus the same text, on the same maps in one run, and their
ratio. Maps: a random one (70% explored, 15% obstacle pixels, 8 classes) and the real
``SemanticMap`` an agent accumulates from MiniGrid's egocentric 7×7 views walking a 64×64
house of 16 rooms (``update`` is timed too), each at scale 1 and 5 map pixels per cell
(the paper's M/W is 5), δ=0 and δ=1 px. The vectorized filter is timed on every walk step
(median of the best of 3 per step); the loop one on ``--loop-maps`` of the same maps, and the vectorized one again on
exactly those for the ratio.

Part 2, prompt size against W (8, 16, 25, 32, 64): the board text of a fully explored
house of W×W cells (walls, rooms of about 8×8 with doorways, a few furniture rectangles
and small objects per room; 5 seeds, mean), in the paper's format and the compact one,
with ``keep=relevant`` (obstacles + the target: what the model sees) and ``keep=all`` (every
class named). Tokens are ``chessboard.count_tokens`` (each run of letters/digits and each
punctuation mark is one token, close to a BPE tokenizer on coordinate lists). A fully
explored map is the upper bound of an episode's boards.
"""

from __future__ import annotations

import argparse
import itertools
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from pipeline.kinds.grid.chessboard import board_text, count_tokens, m2c, m2c_loops
from pipeline.worlds.board import board_of_grid
from pipeline.worlds.semantic_map import SemanticMap

W = 64
FURNITURE = ("table", "sofa", "bed", "shelf", "desk", "counter")
SMALL = ("mug", "apple", "book", "plate")


# ---- maps ---------------------------------------------------------------------------------------------------
def random_map(rng: np.random.Generator, cells: int, scale: int, classes: int = 8) -> SemanticMap:
    """Random pixels: 70% explored, 15% obstacle, each class 2% (all inside the explored part)."""
    smap = SemanticMap(cells, cells, scale)
    smap.explored[:] = rng.random(smap.shape) < 0.7
    smap.obstacle[:] = (rng.random(smap.shape) < 0.15) & smap.explored
    for i in range(classes):
        k = smap.class_index(f"class{i}")
        smap.channels[k] = (rng.random(smap.shape) < 0.02) & smap.explored
    return smap


def house_layout(rng: np.random.Generator, cells: int, room: int = 8) -> dict[tuple[int, int], str | None]:
    """MiniGrid (col, row) -> 'wall' / a furniture or object name: rooms of about ``room`` cells with doorways."""
    out: dict[tuple[int, int], str | None] = {}
    walls = [0, *range(room, cells - 2, room), cells - 1]  # wall lines (rows and columns alike)
    for w in walls:
        for i in range(cells):
            out[(w, i)] = out[(i, w)] = "wall"
    for a, b in itertools.pairwise(walls):  # a doorway in every inner wall segment
        for w in walls[1:-1]:
            out.pop((w, int(rng.integers(a + 1, b))), None)
            out.pop((int(rng.integers(a + 1, b)), w), None)
    for c0, c1 in itertools.pairwise(walls):
        for r0, r1 in itertools.pairwise(walls):
            if c1 - c0 < 4 or r1 - r0 < 4:
                continue
            for _ in range(2):  # two furniture rectangles per room, inside it, off the walls' doorways
                h, w = int(rng.integers(1, 3)), int(rng.integers(1, 4))
                col = int(rng.integers(c0 + 2, max(c0 + 3, c1 - w - 1)))
                row = int(rng.integers(r0 + 2, max(r0 + 3, r1 - h - 1)))
                name = FURNITURE[int(rng.integers(len(FURNITURE)))]
                for dc in range(w):
                    for dr in range(h):
                        if c0 < col + dc < c1 and r0 < row + dr < r1:
                            out[(col + dc, row + dr)] = name
            col, row = int(rng.integers(c0 + 1, c1)), int(rng.integers(r0 + 1, r1))
            if (col, row) not in out:
                out[(col, row)] = SMALL[int(rng.integers(len(SMALL)))]
    return out


def house_map(rng: np.random.Generator, cells: int, scale: int = 1) -> SemanticMap:
    """The fully explored semantic map of :func:`house_layout`."""
    smap = SemanticMap(cells, cells, scale)
    smap.explored[:] = True
    s = scale
    for (col, row), name in house_layout(rng, cells).items():
        block = (slice(row * s, row * s + s), slice(col * s, col * s + s))
        if name == "wall":
            smap.obstacle[block] = True
        else:
            k = smap.class_index(name)
            smap.channels[k][block] = True
    return smap


def house_env(seed: int, cells: int = W):
    """A MiniGrid env of the same house (walls; furniture as grey boxes, objects as balls), agent inside."""
    from minigrid.core.grid import Grid
    from minigrid.core.mission import MissionSpace
    from minigrid.core.world_object import Ball, Box, Wall
    from minigrid.minigrid_env import MiniGridEnv

    colors = ("red", "green", "blue", "purple", "yellow", "grey")

    class House(MiniGridEnv):
        def __init__(self):
            super().__init__(
                mission_space=MissionSpace(mission_func=lambda: "walk"),
                width=cells,
                height=cells,
                max_steps=10_000,
                see_through_walls=False,
            )

        def _gen_grid(self, width, height):
            self.grid = Grid(width, height)
            rng = np.random.default_rng(seed)
            for (col, row), name in house_layout(rng, cells).items():
                if name == "wall":
                    self.grid.set(col, row, Wall())
                elif name in FURNITURE:
                    self.grid.set(col, row, Box(colors[FURNITURE.index(name)]))
                else:
                    self.grid.set(col, row, Ball(colors[SMALL.index(name)]))
            self.place_agent()

    env = House()
    env.reset(seed=seed)
    return env


def walk_maps(seed: int, scale: int, steps: int) -> tuple[list[SemanticMap], list[float]]:
    """The agent's accumulated map after each step of a random walk (forward, turning when blocked) and the
    milliseconds of each ``SemanticMap.update``."""
    from minigrid.core.actions import Actions

    env = house_env(seed)
    rng = np.random.default_rng(seed)
    smap = SemanticMap(env.width, env.height, scale)
    maps, update_ms = [], []
    for _ in range(steps):
        front = env.grid.get(*env.front_pos)
        if (front is None or front.can_overlap()) and rng.random() < 0.8:
            env.step(Actions.forward)
        else:
            env.step(Actions.left if rng.random() < 0.5 else Actions.right)
        obs = env.gen_obs()
        t0 = time.perf_counter()
        smap.update(obs["image"], env.agent_pos, env.agent_dir)
        update_ms.append((time.perf_counter() - t0) * 1e3)
        maps.append(smap.copy())
    return maps, update_ms


# ---- part 1: milliseconds per step ---------------------------------------------------------------------------
def step_ms(fn, smap: SemanticMap, target: str | None, dilation: int, reps: int = 1) -> tuple[float, float]:
    """Best of ``reps``: milliseconds of the board of a map and of its text (paper format)."""
    build = text = float("inf")
    for _ in range(reps):
        t0 = time.perf_counter()
        board = fn(smap, target, dilation, "relevant")
        t1 = time.perf_counter()
        board_text(board)
        t2 = time.perf_counter()
        build, text = min(build, t1 - t0), min(text, t2 - t1)
    return build * 1e3, text * 1e3


def filter_row(name: str, maps: list[SemanticMap], dilation: int, loop_maps: int, update_ms=None) -> dict:
    last = maps[-1]
    target = last.classes[-1] if last.classes else None
    vec = [step_ms(m2c, m, target, dilation, reps=3) for m in maps]
    # Spread over the walk, the last step always among them (the fullest map).
    picked = [maps[i] for i in np.linspace(len(maps) - 1, 0, min(loop_maps, len(maps)))[::-1].round().astype(int)]
    vec_same = [step_ms(m2c, m, target, dilation, reps=3) for m in picked]
    loops = [step_ms(m2c_loops, m, target, dilation) for m in picked]
    for m in picked:  # the two give the same board, or the timing compares different work
        assert m2c(m, target, dilation) == m2c_loops(m, target, dilation)
    med = statistics.median
    board = board_of_grid(m2c(last, target, dilation))  # the prompt's board: inside the outer wall
    return {
        "map": name,
        "W": last.width,
        "scale": last.scale,
        "dilation": dilation,
        "pixels": f"{last.shape[0]}×{last.shape[1]}",
        "classes": len(last.classes),
        "explored": float(last.explored.mean()),
        "steps": len(maps),
        "loop_maps": len(picked),
        "m2c_ms": med([b for b, _ in vec]),
        "text_ms": med([t for _, t in vec]),
        "m2c_ms_same": med([b for b, _ in vec_same]),
        "text_ms_same": med([t for _, t in vec_same]),
        "loops_m2c_ms": med([b for b, _ in loops]),
        "build_ratio": med([b for b, _ in loops]) / med([b for b, _ in vec_same]),
        "step_ratio": med([b + t for b, t in loops]) / med([b + t for b, t in vec_same]),
        "update_ms": med(update_ms) if update_ms else None,
        "tokens_paper": count_tokens(board_text(board, "paper")),
        "tokens_compact": count_tokens(board_text(board, "compact")),
    }


# ---- part 2: tokens against W --------------------------------------------------------------------------------
def token_rows(sizes: list[int], seeds: int) -> list[dict]:
    rows = []
    for cells in sizes:
        counts: dict[tuple[str, str], list[int]] = {}
        listed: dict[str, list[int]] = {}
        for seed in range(seeds):
            smap = house_map(np.random.default_rng(seed), cells)
            target = next((c for c in smap.classes if c in SMALL), None)
            for keep in ("relevant", "all"):
                board = board_of_grid(m2c(smap, target, keep=keep))  # as the prompt shows it
                listed.setdefault(keep, []).append(sum(len(v) for v in board.occupancy().values()))
                for fmt in ("paper", "compact"):
                    counts.setdefault((keep, fmt), []).append(count_tokens(board_text(board, fmt)))
        row = {"W": cells, "seeds": seeds}
        for (keep, fmt), v in counts.items():
            row[f"{keep}_{fmt}"] = statistics.mean(v)
        for keep, v in listed.items():
            row[f"{keep}_cells"] = statistics.mean(v)
        rows.append(row)
    return rows


def tables(result: dict) -> str:
    k = result["filter"][0]["loop_maps"]
    out = [
        (
            "Per step at W=64 (keep=relevant; text in the paper's format), milliseconds, median over the walk's "
            f"steps (update, m2c, text; best of 3 each) or over {k} of its maps (loops; the ratios compare both on "
            f"those {k}); explored and tokens: the last map:"
        ),
        "",
        (
            "| map | scale | δ px | map pixels | classes | explored | update | m2c | text | m2c, loops | "
            "m2c loops / vectorized | step (m2c + text) loops / vectorized | tokens paper / compact |"
        ),
        "| --- | ---: | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for r in result["filter"]:
        upd = f"{r['update_ms']:.2f}" if r["update_ms"] is not None else "-"
        out.append(
            f"| {r['map']} | {r['scale']} | {r['dilation']} | {r['pixels']} | {r['classes']} | "
            f"{r['explored']:.0%} | {upd} | {r['m2c_ms']:.2f} | {r['text_ms']:.2f} | "
            f"{r['loops_m2c_ms']:.0f} | {r['build_ratio']:.0f}× | {r['step_ratio']:.0f}× | "
            f"{r['tokens_paper']} / {r['tokens_compact']} |"
        )
    out += [
        "",
        "Board text against W (a fully explored house of W x W cells, its board the (W-2) x (W-2) inside the outer"
        " wall; mean over seeds), tokens (count_tokens):",
        "",
        (
            "| W | cells listed (relevant) | paper, relevant | compact, relevant | cells listed (all) | "
            "paper, all | compact, all |"
        ),
        "| ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for r in result["tokens"]:
        out.append(
            f"| {r['W']} | {r['relevant_cells']:.0f} | {r['relevant_paper']:.0f} | "
            f"{r['relevant_compact']:.0f} | {r['all_cells']:.0f} | {r['all_paper']:.0f} | "
            f"{r['all_compact']:.0f} |"
        )
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=300, help="walk steps per scale (each one timed)")
    ap.add_argument("--loop-maps", type=int, default=5, help="maps the slow loop version is timed on")
    ap.add_argument("--sizes", type=int, nargs="+", default=[8, 16, 25, 32, 64])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--json", type=Path, help="also write every number to this file")
    ap.add_argument("--render", type=Path, help="print the tables of a JSON file written earlier, run nothing")
    args = ap.parse_args(argv)
    if args.render:
        print(tables(json.loads(args.render.read_text())))
        return 0

    t0 = time.perf_counter()
    m2c(random_map(np.random.default_rng(0), 8, 5), None, 1)  # warm up: scipy and skimage load on first use
    rows = []
    for scale in (1, 5):
        rng = np.random.default_rng(0)
        rand = [random_map(rng, W, scale) for _ in range(max(args.loop_maps, 3))]
        rows.append(filter_row("random", rand, 0, args.loop_maps))
        maps, upd = walk_maps(0, scale, args.steps)
        rows.append(filter_row("walk", maps, 0, args.loop_maps, upd))
        rows.append(filter_row("walk", maps, 1, args.loop_maps, upd))
    result = {"filter": rows, "tokens": token_rows(args.sizes, args.seeds), "seconds": time.perf_counter() - t0}
    print(tables(result))
    print(f"\n({result['seconds']:.0f} s)")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
