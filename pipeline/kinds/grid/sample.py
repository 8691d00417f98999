"""sample_problems for grid families: seeded episodes (layout, instruction, subgoals) with oracle lengths, split by
layout seeds.

An episode is drawn by the family's generator (family.yaml ``generator``; default
:func:`pipeline.worlds.houses.generate_house`, or the BabyAI levels of
:func:`pipeline.worlds.babyai.generate_level`) from a layout seed, a size
(family.yaml ``sizes``, the house's side in cells) and a task type (``task_types``
in turn). Its length is the oracle's number of moves on the agent's own map
(:func:`pipeline.kinds.grid.session.run_oracle`), and it is binned like a PDDL
plan (``sample.bins``, family.yaml's ``length``; quotas and size steering are
:class:`pipeline.sampling.quotas.FamilyPlan`'s).

Train and eval episodes come from two disjoint streams of layout seeds, so no
evaluation layout is ever trained on; an unseen family (held-out object classes
or room types, in its ``vocabulary``) is evaluation only. A draw the generator
refuses (an ambiguous BabyAI level), an unsolvable layout, a length outside the
bins and a layout drawn twice are rejected with their reason.
"""

from __future__ import annotations

import random
from dataclasses import dataclass, replace

from pipeline.families import load_generator
from pipeline.io import content_hash
from pipeline.kinds import Sampled
from pipeline.kinds.grid.schema import Grid
from pipeline.kinds.grid.session import run_oracle
from pipeline.kinds.groups import kind_settings
from pipeline.records import Problem, Reason, Rejection
from pipeline.sampling.quotas import FamilyPlan, as_sampled, family_counts
from pipeline.work import Item, Outcome

DEFAULT_GENERATOR = "pipeline.worlds.houses:generate_house"
DEFAULT_SIZE = 8  # a family.yaml without sizes: one 8x8 room
SPLITS = ("train", "eval")


@dataclass(frozen=True)
class Draw:
    family: str
    family_split: str
    generator: str
    seed: int
    size: int
    task_type: str
    vocabulary: dict
    split: str
    grid: Grid  # conf/grid (the oracle's rules and filter)


def draw_one(d: Draw) -> Outcome:
    """One episode and its oracle length (pure: the runner fans it out and caches it by the draw)."""
    where = {"family": d.family, "info": {"seed": d.seed, "size": d.size, "task_type": d.task_type, "split": d.split}}
    try:
        spec = load_generator(d.generator, f"family {d.family}")(d.seed, d.size, d.task_type, d.vocabulary)
    except ValueError as exc:  # a draw the generator refuses: an ambiguous level, a house too small for its rooms
        return Outcome.reject(Rejection(Reason.DRAW_FAILED, str(exc), **where))
    oracle = run_oracle(spec, d.grid)
    if oracle.get("unsolvable") or not oracle.get("success"):
        why = "no path to the target" if oracle.get("unsolvable") else "the oracle did not finish the episode"
        return Outcome.reject(Rejection(Reason.UNSOLVABLE, why, **where))
    moves = [f"[{x}, {y}]" for x, y in oracle["moves"]]
    spec = {**spec, "layout_split": f"{d.split}-layouts"}
    return Outcome.keep(
        Problem(
            id=f"{d.family}-{d.split}-{d.seed}",
            family=d.family,
            family_split=d.family_split,
            split=d.split,
            task_kind="grid",
            task_type=d.task_type,
            size=d.size,
            reference_length=len(moves),
            optimal_length=None,
            optimal=False,
            length_bin="",
            labeler="oracle",
            reference_plan=moves,
            key="",
            data=spec,
        )
    )


def _seed(base: int, family: str, split: str, i: int) -> int:
    """The i-th layout seed of a split's stream: the streams of train and eval never meet."""
    return int(content_hash(["grid layout", base, family, split, i])[:8], 16)


def _layout_key(spec: dict) -> str:
    """What makes two episodes the same: everything but their seed and split."""
    return content_hash({k: v for k, v in spec.items() if k not in ("seed", "layout_split")})


def sample_family(ctx, family) -> Sampled:

    s = ctx.cfg.sample
    family = as_sampled(family, s)
    if not family.sizes:  # the size knob of a grid family is the house's side in cells: one 8x8 room by default
        family = replace(family, sizes={"min": DEFAULT_SIZE, "max": DEFAULT_SIZE})
    grid, hashed = ctx.cfg.grid, kind_settings(ctx.config)["grid"]  # typed for the draw; its key: as composed
    plan = FamilyPlan.for_family(family, s, family_counts(family, s))
    lo, hi = family.size_range((DEFAULT_SIZE, DEFAULT_SIZE))
    task_types = list(family.task_types or ["goto"])
    vocabulary = dict(family.vocabulary or {})
    gen = family.generator or DEFAULT_GENERATOR
    rng = random.Random(f"{s.seed}/{family.seed_name}/grid")
    budget = max(1, plan.total) * s.max_draws_per_problem
    next_index = {split: 0 for split in SPLITS}
    kept: list[Problem] = []
    layouts: set[str] = set()
    drawn, dry = 0, 0
    while not plan.done() and drawn < budget and dry < s.give_up_after:
        draws = []
        short = [
            sp
            for sp in SPLITS
            if sp in plan.quotas and any(plan.quotas[sp][b] > plan.filled[sp][b] for b in range(len(plan.labels)))
        ]
        for k in range(s.batch):
            # In turn among the splits still short: one whose bin cannot fill must not starve the other.
            split = short[k % len(short)]
            i = next_index[split]
            next_index[split] += 1
            task_type = task_types[(i + SPLITS.index(split)) % len(task_types)]
            draws.append(
                Draw(
                    family.name,
                    family.family_split,
                    gen,
                    _seed(s.seed, family.seed_name, split, i),
                    plan.choose_size(rng),
                    task_type,
                    vocabulary,
                    split,
                    grid,
                )
            )
        items = [Item(ctx.key("grid sample", {**d.__dict__, "grid": hashed}), d) for d in draws]
        drawn += len(items)
        for item, outcome in zip(items, ctx.map(draw_one, items, progress=f"sample {family.name}"), strict=False):
            d = item.payload
            if not outcome.records:  # its rejection is collected by the runner
                plan.record(d.size, None)
                dry += 1
                continue
            p = outcome.records[0]
            plan.record(d.size, p.reference_length)
            b = plan.bin(p.reference_length)
            if b is None or (plan.max_length is not None and p.reference_length > plan.max_length):
                ctx.reject(
                    Rejection(
                        Reason.OUTSIDE_BINS,
                        f"oracle length {p.reference_length}",
                        key=item.key,
                        family=family.name,
                        problem_id=p.id,
                    )
                )
                dry += 1
                continue
            if plan.filled[d.split][b] >= plan.quotas[d.split][b]:
                ctx.reject(
                    Rejection(
                        Reason.BIN_FULL,
                        f"bin {plan.labels[b]} of {d.split} is full",
                        key=item.key,
                        family=family.name,
                        problem_id=p.id,
                    )
                )
                dry += 1
                continue
            layout = _layout_key(p.data)
            if layout in layouts:
                ctx.reject(
                    Rejection(
                        Reason.DUPLICATE, "the same layout and task", key=item.key, family=family.name, problem_id=p.id
                    )
                )
                dry += 1
                continue
            layouts.add(layout)
            plan.fill(d.split, b)
            kept.append(p.replace(key=item.key, length_bin=plan.label(p.reference_length)))
            dry = 0
    unfilled = {
        sp: [plan.labels[b] for b in range(len(plan.labels)) if plan.filled[sp][b] < plan.quotas[sp][b]]
        for sp in plan.quotas
    }
    summary = {
        "quotas": plan.quotas,
        "filled": plan.filled,
        "unfilled_bins": {k: v for k, v in unfilled.items() if v},
        "draws": drawn,
        "sizes": [lo, hi],
        "task_types": task_types,
        "generator": gen,
    }
    return Sampled(kept, summary)
