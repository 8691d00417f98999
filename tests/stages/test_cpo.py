"""cpo (TRL's Contrastive Preference Optimization): a few steps from the sft output and from the base."""

from __future__ import annotations

import json

import pytest
from support.cot_data import FAST, ready_to_train, write_make_cot
from support.pipeline_run import run_stage

from pipeline.errors import MissingUpstreamError


def test_cpo_from_sft_trains_and_the_model_generates(after_sft):
    from transformers import AutoModelForCausalLM, AutoTokenizer

    manifest = run_stage(after_sft, "stage=cpo", "run=demo", *FAST)
    stage = after_sft / "demo" / "cpo"
    metrics = json.loads((stage / "metrics.json").read_text())
    assert metrics["init"] == "sft" and metrics["steps"] == 4
    assert metrics["train_loss_last"] < metrics["train_loss_first"]
    assert metrics["tokens_per_second"] > 0  # counted from our row lengths (transformers cannot see CPO batches)
    assert manifest["summary"]["counts"] == {"rows_trained": 8, "rows_eval": 2, "dropped_too_long": 0}
    tok = AutoTokenizer.from_pretrained(stage / "model")
    model = AutoModelForCausalLM.from_pretrained(stage / "model")
    enc = tok.apply_chat_template(
        [{"role": "user", "content": "Problem 3: plan."}],
        add_generation_prompt=True,
        return_tensors="pt",
        return_dict=True,
    )
    assert model.generate(**enc, max_new_tokens=4, do_sample=False).shape[1] > enc["input_ids"].shape[1]


def test_cpo_with_lora_from_base_and_long_rows_dropped(tmp_path):
    ready_to_train(tmp_path, "demo", long_every=3)
    manifest = run_stage(
        tmp_path, "stage=cpo", "run=demo", *FAST, "train.init=base", "train.method=lora", "train.max_steps=2"
    )
    assert manifest["summary"]["counts"]["dropped_too_long"] == 3  # rows 2 and 5 (train) and row 8 (eval)
    assert manifest["counts"]["rejected_by_reason"] == {"too_long": 3}
    assert (tmp_path / "demo" / "cpo" / "adapter" / "adapter_config.json").exists()


def test_cpo_from_sft_without_sft_names_the_stage_to_run(tmp_path):
    write_make_cot(tmp_path, "demo")
    with pytest.raises(MissingUpstreamError, match=r"needs the output of stage 'sft'"):
        run_stage(tmp_path, "stage=cpo", "run=demo")
