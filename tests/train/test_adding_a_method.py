"""docs/adding-a-training-method.md, followed: a method registered here, its block, trained on the tiny model.

The method is SFT with the loss on the whole chat instead of the answer only: the
entry (below), its YAML block (an override here; conf/train/qwen3_4b.yaml for a real
one) and this test are all it takes. Its stage, its place in the chain, evaluate's
model row and the report's training table come from the registry.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace

import pytest
from support.cot_data import FAST, ready_to_train
from support.pipeline_run import config, run_stage

from pipeline.evaluation.rows import row_stages
from pipeline.stages import chain, registry
from pipeline.train import data
from pipeline.train.methods import BASE, Method, TrainerParts, methods
from pipeline.train.stage import register_method, unregister_method


def chat_trainer(p: TrainerParts):
    from trl import SFTConfig, SFTTrainer

    config = SFTConfig(
        **p.args,
        max_length=p.cfg.train.max_length,
        packing=False,
        completion_only_loss=p.block.completion_only_loss,  # the block arrives as its dataclass
    )
    return SFTTrainer(
        model=p.model,
        args=config,
        train_dataset=p.train,
        eval_dataset=p.eval,
        processing_class=p.tokenizer,
        peft_config=p.peft,
        callbacks=p.callbacks,
    )


@dataclass
class ChatBlock:
    """train.sft_chat: the method's own block (its keys and types; rules go in field metadata)."""

    completion_only_loss: bool


CHAT = Method(
    name="sft_chat",
    dataset="sft_dataset",
    prepare=data.to_prompt_completion,
    length=data.sft_length,
    make_trainer=chat_trainer,
    starts=(BASE, "sft"),
    block=ChatBlock,
    summary="supervised fine-tuning with the loss on the whole chat",
)
BLOCK = "+train.sft_chat.completion_only_loss=false"  # its YAML block, given on the command line here


@pytest.fixture
def chat_method():
    register_method(CHAT)
    yield CHAT
    unregister_method(CHAT.name)


def test_a_registered_method_is_a_stage_the_rows_and_the_report_know(chat_method, tmp_path):
    # after the other methods, and before evaluate and the report, which read its model and metrics
    assert list(methods())[-1] == "sft_chat" and chain()[-3:] == ["sft_chat", "evaluate", "report"]
    stage = registry()["sft_chat"]()
    assert stage.upstream(config(tmp_path, "train.init=sft")) == ("make_cot", "sft")
    assert "train.sft_chat" in registry()["sft"]().config_ignored(config(tmp_path))  # not sft's setting
    assert "sft_chat" in registry()["report"]().optional
    assert row_stages(config(tmp_path, "eval.models=[base,sft_chat,planner]")) == ("base_model", "sft_chat")


def test_the_method_trains_on_the_tiny_model(chat_method, tmp_path):
    ready_to_train(tmp_path, "demo")
    manifest = run_stage(tmp_path, "stage=sft_chat", "run=demo", *FAST, BLOCK, "train.init=base", "train.max_steps=2")
    metrics = json.loads((tmp_path / "demo" / "sft_chat" / "metrics.json").read_text())
    assert metrics["stage"] == "sft_chat" and metrics["init"] == "tiny" and metrics["steps"] == 2
    assert manifest["summary"]["counts"]["rows_trained"] == 8
    assert (tmp_path / "demo" / "sft_chat" / "model" / "model.safetensors").exists()


def test_its_block_is_checked_with_the_rest_of_the_config(chat_method, tmp_path):
    from pipeline.errors import ConfigError

    ready_to_train(tmp_path, "demo")
    with pytest.raises(ConfigError, match=r"train.sft_chat: missing from the preset"):
        run_stage(tmp_path, "stage=sft_chat", "run=demo", "train.init=base")
    with pytest.raises(ConfigError, match=r"train.sft_chat.completion_only_loss='yes': expected true or false"):
        run_stage(tmp_path, "stage=sft_chat", "run=demo", "train.init=base", "+train.sft_chat.completion_only_loss=yes")


def test_a_method_must_name_a_make_cot_dataset_and_earlier_starts():
    with pytest.raises(ValueError, match="dataset 'sft' is not one of sft_dataset, preference_dataset"):
        register_method(replace(CHAT, name="bad", dataset="sft"))
    with pytest.raises(ValueError, match="must name base or methods registered before it"):
        register_method(replace(CHAT, name="bad", starts=(BASE, "later")))
    with pytest.raises(ValueError, match="a stage of that name exists"):
        register_method(replace(CHAT, name="evaluate"))
    assert "bad" not in methods() and "bad" not in registry()
