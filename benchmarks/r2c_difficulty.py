"""How hard a grid family's held-out episodes are, before any model is trained (issue 28's point 1).

    python benchmarks/r2c_difficulty.py FAMILY [--episodes 100] [--experiment r2c_quickstart]
        [--set rules.max_steps=24 ...] [--run runs/NAME] [--seeds 3] [--json PATH]

For each held-out episode it plays what every closed-loop table needs as its controls:

- what the agent sees at the start: the share of the house's cells (inside the outer walls) explored on the
  first board (after ``grid.look_around``, with ``grid.view_size``), and whether the first subgoal's target is
  on that board at all (when it is not, the episode needs exploration and target prediction);
- the oracle's path lengths: its moves on the agent's own map (what solve records, the length bins) and the
  full-map shortest path (SPL's reference), as a distribution;
- the random-legal row (a legal neighbour each turn, evaluate's ``random`` row) at the chosen ``T`` and ``F``,
  over ``--seeds`` seeds per episode, with its success by oracle-length bin.

The episodes are the family's eval-split draws as sample_problems makes them (its layout seeds, sizes and task
types; an unsolvable draw is skipped), before length balancing; ``--run`` reads a run's held-out problems
instead (``sample_problems/problems.jsonl``, the eval split of FAMILY). The grid settings are conf/grid's, or an
experiment's as Hydra composes them (``--experiment``, its defaults included), then the ``--set`` overrides.
"""

from __future__ import annotations

import argparse
import json
import random
import statistics
import sys
from collections import Counter
from pathlib import Path

from omegaconf import OmegaConf

REPO = Path(__file__).resolve().parents[1]
BINS = (1, 3, 5, 9, 17, 33)  # oracle-length bin edges of the printed table (moves): [1, 3), [3, 5), ...


def grid_settings(experiment: str | None, sets: list[str]):
    """The grid group as the experiment composes it (an experiment may build on another: r2c_quickstart on
    r2c_rooms), with the ``key=value`` overrides (YAML values), typed."""
    from pipeline.kinds.groups import group_config

    over: dict = {}
    for item in sets:
        key, sep, value = item.partition("=")
        if not sep:
            raise SystemExit(f"r2c_difficulty: --set {item!r}: expected KEY=VALUE (a key of conf/grid)")
        over[key] = _yaml(value)
    # The episodes are scored on the low-level planner: the reference rows are given the true subgoals anyway.
    return group_config("grid", {**over, "subgoals": "truth"}, experiment=experiment)


def _yaml(text: str):
    import yaml

    return yaml.safe_load(text)


def drawn_problems(family_name: str, episodes: int, grid) -> list:
    """The family's first ``episodes`` solvable eval-split draws, as sample_problems draws them."""
    from pipeline.families import load_family
    from pipeline.kinds.grid.sample import DEFAULT_GENERATOR, DEFAULT_SIZE, SPLITS, Draw, _seed, draw_one

    family = load_family(family_name, require_domain=False)
    if family.kind != "grid":
        raise SystemExit(f"r2c_difficulty: family {family_name} is of kind {family.kind}, not grid")
    seed = int(OmegaConf.load(REPO / "conf" / "sample" / "default.yaml").seed)
    lo, hi = family.size_range((DEFAULT_SIZE, DEFAULT_SIZE))
    task_types = list(family.task_types or ["goto"])
    rng = random.Random(f"{seed}/{family.seed_name}/grid")
    out, i = [], 0
    while len(out) < episodes and i < 20 * episodes:
        d = Draw(
            family.name,
            family.family_split,
            family.generator or DEFAULT_GENERATOR,
            _seed(seed, family.seed_name, "eval", i),
            rng.randint(lo, hi),
            task_types[(i + SPLITS.index("eval")) % len(task_types)],
            dict(family.vocabulary or {}),
            "eval",
            grid,
        )
        i += 1
        outcome = draw_one(d)
        if outcome.records and outcome.records[0].reference_length > 0:  # 0 moves: no episode (the sampler's rule)
            out.append(outcome.records[0])
    return out


def run_problems(run: Path, family: str) -> list:
    from pipeline.records import Problem

    path = run / "sample_problems" / "problems.jsonl"
    if not path.is_file():
        raise SystemExit(f"r2c_difficulty: {path} does not exist (is {run} a run with sample_problems?)")
    rows = [Problem.from_json(json.loads(line)) for line in path.read_text().splitlines() if line.strip()]
    return [p for p in rows if p.family == family and p.split == "eval"]


def first_look(problem, grid) -> dict:
    """What the agent knows on its first board: explored share and whether the target is on it."""
    import numpy as np

    from pipeline.kinds.grid.oracle import target_cells
    from pipeline.kinds.grid.session import GridSession
    from pipeline.worlds.board import UNEXPLORED, inside_walls

    s = GridSession(problem.data, grid)
    turn = s.turn()
    cells = s.board().cells
    inside = inside_walls(cells)
    explored = float(np.mean(cells[inside] != UNEXPLORED)) if inside.any() else 1.0
    return {
        "explored": explored,
        "target_seen": bool(turn is not None and target_cells(turn.board, turn.subgoal[1])),
        "shortest": s.shortest,
    }


def random_success(problem, grid, seed: int) -> bool:
    from pipeline.kinds.grid.episode import GridEpisode

    ep = GridEpisode(problem.data, {"grid": grid, "format": "compact", "style": "plan"})
    rng = random.Random(f"random row/{seed}/{problem.id}")
    while ep.messages() is not None:
        ep.feed(ep.reference_answer("random", rng).output)
    return bool(ep.score().success)


def bin_label(n: int) -> str:
    for lo, hi in zip(BINS, BINS[1:], strict=False):
        if lo <= n < hi:
            return f"{lo}-{hi - 1}"
    return f">={BINS[-1]}" if n >= BINS[-1] else f"<{BINS[0]}"


def measure(problems: list, grid, seeds: int) -> dict:
    rows = []
    for p in problems:
        look = first_look(p, grid)
        wins = [random_success(p, grid, k) for k in range(seeds)]
        rows.append({**look, "oracle": p.reference_length, "task_type": p.task_type, "random": sum(wins) / seeds})
    n = len(rows)
    by_bin: dict[str, list[float]] = {}
    for r in rows:
        by_bin.setdefault(bin_label(r["oracle"]), []).append(r["random"])
    oracle = sorted(r["oracle"] for r in rows)
    shortest = [r["shortest"] for r in rows if r["shortest"] is not None]
    return {
        "episodes": n,
        "explored_first": statistics.mean(r["explored"] for r in rows),
        "target_off_first_board": sum(not r["target_seen"] for r in rows) / n,
        "oracle_moves": {
            "mean": statistics.mean(oracle),
            "median": statistics.median(oracle),
            "p90": oracle[min(n - 1, int(0.9 * n))],
            "max": oracle[-1],
            "share_1_2": sum(m <= 2 for m in oracle) / n,
        },
        "shortest_mean": statistics.mean(shortest) if shortest else None,
        "random_success": statistics.mean(r["random"] for r in rows),
        "random_by_bin": {b: (len(v), statistics.mean(v)) for b, v in sorted(by_bin.items(), key=_bin_order)},
        "task_types": dict(Counter(r["task_type"] for r in rows)),
        "T": grid.rules.max_steps,
        "F": grid.rules.max_failures,
        "view_size": grid.view_size,
        "look_around": grid.look_around,
    }


def _bin_order(item) -> int:
    label = item[0]
    digits = "".join(ch if ch.isdigit() else " " for ch in label).split()
    return int(digits[0]) if digits else 0


def render(family: str, m: dict) -> str:
    o = m["oracle_moves"]
    lines = [
        f"## {family}: {m['episodes']} held-out episodes (T={m['T']}, F={m['F']}, view {m['view_size']}, "
        f"look-around {'on' if m['look_around'] else 'off'})",
        "",
        "| measure | value |",
        "|---|---|",
        f"| explored after the first look | {m['explored_first']:.2f} |",
        f"| target off the first board | {m['target_off_first_board']:.2f} |",
        f"| oracle moves (agent's map): mean / median / p90 / max | {o['mean']:.1f} / {o['median']:g} / "
        f"{o['p90']} / {o['max']} |",
        f"| oracle episodes of 1-2 moves | {o['share_1_2']:.2f} |",
        f"| full-map shortest, mean | {m['shortest_mean']:.1f} |" if m["shortest_mean"] is not None else "",
        f"| random legal success at T={m['T']} | {m['random_success']:.2f} |",
        f"| task types | {', '.join(f'{k} {v}' for k, v in sorted(m['task_types'].items()))} |",
        "",
        "| oracle moves | episodes | random legal success |",
        "|---|---|---|",
        *(f"| {b} | {n} | {s:.2f} |" for b, (n, s) in m["random_by_bin"].items()),
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("family")
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--seeds", type=int, default=3, help="random-legal plays per episode")
    ap.add_argument("--experiment", default=None, help="the grid settings as experiment=NAME composes them")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a conf/grid key")
    ap.add_argument("--run", type=Path, default=None, help="a run's held-out problems instead of fresh draws")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)
    from pipeline.errors import ConfigError

    try:
        grid = grid_settings(args.experiment, args.set)
    except ConfigError as exc:
        print(f"r2c_difficulty: {exc}", file=sys.stderr)
        return 2
    problems = run_problems(args.run, args.family) if args.run else drawn_problems(args.family, args.episodes, grid)
    problems = problems[: args.episodes]
    if not problems:
        print(f"r2c_difficulty: no held-out {args.family} episodes", file=sys.stderr)
        return 2
    m = measure(problems, grid, args.seeds)
    print(render(args.family, m))
    if args.json:
        args.json.write_text(json.dumps(m, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
