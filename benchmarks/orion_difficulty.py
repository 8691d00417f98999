"""How hard the scene kind's held-out queries are, and whether its scripted rows separate (issue 29's point 2).

    python benchmarks/orion_difficulty.py [--experiment orionnav_quickstart] [--run RUN] [--limit N]
        [--rows planner expert ...] [--seeds 1] [--set scene.key=value ...] [--json PATH]

The queries are an experiment's held-out ones: ``--run`` reads a run's (``sample_problems/problems.jsonl``, its
eval split), else ``sample_problems`` of ``--experiment`` is run into a temporary folder (seconds), so they are
exactly the ones its evaluate plays. The scene settings are the experiment's as Hydra composes them, with ``--set``
overrides (``scene.``-prefixed or not). Every row is played closed loop as evaluate plays it
(:meth:`SceneEpisode.reference_answer`), and for each query it prints what makes it hard before any model:

- what the agent knows after its first 360° scan: the share of the house's floor mapped, and whether a true
  instance of the target is in its object map (a room query: whether a room of that type is in view);
- the oracle's path (moves, and its env steps: the step budget's unit) and the budget each query gets;
- each row's success per scenario and overall, SPL, planner calls, and its failure causes;
- the paired sign test of the expert against each control (goto_if_seen, random_valid), on the same queries.

``--seeds N`` plays every query with the episode seeds 0..N-1 (evaluate's ``eval.seed`` is 0): the noisy
detector's draws, the exploration's random goals and random_valid's commands; the tables pool them (the paired
tests pair each query and seed) and each row's success per seed is listed, so its spread shows.

It ends with issue 29's two figures, each as ``holds`` or ``does not hold``: random_valid at most 0.3, and the
scripted frontier rule (goto_if_seen) at least 0.15 below the expert.
"""

from __future__ import annotations

import argparse
import json
import random
import statistics
import subprocess
import sys
import tempfile
from collections import Counter
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
ROWS = ("planner", "expert", "frontier_search", "goto_if_seen", "random_valid", "object_map_rule")
RANDOM_MAX, GAP_MIN = 0.3, 0.15  # the figures


def _yaml(text: str):
    import yaml

    return yaml.safe_load(text)


def scene_settings(experiment: str | None, sets: list[str]):
    """The scene group as the experiment composes it (its defaults included), with the overrides, typed."""
    from pipeline.kinds.groups import group_config

    over: dict = {}
    for item in sets:
        key, sep, value = item.partition("=")
        if not sep:
            raise SystemExit(f"orion_difficulty: --set {item!r}: expected KEY=VALUE (a key of conf/scene)")
        over[key.removeprefix("scene.")] = _yaml(value)
    return group_config("scene", over, experiment=experiment)


def held_out(experiment: str, run: Path | None) -> list:
    """The held-out scene queries of a run, or of the experiment's own sample_problems."""
    from pipeline.records import Problem

    if run is None:
        tmp = Path(tempfile.mkdtemp(prefix="orion_difficulty_"))
        cmd = [sys.executable, "-m", "pipeline", "stage=sample_problems", f"experiment={experiment}"]
        cmd += ["run=heldout", f"outputs_dir={tmp}"]
        done = subprocess.run(cmd, cwd=tmp, capture_output=True, text=True, check=False)
        if done.returncode != 0:
            raise SystemExit(f"orion_difficulty: sample_problems failed:\n{done.stderr[-2000:]}")
        run = tmp / "heldout"
    path = run / "sample_problems" / "problems.jsonl"
    if not path.is_file():
        raise SystemExit(f"orion_difficulty: {path} does not exist (is {run} a run with sample_problems?)")
    rows = [Problem.from_json(json.loads(line)) for line in path.read_text().splitlines() if line.strip()]
    return [p for p in rows if p.task_kind == "scene" and p.split == "eval"]


def first_scan(problem, scene) -> dict:  # seed 0: what evaluate's episodes see first
    """What the agent knows after the first 360° scan: the floor mapped, the target in the map."""
    import numpy as np

    from pipeline.kinds.scene.episode import SceneEpisode
    from pipeline.kinds.scene.mapping import UNKNOWN
    from pipeline.kinds.scene.scenarios import room_cells, target_goals

    ep = SceneEpisode(problem.data, {"scene": scene, "format": "compact"})
    ep.messages()  # the scan Algorithm 1 starts with
    occ = ep.robot.occupancy()
    floor = {cell for x in problem.data["rooms"] for cell in room_cells(x["box"])}
    known = sum(occ[r, c] != UNKNOWN for c, r in floor) / max(1, len(floor))
    if problem.data["query"]["kind"] == "room":  # a room query's goals: the target rooms' interior
        seen = bool(target_goals(problem.data) & ep.robot.viewed)
    else:
        seen = ep.target_mapped()
    return {"floor_known": float(known), "target_known": seen, "prebuilt": bool(np.all(occ != UNKNOWN))}


def play(problem, scene, row: str, seed: int = 0) -> dict:
    from pipeline.kinds.scene.episode import SceneEpisode

    ep = SceneEpisode(problem.data, {"scene": scene, "format": "compact", "seed": seed})
    rng = random.Random(0)
    while ep.messages() is not None:
        ep.feed(ep.reference_answer(row, rng).output)
    m = ep.score().metrics
    return {k: m[k] for k in ("success", "spl", "calls", "steps", "step_budget", "failure_cause", "scenario")}


def sign(a: dict[str, bool], b: dict[str, bool]) -> dict:
    from pipeline.report.stats import sign_test

    t = sign_test(a, b)
    return {"wins": t.wins, "losses": t.losses, "ties": t.ties, "p": t.p}


def measure(problems: list, scene, rows: list[str], seeds: int = 1) -> dict:
    looks = [first_scan(p, scene) for p in problems]
    played = {row: {f"{p.id}/{k}": play(p, scene, row, k) for p in problems for k in range(seeds)} for row in rows}
    scenarios = sorted({p.task_type for p in problems}, key=lambda s: (len(s) > 1, s))
    out: dict = {
        "queries": len(problems),
        "scenarios": dict(Counter(p.task_type for p in problems)),
        "floor_known_after_scan": statistics.mean(x["floor_known"] for x in looks if not x["prebuilt"]),
        "target_known_after_scan": statistics.mean(x["target_known"] for x in looks),
        "oracle_moves": statistics.mean(p.data["shortest"] for p in problems),
        "oracle_steps": statistics.mean(p.data["oracle_steps"] for p in problems),
        "budget": statistics.mean(e["step_budget"] for e in next(iter(played.values())).values()),
        "seeds": seeds,
        "rooms": statistics.mean(len(p.data["rooms"]) for p in problems),
        "rows": {},
    }
    for row, got in played.items():
        eps = list(got.values())
        out["rows"][row] = {
            "success": statistics.mean(e["success"] for e in eps),
            "by_scenario": {
                s: statistics.mean(e["success"] for e in eps if e["scenario"] == s)
                for s in scenarios
                if any(e["scenario"] == s for e in eps)
            },
            "per_seed": [
                statistics.mean(e["success"] for key, e in got.items() if key.endswith(f"/{k}")) for k in range(seeds)
            ],
            "spl": statistics.mean(e["spl"] for e in eps),
            "calls": statistics.mean(e["calls"] for e in eps),
            "causes": dict(Counter(e["failure_cause"] for e in eps if not e["success"]).most_common()),
        }
    if "expert" in played:
        wins = {row: {k: v["success"] for k, v in got.items()} for row, got in played.items()}
        out["expert_vs"] = {c: sign(wins["expert"], wins[c]) for c in ("goto_if_seen", "random_valid") if c in wins}
    return out


def checks(m: dict) -> list[tuple[str, bool | None]]:
    rows = m["rows"]
    rand = rows.get("random_valid", {}).get("success")
    gap = None
    if "expert" in rows and "goto_if_seen" in rows:
        gap = rows["expert"]["success"] - rows["goto_if_seen"]["success"]
    return [
        (f"random_valid at most {RANDOM_MAX}: {_f(rand)}", None if rand is None else rand <= RANDOM_MAX),
        (f"expert - goto_if_seen at least {GAP_MIN}: {_f(gap)}", None if gap is None else gap >= GAP_MIN),
    ]


def _f(x) -> str:
    return "–" if x is None else f"{x:.2f}"


def render(m: dict) -> str:
    scen = list(next(iter(m["rows"].values()))["by_scenario"])
    lines = [
        f"## {m['queries']} held-out queries ({', '.join(f'{k} {v}' for k, v in m['scenarios'].items())}), "
        f"{m['seeds']} seed(s) each",
        "",
        "| measure | value |",
        "|---|---|",
        f"| rooms per house | {m['rooms']:.1f} |",
        f"| floor mapped after the first scan (no pre-built map) | {m['floor_known_after_scan']:.2f} |",
        f"| target known after the first scan | {m['target_known_after_scan']:.2f} |",
        f"| oracle moves (mean) | {m['oracle_moves']:.1f} |",
        f"| oracle env steps (mean) | {m['oracle_steps']:.1f} |",
        f"| step budget (mean) | {m['budget']:.1f} |",
        "",
        "| row | " + " | ".join(scen) + " | all | per seed | SPL | calls | failure causes |",
        "|---|" + "---|" * (len(scen) + 5),
    ]
    for row, r in m["rows"].items():
        causes = ", ".join(f"{k} {v}" for k, v in r["causes"].items()) or "–"
        cells = " | ".join(_f(r["by_scenario"].get(s)) for s in scen)
        per = " ".join(_f(x) for x in r["per_seed"])
        lines.append(f"| {row} | {cells} | {r['success']:.2f} | {per} | {r['spl']:.2f} | {r['calls']:.2f} | {causes} |")
    for control, t in (m.get("expert_vs") or {}).items():
        p = "–" if t["p"] is None else f"{t['p']:.3g}"
        lines.append(f"\nexpert against {control}: {t['wins']} wins, {t['losses']} losses, sign test p = {p}")
    lines.append("")
    lines += [f"- {text}: {'holds' if ok else '–' if ok is None else 'does not hold'}" for text, ok in checks(m)]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--experiment", default="orionnav_quickstart")
    ap.add_argument("--run", type=Path, default=None, help="read this run's held-out queries instead")
    ap.add_argument("--limit", type=int, default=None, help="the first N queries only")
    ap.add_argument("--rows", nargs="+", default=list(ROWS))
    ap.add_argument("--seeds", type=int, default=1, help="episode seeds per query (0..N-1)")
    ap.add_argument("--set", dest="sets", nargs="*", default=[], metavar="KEY=VALUE")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)
    from pipeline.errors import ConfigError

    try:
        scene = scene_settings(args.experiment, args.sets)
    except ConfigError as exc:
        print(f"orion_difficulty: {exc}", file=sys.stderr)
        return 2
    problems = held_out(args.experiment, args.run)[: args.limit]
    if not problems:
        raise SystemExit("orion_difficulty: no held-out scene query")
    m = measure(problems, scene, args.rows, args.seeds)
    print(render(m))
    if args.json:
        args.json.write_text(json.dumps(m, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
