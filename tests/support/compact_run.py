"""A run's sample_problems and make_cot outputs in the compact format (cot.format=compact, cot.style=plan), for
small bw_classic problems: what grpo and evaluate read, without running the stages before them (the grpo stage's
tests and benchmarks/gpu_check.py)."""

from __future__ import annotations

import json
from pathlib import Path


def write_compact_run(out: Path, run: str, n_eval: int = 1) -> None:
    """make_cot's compact rows (cot.format=compact, cot.style=plan) and sample_problems' records and files for
    bw_classic problems of 3-5 blocks (the last ``n_eval`` in the eval split): what the learning quickstart's
    grpo reads."""
    from pipeline.cot.card import header
    from pipeline.cot.compact import compact_chat, plan_answer
    from pipeline.cot.datasets import save_datasets
    from pipeline.problems import problem_task
    from pipeline.records import CotRecord
    from support.bw_problems import bw_classic_problems

    stage = out / run / "sample_problems"
    problems = bw_classic_problems(stage / "pddl")
    rows = []
    for i, p in enumerate(problems):
        split = "eval" if i >= len(problems) - n_eval else "train"
        problems[i] = p = type(p)(**{**p.to_json(), "split": split})
        chat = compact_chat(problem_task(p, stage / "pddl").strips)
        rows.append(
            CotRecord(
                problem_id=p.id,
                family=p.family,
                split=split,
                length_bin=p.length_bin,
                style="plan",
                plan_kind="optimal",
                reference_length=p.reference_length,
                plan=list(p.reference_plan),
                length=len(p.reference_plan),
                verified=True,
                messages=chat + [{"role": "assistant", "content": plan_answer(list(p.reference_plan))}],
            )
        )
    (stage / "problems.jsonl").write_text("".join(json.dumps(p.to_json()) + "\n" for p in problems))
    (stage / "manifest.json").write_text(json.dumps({"stage": "sample_problems", "run": run, "status": "complete"}))
    cot = out / run / "make_cot"
    cot.mkdir(parents=True)
    (cot / "README.md").write_text(header(save_datasets(cot, rows, []), run), encoding="utf-8")
    (cot / "manifest.json").write_text(json.dumps({"stage": "make_cot", "run": run, "status": "complete"}))
