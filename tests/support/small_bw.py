"""Overrides for a run small enough to go sample_problems -> solve -> make_cot in seconds: bw_classic at 3
blocks (sample.families), a dozen problems, no planner call in solve, the compact format."""

from __future__ import annotations

# 3 blocks: optimal plans of 0-6 steps, one quota bin for them all (family.yaml's bins reach 20 steps).
LENGTH = "length: {max: 8, bins: [0, 8], closed: true, train_ratio: [1], eval_ratio: [1], labels: [0, 10]}"
SAMPLE = (
    "families=[bw_classic]",
    "+sample.counts.bw_classic={train: 8, eval: 4}",
    f"+sample.families.bw_classic={{sizes: {{min: 3, max: 3}}, {LENGTH}}}",
)
NO_PLANNER = ("solve.ff=false", "solve.variants=0")
COMPACT = ("cot.format=compact", "cot.paraphrase=none", "cot.plans=[optimal]")
