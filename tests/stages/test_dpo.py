"""dpo: a few steps from the sft output (P2E-SFT-DPO) and from the base model (P2E-DPO)."""

from __future__ import annotations

import json

import pytest
from support.cot_data import FAST, ready_to_train, write_make_cot
from support.pipeline_run import run_stage

from pipeline.errors import MissingUpstreamError


def test_dpo_from_sft_trains_and_saves_a_loadable_model(after_sft):
    from transformers import AutoModelForCausalLM, AutoTokenizer

    manifest = run_stage(after_sft, "stage=dpo", "run=demo", *FAST)
    stage = after_sft / "demo" / "dpo"
    metrics = json.loads((stage / "metrics.json").read_text())
    assert metrics["init"] == "sft" and metrics["base_model"] == str(after_sft / "demo" / "sft" / "model")
    assert manifest["summary"]["init_manifest"] == manifest["upstream"]["sft"]  # the sft model it continued
    assert manifest["upstream"].keys() == {"make_cot", "sft"}
    assert metrics["steps"] == 4 and metrics["train_loss_last"] < metrics["train_loss_first"]
    assert abs(metrics["train_loss_first"] - 0.6931) < 0.01  # DPO starts at log 2: policy == reference
    assert manifest["summary"]["counts"]["rows_trained"] == 8
    assert (stage / "loss.png").exists()
    AutoTokenizer.from_pretrained(stage / "model")
    AutoModelForCausalLM.from_pretrained(stage / "model")


def test_dpo_from_the_base_model_needs_no_sft(tmp_path):
    ready_to_train(tmp_path, "demo")
    m = run_stage(tmp_path, "stage=dpo", "run=demo", *FAST, "train.init=base", "train.max_steps=2")
    metrics = json.loads((tmp_path / "demo" / "dpo" / "metrics.json").read_text())
    assert metrics["init"] == "tiny" and metrics["steps"] == 2
    assert metrics["base_model"] == str(tmp_path / "demo" / "base_model" / "model")
    assert m["upstream"].keys() == {"make_cot", "base_model"} and not (tmp_path / "demo" / "sft").exists()


def test_dpo_from_sft_without_sft_names_the_stage_to_run(tmp_path):
    write_make_cot(tmp_path, "demo")
    with pytest.raises(MissingUpstreamError, match=r"stage=sft run=demo"):
        run_stage(tmp_path, "stage=dpo", "run=demo", "train.init=sft")


def test_dpo_without_make_cot_names_make_cot(tmp_path):
    with pytest.raises(MissingUpstreamError, match=r"stage=make_cot run=demo"):
        run_stage(tmp_path, "stage=dpo", "run=demo", "train.init=base")
