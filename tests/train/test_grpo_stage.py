"""The grpo stage on the tiny model: a few GRPO steps with the validator's reward change the weights."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pytest
from support.compact_run import write_compact_run
from support.cot_data import FAST, ready_to_train, records
from support.pipeline_run import run_stage

from pipeline.families import DOMAINS_DIR


def write_sample_problems(out: Path, run: str, n: int) -> None:
    """sample_problems' stand-in for support.cot_data's rows: problem p<i> is "x on y, goal y on x"."""
    stage = out / run / "sample_problems"
    (stage / "pddl" / "domains").mkdir(parents=True)
    (stage / "pddl" / "problems").mkdir()
    shutil.copy(DOMAINS_DIR / "blocksworld" / "domain.pddl", stage / "pddl" / "domains" / "blocksworld.pddl")
    shutil.copy(DOMAINS_DIR / "blocksworld" / "problems" / "p01.pddl", stage / "pddl" / "problems" / "p01.pddl")
    lines = []
    for row in records(n)[0]:
        x, y = re.search(r"block (\w) is on block (\w)", row.messages[1]["content"]).groups()
        lines.append(
            {
                "id": row.problem_id,
                "family": "blocksworld",
                "family_split": "seen",
                "split": row.split,
                "task_kind": "pddl",
                "task_type": "",
                "size": 2,
                "reference_length": 4,
                "optimal_length": 4,
                "optimal": True,
                "length_bin": "0-5",
                "labeler": "optimal",
                "reference_plan": row.plan,
                "key": row.problem_id,
                "domain_file": "domains/blocksworld.pddl",
                "problem_file": "problems/p01.pddl",
                "objects": {x: "object", y: "object"},
                "init": [f"(on {x} {y})", f"(on-table {y})", f"(clear {x})", "(arm-empty)"],
                "goal": [f"(on {y} {x})"],
                "target": [f"(on {y} {x})", f"(on-table {x})", f"(clear {y})", "(arm-empty)"],
            }
        )
    (stage / "problems.jsonl").write_text("".join(json.dumps(r) + "\n" for r in lines))
    (stage / "manifest.json").write_text(json.dumps({"stage": "sample_problems", "run": run, "status": "complete"}))


@pytest.fixture
def trained(tmp_path):
    ready_to_train(tmp_path, "demo", n_train=4, n_eval=2)
    write_sample_problems(tmp_path, "demo", 6)
    return tmp_path


GRPO = (
    "stage=grpo",
    "run=demo",
    *FAST,
    "train.init=base",
    "train.max_steps=2",
    "train.eval=false",
    "train.grpo.per_device_batch_size=2",
    "train.gradient_accumulation_steps=1",
    "train.grpo.num_generations=2",
    "train.grpo.max_completion_length=12",
    "train.grpo.learning_rate=0.05",
)


def _weights(folder: Path) -> dict:
    from safetensors.torch import load_file

    return {k: v for f in sorted(folder.glob("*.safetensors")) for k, v in load_file(f).items()}


def test_grpo_steps_on_the_tiny_model_change_the_weights_and_report_the_reward(trained):
    # A random-init model gives no <FINAL> block: its answers differ only in their cost (cut at the budget or
    # not); the Lagrangian makes the cost weight large, so the group's rewards differ and GRPO has a gradient.
    manifest = run_stage(trained, *GRPO, "train.grpo.lagrangian.enabled=true", "train.grpo.cost.weight=5")
    assert manifest["status"] == "complete"
    stage = trained / "demo" / "grpo"
    metrics = json.loads((stage / "metrics.json").read_text())
    assert metrics["steps"] == 2 and metrics["init"] == "tiny"
    assert metrics["reward_first"] is not None and metrics["reward_last"] is not None
    assert metrics["success_first"] == 0.0 and metrics["cost_first"] >= 1.0  # unparsable: cost 1 (+0.5 if cut)
    assert metrics["validator"]["answers_scored"] >= 4 and metrics["validator"]["answers_per_second"] > 0
    lag = metrics["lagrangian"]
    assert lag["enabled"] and len(lag["trace"]) >= 2
    # no answer of a random model is a plan: every one is unparsable, so the weight can only rise (cost > d)
    assert all(b["weight"] > a["weight"] for a, b in zip(lag["trace"], lag["trace"][1:], strict=False))
    before = _weights(trained / "demo" / "base_model" / "model")
    after = _weights(stage / "model")
    assert any(not before[k].equal(after[k]) for k in before)


def test_grpo_on_compact_prompts_takes_its_own_steps_and_learning_rate_and_changes_the_weights(tmp_path):
    write_compact_run(tmp_path, "demo")
    run_stage(tmp_path, "stage=base_model", "run=demo", *FAST)
    # train.grpo.max_steps and train.grpo.learning_rate, not train.max_steps: grpo's own schedule
    manifest = run_stage(
        tmp_path,
        "stage=grpo",
        "run=demo",
        *FAST,
        "train.init=base",
        "train.eval=false",
        "train.grpo.per_device_batch_size=2",
        "train.grpo.num_generations=2",
        "train.grpo.max_completion_length=12",
        "train.grpo.max_steps=2",
        "train.grpo.learning_rate=0.05",
        "train.grpo.lagrangian.enabled=true",
        "train.grpo.cost.weight=5",
    )
    assert manifest["status"] == "complete"
    stage = tmp_path / "demo" / "grpo"
    metrics = json.loads((stage / "metrics.json").read_text())
    assert metrics["steps"] == 2 and metrics["rows"]["train"] == 8  # every compact train prompt fits
    assert metrics["validator"]["answers_scored"] >= 4 and metrics["cost_first"] >= 1.0
    before = _weights(tmp_path / "demo" / "base_model" / "model")
    after = _weights(stage / "model")
    assert any(not before[k].equal(after[k]) for k in before)
