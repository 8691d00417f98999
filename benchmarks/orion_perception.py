"""Object association and room clustering against perception noise (issue 29's point 1), on explored houses.

    python benchmarks/orion_perception.py [--episodes 20] [--size 28] [--steps 120] [--scales 0 0.5 1 2]
        [--plot PATH] [--json PATH]

For each noise scale s, every rate of conf/scene's ``noise`` block is multiplied by s (capped at 1) and
``scene.perception=noisy`` (s = 0 is ground-truth perception); the robot explores each house for ``--steps``
env steps (frontier exploration, the same seeded goals at every scale) and its object map is scored:
association precision and recall (:func:`pipeline.kinds.scene.mapping.association_scores`: instances matched
one-to-one to true objects of their class) and the room clustering's ARI against the true rooms (the paper's
DBSCAN on object positions, ``scene.rooms``). Prints a Markdown table of the means; ``--plot`` draws them against
the scale.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import random
import statistics
from dataclasses import fields, replace
from pathlib import Path


def scaled(scene, s: float):
    noise = replace(scene.noise, **{f.name: min(1.0, getattr(scene.noise, f.name) * s) for f in fields(scene.noise)})
    return replace(scene, perception="noisy" if s > 0 else "gt", noise=noise)


def houses(episodes: int, size: int) -> list[dict]:
    from pipeline.kinds.scene.scenarios import make_scene_episode

    out, seed = [], 0
    while len(out) < episodes and seed < 20 * episodes:
        with contextlib.suppress(ValueError):
            out.append(make_scene_episode(seed, size, "B"))
        seed += 1
    return out


def score(spec: dict, scene, steps: int) -> dict:
    import numpy as np

    from pipeline.kinds.scene.mapping import UNKNOWN, association_scores
    from pipeline.kinds.scene.robot import Robot
    from pipeline.kinds.scene.rooms import ari, object_regions

    robot = Robot(spec, scene, seed=0)
    robot.explore(steps, random.Random(f"explore/{spec['seed']}"))
    instances = robot.objects.instances()
    known = {(int(c), int(r)) for r, c in zip(*np.nonzero(robot.occupancy() != UNKNOWN), strict=False)}
    out = association_scores(instances, spec, known)
    regions = object_regions(instances, eps=scene.rooms.eps, min_samples=scene.rooms.min_samples)
    out["ari"] = float(ari(regions, instances, spec)) if len(instances) >= 2 else None
    out["instances"] = len(instances)
    return out


def measure(scales: list[float], episodes: int, size: int, steps: int) -> list[dict]:
    from pipeline.kinds.groups import group_config

    base = group_config("scene")
    specs = houses(episodes, size)
    rows = []
    for s in scales:
        got = [score(spec, scaled(base, s), steps) for spec in specs]

        def mean(key, got=got):
            values = [g[key] for g in got if g[key] is not None]
            return statistics.mean(values) if values else None

        rows.append(
            {
                "scale": s,
                "episodes": len(got),
                "precision": mean("association_precision"),
                "recall": mean("association_recall"),
                "ari": mean("ari"),
                "instances": mean("instances"),
            }
        )
    return rows


def render(rows: list[dict], size: int, steps: int) -> str:
    def f(v):
        return "–" if v is None else f"{v:.2f}"

    lines = [
        f"## Object map against perception noise ({rows[0]['episodes']} houses of {size} cells, {steps} steps)",
        "",
        "| noise scale | association precision | association recall | room ARI | instances |",
        "|---:|---:|---:|---:|---:|",
    ]
    lines += [
        f"| {r['scale']:g} | {f(r['precision'])} | {f(r['recall'])} | {f(r['ari'])} | {f(r['instances'])} |"
        for r in rows
    ]
    return "\n".join(lines)


def plot(rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 3.2))
    xs = [r["scale"] for r in rows]
    for key, label in (("precision", "association precision"), ("recall", "association recall"), ("ari", "ARI")):
        ax.plot(xs, [r[key] if r[key] is not None else float("nan") for r in rows], marker="o", label=label)
    ax.set_xlabel("noise scale (x conf/scene noise rates)")
    ax.set_ylim(0, 1.05)
    ax.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--size", type=int, default=28)
    ap.add_argument("--steps", type=int, default=120)
    ap.add_argument("--scales", type=float, nargs="+", default=[0.0, 0.5, 1.0, 2.0])
    ap.add_argument("--plot", type=Path, default=None)
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)
    rows = measure(args.scales, args.episodes, args.size, args.steps)
    print(render(rows, args.size, args.steps))
    if args.plot:
        plot(rows, args.plot)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
