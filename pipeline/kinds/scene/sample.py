"""sample_problems for scene families: seeded queries (house, start, target, scenario), split by layout seeds.

A family's ``task_types`` are its scenarios (``A``-``D``, :mod:`pipeline.kinds.scene.scenarios`); each split's
count is shared evenly among them (the first ones get the remainder), and a problem's ``length_bin`` is its
scenario, so evaluate's per-bin tables are per-scenario ones. ``sizes`` is the house's side in cells. Train and
eval queries come from two disjoint streams of layout seeds, so no evaluation house is ever trained on. A seed
whose house cannot hold the scenario, and a query drawn twice, are rejected with the reason.
"""

from __future__ import annotations

import random
from dataclasses import dataclass

from pipeline.errors import ConfigError
from pipeline.families import load_generator
from pipeline.io import content_hash
from pipeline.kinds import Sampled
from pipeline.kinds.scene.scenarios import SCENARIOS
from pipeline.records import Problem, Reason, Rejection
from pipeline.sampling.quotas import as_sampled, family_counts
from pipeline.work import Item, Outcome

DEFAULT_GENERATOR = "pipeline.kinds.scene.scenarios:make_scene_episode"
DEFAULT_SIZE = 14  # a family.yaml without sizes: houses of two or three rooms
SPLITS = ("train", "eval")


@dataclass(frozen=True)
class Draw:
    family: str
    family_split: str
    generator: str
    seed: int
    size: int
    scenario: str
    vocabulary: dict
    split: str


def draw_one(d: Draw) -> Outcome:
    """One query (pure: the runner fans it out and caches it by the draw)."""
    where = {"family": d.family, "info": {"seed": d.seed, "size": d.size, "scenario": d.scenario, "split": d.split}}
    try:
        spec = load_generator(d.generator, f"family {d.family}")(d.seed, d.size, d.scenario, d.vocabulary)
    except ValueError as exc:  # a house that cannot hold the scenario
        return Outcome.reject(Rejection(Reason.DRAW_FAILED, str(exc), **where))
    spec = {**spec, "layout_split": f"{d.split}-layouts"}
    return Outcome.keep(
        Problem(
            id=f"{d.family}-{d.split}-{d.scenario}-{d.seed}",
            family=d.family,
            family_split=d.family_split,
            split=d.split,
            task_kind="scene",
            task_type=d.scenario,
            size=d.size,
            reference_length=int(spec["shortest"]),
            optimal_length=None,
            optimal=False,
            length_bin=d.scenario,
            labeler="oracle",
            reference_plan=[],
            key="",
            data=spec,
        )
    )


def _seed(base: int, family: str, split: str, i: int) -> int:
    """The i-th layout seed of a split's stream: the streams of train and eval never meet."""
    return int(content_hash(["scene layout", base, family, split, i])[:8], 16)


def quotas(total: int, scenarios: list[str]) -> dict[str, int]:
    """``total`` shared evenly among the scenarios, the first ones taking the remainder."""
    k = len(scenarios)
    return {sc: total // k + (1 if i < total % k else 0) for i, sc in enumerate(scenarios)}


def sample_family(ctx, family) -> Sampled:
    s = ctx.cfg.sample
    family = as_sampled(family, s)
    scenarios = list(family.task_types or SCENARIOS)
    unknown = [sc for sc in scenarios if sc not in SCENARIOS]
    if unknown:
        raise ConfigError(
            [f"family {family.name}: task_types {unknown} are no scenarios; expected some of {SCENARIOS}"]
        )
    lo, hi = family.size_range((DEFAULT_SIZE, DEFAULT_SIZE))
    counts = dict(zip(SPLITS, family_counts(family, s), strict=False))
    want = {split: quotas(n, scenarios) for split, n in counts.items() if n > 0}
    got = {split: dict.fromkeys(q, 0) for split, q in want.items()}
    gen = family.generator or DEFAULT_GENERATOR
    rng = random.Random(f"{s.seed}/{family.seed_name}/scene")
    budget = max(1, sum(counts.values())) * s.max_draws_per_problem
    next_index = dict.fromkeys(SPLITS, 0)
    kept: list[Problem] = []
    queries: set[str] = set()
    drawn, dry = 0, 0

    def short():
        return [(split, sc) for split, q in want.items() for sc, n in q.items() if got[split][sc] < n]

    while short() and drawn < budget and dry < s.give_up_after:
        open_ = short()
        draws = []
        for k in range(s.batch):
            split, scenario = open_[k % len(open_)]  # in turn among the (split, scenario) pairs still short
            i = next_index[split]
            next_index[split] += 1
            draws.append(
                Draw(
                    family.name,
                    family.family_split,
                    gen,
                    _seed(s.seed, family.seed_name, split, i),
                    rng.randint(lo, hi),
                    scenario,
                    dict(family.vocabulary or {}),
                    split,
                )
            )
        items = [Item(ctx.key("scene sample", d.__dict__), d) for d in draws]
        drawn += len(items)
        for item, outcome in zip(items, ctx.map(draw_one, items, progress=f"sample {family.name}"), strict=False):
            d = item.payload
            if not outcome.records:  # its rejection is collected by the runner
                dry += 1
                continue
            p = outcome.records[0]
            if got[d.split][d.scenario] >= want[d.split][d.scenario]:
                ctx.reject(
                    Rejection(
                        Reason.BIN_FULL,
                        f"scenario {d.scenario} of {d.split} is full",
                        key=item.key,
                        family=family.name,
                        problem_id=p.id,
                    )
                )
                continue
            query = content_hash({k: v for k, v in p.data.items() if k not in ("seed", "layout_split")})
            if query in queries:
                ctx.reject(
                    Rejection(
                        Reason.DUPLICATE, "the same house and query", key=item.key, family=family.name, problem_id=p.id
                    )
                )
                dry += 1
                continue
            queries.add(query)
            got[d.split][d.scenario] += 1
            kept.append(p.replace(key=item.key))
            dry = 0
    unfilled = {split: [sc for sc, n in q.items() if got[split][sc] < n] for split, q in want.items()}
    summary = {
        "quotas": want,
        "filled": got,
        "unfilled_bins": {k: v for k, v in unfilled.items() if v},
        "draws": drawn,
        "sizes": [lo, hi],
        "task_types": scenarios,
        "generator": gen,
    }
    return Sampled(kept, summary)
