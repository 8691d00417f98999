"""A stand-in for the make_cot stage's output, so the training tests do not depend on that stage.

``write_make_cot(tmp_path, "demo")`` writes ``<tmp>/<run>/make_cot/`` as the
stage does: its ``sft`` and ``preference`` datasets through make_cot's own
writer (:func:`pipeline.cot.datasets.save_datasets`, splits ``train`` and
``eval``) with the dataset card's header, and a ``manifest.json`` written last. The records are short
blocksworld-like problems with a chain of thought ending in
``<FINAL>...</FINAL>``: small enough for a tiny model to overfit in a few steps.
``ready_to_train`` adds the base_model stage (the tiny model), which every
training from ``base`` reads.
"""

from __future__ import annotations

import json
import random
from pathlib import Path

from pipeline.records import CotRecord, PreferencePair

SYSTEM = "You are a planner. Think step by step, then give the plan inside <FINAL></FINAL>."
BLOCKS = ["a", "b", "c", "d", "e"]

# Overrides that keep the tests' training short: sequences of a few hundred tokens, two epochs.
FAST = ("train.max_length=256", "train.epochs=2", "train.logging_steps=1")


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


def records(n: int, seed: int = 0, long_every: int = 0, n_train: int | None = None):
    """``n`` SFT rows and ``n`` preference pairs (the first ``n_train`` in the train split, the rest eval);
    with ``long_every`` k, every k-th answer is padded very long."""
    rng = random.Random(seed)
    sft, pref = [], []
    for i in range(n):
        user, plan, broken = _problem(rng, i)
        answer = _answer(plan)
        if long_every and i % long_every == long_every - 1:
            answer = "Let me think. " * 400 + answer
        prompt = [{"role": "system", "content": SYSTEM}, {"role": "user", "content": user}]
        meta = {
            "problem_id": f"p{i:03d}",
            "family": "blocksworld",
            "length_bin": "0-5",
            "style": "template",
            "split": "train" if n_train is None or i < n_train else "eval",
        }
        sft.append(
            CotRecord(
                **meta,
                plan_kind="optimal",
                reference_length=4,
                plan=plan,
                length=4,
                verified=True,
                messages=prompt + [{"role": "assistant", "content": answer}],
            )
        )
        pref.append(
            PreferencePair(
                **meta,
                rejected_kind="corrupt",
                prompt=prompt,
                chosen=[{"role": "assistant", "content": answer}],
                rejected=[{"role": "assistant", "content": _answer(broken)}],
            )
        )
    return sft, pref


def dataset(rows: list, name: str):
    """One split as make_cot saves it (``name``: sft | preference), with the real column types."""
    import datasets

    from pipeline.cot.datasets import features

    feats = features(name)
    return datasets.Dataset.from_dict({k: [r.to_json()[k] for r in rows] for k in feats}, features=feats)


def write_make_cot(out: Path, run: str, n_train: int = 8, n_eval: int = 2, long_every: int = 0) -> Path:
    """Write ``<out>/<run>/make_cot/`` (datasets, then the manifest); returns that folder."""
    from pipeline.cot.card import header
    from pipeline.cot.datasets import save_datasets

    stage = Path(out) / run / "make_cot"
    stage.mkdir(parents=True, exist_ok=True)
    sft, pref = records(n_train + n_eval, long_every=long_every, n_train=n_train)
    (stage / "README.md").write_text(header(save_datasets(stage, sft, pref), run), encoding="utf-8")
    manifest = {"stage": "make_cot", "run": run, "status": "complete", "counts": {"sft": n_train + n_eval}}
    (stage / "manifest.json").write_text(json.dumps(manifest))
    return stage


def ready_to_train(out: Path, run: str, *overrides: str, **make_cot) -> dict:
    """make_cot's stand-in, then the base_model stage (the tiny model, built from those texts); its manifest."""
    from support.pipeline_run import run_stage

    write_make_cot(out, run, **make_cot)
    return run_stage(out, "stage=base_model", f"run={run}", *FAST, *overrides)
