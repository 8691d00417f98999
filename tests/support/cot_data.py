"""A stand-in for the make_cot stage's output, so the training tests do not depend on that stage.

``write_make_cot(tmp_path, "demo")`` writes ``<tmp>/<run>/make_cot/`` exactly as
the training stages read it: ``sft/`` and ``preference/`` DatasetDicts (splits
``train`` and ``eval``) and a ``manifest.json`` written last. The records are
short blocksworld-like problems with a chain of thought ending in
``<FINAL>...</FINAL>``: small enough for a tiny model to overfit in a few steps.
"""

from __future__ import annotations

import json
import random
from pathlib import Path

SYSTEM = "You are a planner. Think step by step, then give the plan inside <FINAL></FINAL>."
BLOCKS = ["a", "b", "c", "d", "e"]


def _problem(rng: random.Random, i: int) -> tuple[str, list[str], list[str]]:
    """A user prompt, the good plan and a broken one (an action whose precondition fails)."""
    x, y = rng.sample(BLOCKS, 2)
    user = f"Problem {i}: block {x} is on block {y}. Goal: block {y} is on block {x}. Give a plan."
    plan = [f"(unstack {x} {y})", f"(put-down {x})", f"(pick-up {y})", f"(stack {y} {x})"]
    broken = [f"(pick-up {y})", f"(stack {y} {x})"]
    return user, plan, broken


def _answer(plan: list[str]) -> str:
    steps = " ".join(f"Step {n}: {a} is applicable, apply it." for n, a in enumerate(plan, 1))
    return f"{steps} The goal holds. <FINAL>{' '.join(plan)}</FINAL>"


def records(n: int, seed: int = 0, long_every: int = 0) -> tuple[list[dict], list[dict]]:
    """``n`` SFT rows and ``n`` preference rows; with ``long_every`` k, every k-th answer is padded very long."""
    rng = random.Random(seed)
    sft, pref = [], []
    for i in range(n):
        user, plan, broken = _problem(rng, i)
        answer = _answer(plan)
        if long_every and i % long_every == long_every - 1:
            answer = "Let me think. " * 400 + answer
        prompt = [{"role": "system", "content": SYSTEM}, {"role": "user", "content": user}]
        meta = {"problem_id": f"p{i:03d}", "family": "blocksworld"}
        sft.append(
            {"messages": prompt + [{"role": "assistant", "content": answer}], **meta,
             "style": "template", "plan_kind": "optimal", "length_bin": "0-5"}
        )  # fmt: skip
        pref.append(
            {"prompt": prompt, "chosen": [{"role": "assistant", "content": answer}],
             "rejected": [{"role": "assistant", "content": _answer(broken)}], **meta, "rejected_kind": "invalid"}
        )  # fmt: skip
    return sft, pref


def write_make_cot(out: Path, run: str, n_train: int = 8, n_eval: int = 2, long_every: int = 0) -> Path:
    """Write ``<out>/<run>/make_cot/`` (datasets, then the manifest); returns that folder."""
    import datasets

    stage = Path(out) / run / "make_cot"
    stage.mkdir(parents=True, exist_ok=True)
    sft, pref = records(n_train + n_eval, long_every=long_every)
    for name, rows in (("sft", sft), ("preference", pref)):
        # from_list on an empty split would lose the features: build both splits from one typed dataset.
        full = datasets.Dataset.from_list(rows)
        dd = datasets.DatasetDict(
            {"train": full.select(list(range(n_train))), "eval": full.select(list(range(n_train, n_train + n_eval)))}
        )
        # One shard per split: datasets 5.2 saves an empty split as 0 shards and then cannot load it back.
        dd.save_to_disk(str(stage / name), num_shards={split: 1 for split in dd})
    manifest = {"stage": "make_cot", "run": run, "status": "complete", "counts": {"sft": n_train + n_eval}}
    (stage / "manifest.json").write_text(json.dumps(manifest))
    return stage


# Overrides that keep the tests' training short: sequences of a few hundred tokens, two epochs.
FAST = ("train.max_length=256", "train.epochs=2", "train.logging_steps=1")
