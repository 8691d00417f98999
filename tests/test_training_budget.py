"""The training print before stage=all: effective batch, full fine-tuning memory by preset, GPU-hours unknown."""

from __future__ import annotations

import json

from support.pipeline_run import config

from pipeline.stages import chain
from pipeline.training_budget import lines, parameters

# Qwen3-4B's shape (its config.json): the model card says 4.0B parameters.
QWEN3_4B = {
    "hidden_size": 2560,
    "num_hidden_layers": 36,
    "intermediate_size": 9728,
    "vocab_size": 151936,
    "num_attention_heads": 32,
    "num_key_value_heads": 8,
    "head_dim": 128,
    "tie_word_embeddings": True,
}


def model(tmp_path, shape=QWEN3_4B):
    folder = tmp_path / "model"
    folder.mkdir(exist_ok=True)
    (folder / "config.json").write_text(json.dumps(shape))
    return folder


def printed(tmp_path, *overrides) -> str:
    cfg = config(tmp_path, *overrides)
    return "\n".join(lines(cfg, chain(cfg)))


def test_qwen3_4b_counts_about_four_billion(tmp_path):
    assert parameters(None) is None and parameters(str(tmp_path)) is None  # no config.json: unknown
    assert abs(parameters(str(model(tmp_path))) - 4.02e9) < 0.01e9
    untied = parameters(str(model(tmp_path, {**QWEN3_4B, "tie_word_embeddings": False})))
    assert untied - parameters(str(model(tmp_path))) == 151936 * 2560  # an output matrix of its own


def test_one_gpu_offload_preset_prints_batch_4_and_what_lives_in_host_memory(tmp_path):
    text = printed(tmp_path, "experiment=paper_1gpu", f"model.path={model(tmp_path)}")
    assert "under conf/accelerate/deepspeed_zero3_offload_1gpu.yml" in text
    assert "2 per device x 2 accumulation x 1 process(es) = 4 rows" in text
    assert "4.02B parameters: weights 7.5, gradients 7.5, Adam states 45.0 = 59.9 GiB" in text
    assert "in host memory: weights, gradients, Adam states" in text
    assert "GPU-hours: unknown" in text and "5,805 rows x 5 epochs x train.max_length 73728" in text


def test_paper_prints_its_eight_gpu_zero3_preset_sharding_the_state(tmp_path):
    text = printed(tmp_path, "experiment=paper", f"model.path={model(tmp_path)}")  # the preset it names itself
    assert "under conf/accelerate/deepspeed_zero3.yml" in text
    assert "2 per device x 2 accumulation x 8 process(es) = 32 rows" in text
    assert "weights 0.9, gradients 0.9, Adam states 5.6 = 7.5 GiB a process (ZeRO-3 over 8); all on the GPU" in text
    assert "5,805 rows x 5 epochs" in text  # the same data as paper_1gpu


def test_an_adapter_or_no_training_stage_prints_no_full_fine_tuning_estimate(tmp_path):
    text = printed(tmp_path, "experiment=paper", f"model.path={tmp_path}", "train=qwen3_4b_lora")
    assert "train.method=lora trains an adapter" in text
    assert printed(tmp_path, "stages=[sample_problems]") == ""  # no training stage, no print
