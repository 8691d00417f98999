"""eval: which model rows plan the held-out problems, and how they generate (conf/eval/default.yaml)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from pipeline.schema.benchmark import Labels
from pipeline.schema.fields import choices, rule
from pipeline.schema.llm import DEVICE, DType
from pipeline.schema.planner import PlannerMode

Baseline = choices("Baseline", ("plain", "prompt_cot", "majority", "pass_k"))
Decoding = choices("Decoding", ("greedy", "model"))
Backend = choices("EvalBackend", ("transformers", "vllm"))
# How an answer's plan is read: lenient (today's reader) | strict (an unterminated <FINAL> is no answer).
Extract = choices("Extract", ("lenient", "strict"))
# Eq. 10's sets: target (the target's predicates, statics left out) | paper (full states, statics included).
Progress = choices("Progress", ("target", "paper"))


@dataclass
class Variant:
    """One more row: ``row`` (an entry of eval.models) evaluated again with some of its kind's settings changed."""

    row: str = field(metadata=rule(min_len=1))
    settings: dict[str, Any]  # a partial kind group, merged onto the run's: {grid: {subgoals: model}}


@dataclass
class Eval:
    # Row names (sft, base, planner, ...) or model folders: evaluate resolves them.
    models: list[str] = field(metadata=rule(min_len=1))
    baselines: list[Baseline]
    variants: dict[str, Variant]  # label -> a model row evaluated with other kind settings (same trained model)
    k: int = field(metadata=rule(min=1))
    sample_temperature: float = field(metadata=rule(min=0))
    prompt_cot_instruction: str = field(metadata=rule(min_len=1))
    max_new_tokens: int = field(metadata=rule(min=1))
    backend: Backend
    # Speed only: stored answers are keyed by row, problem and generation settings, not by these.
    device: str = field(metadata=rule(**DEVICE, speed=True))
    dtype: DType
    batch_size: int = field(metadata=rule(min=1, speed=True))
    chunk: int = field(metadata=rule(min=1, speed=True))
    planner_mode: PlannerMode
    limit: int | None = field(metadata=rule(min=1))
    seed: int
    # A benchmark folder (stage=benchmark's, or one with its problems.jsonl and pddl/, or a plain folder of PDDL):
    # evaluate on its problems instead of sample_problems' evaluation split; null: the run's own.
    benchmark: str | None = field(
        metadata=rule(min_len=1, expect="a benchmark folder (problems.jsonl and pddl/, or a domain and problems)")
    )
    # How a plain PDDL folder given as eval.benchmark is labelled (benchmark.labels unless set apart).
    labels: Labels
    extract: Extract
    progress: Progress
    decoding: Decoding
