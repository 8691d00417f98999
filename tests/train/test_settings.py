"""Config checks of the training stages: every problem reported before anything loads."""

from __future__ import annotations

import pytest
from support.cot_data import write_make_cot
from support.paths import REPO
from support.pipeline_run import config, run_stage

from pipeline.errors import ConfigError
from pipeline.train.methods import methods
from pipeline.train.settings import check, training_arguments


def _problems(tmp_path, *overrides) -> list[str]:
    with pytest.raises(ConfigError) as err:
        run_stage(tmp_path, "run=demo", *overrides)
    return err.value.problems


def test_qlora_is_refused_without_a_gpu(tmp_path):
    write_make_cot(tmp_path, "demo")
    problems = _problems(tmp_path, "stage=sft", "train.method=qlora")
    assert any("qlora" in p and "CUDA GPU" in p for p in problems)


def test_missing_model_folder_is_reported_before_anything_loads(tmp_path):
    write_make_cot(tmp_path, "demo")
    problems = _problems(tmp_path, "stage=sft", f"model.path={tmp_path / 'nope'}")
    assert problems == [
        (
            f"model.path={tmp_path / 'nope'}: no such folder (expected a local model folder "
            "with config.json and a tokenizer)"
        )
    ]
    assert not (tmp_path / "demo" / "sft").exists()  # the stage never started


def test_model_folder_without_tokenizer_is_reported(tmp_path):
    write_make_cot(tmp_path, "demo")
    folder = tmp_path / "weights_only"
    folder.mkdir()
    (folder / "config.json").write_text("{}")
    problems = _problems(tmp_path, "stage=dpo", "train.init=base", f"model.path={folder}")
    assert len(problems) == 1 and "has no tokenizer" in problems[0]


def test_qwen_preset_needs_a_model_path_and_every_problem_is_listed(tmp_path):
    write_make_cot(tmp_path, "demo")
    # the schema's problems first, all of them (the stage's own checks assume well-typed values)
    problems = _problems(tmp_path, "stage=cpo", "train=qwen3_4b", "train.epochs=0", "train.method=adapter")
    assert any(p.startswith("train.epochs=0") for p in problems)
    assert any(p.startswith("train.method='adapter'") for p in problems)
    # then the stage's own: the base model, and the method's block
    problems = _problems(tmp_path, "stage=cpo", "train=qwen3_4b", "train.init=base", "train.cpo.beta=-1")
    text = "\n".join(problems)
    assert "model.path: required" in text and "Qwen/Qwen3-4B" in text and "train.cpo.beta=-1" in text


def test_tiny_model_must_be_long_enough_for_max_length(tmp_path):
    problems = _problems(tmp_path, "stage=sft", "train.max_length=4096")
    assert problems == [
        ("train.max_length=4096: longer than the tiny model's train.tiny.max_positions=2048; raise that too")
    ]
    longer = config(tmp_path, "stage=sft", "train.max_length=4096", "train.tiny.max_positions=4096")
    assert check(longer, methods()["sft"]) == []


def test_init_must_be_one_of_the_methods_starts(tmp_path):
    problems = _problems(tmp_path, "stage=dpo", "train.init=scratch")
    assert any(p.startswith("train.init='scratch'") and "base_model" in p for p in problems)
    # sft has one start (base): train.init is not its setting, neither checked nor hashed
    assert check(config(tmp_path, "stage=sft", "train.init=scratch"), methods()["sft"]) == []


def test_a_methods_block_must_have_its_keys(tmp_path):
    cfg = config(tmp_path, "stage=cpo", "~train.cpo.cpo_alpha", "train.cpo.beta=0")
    assert check(cfg, methods()["cpo"]) == [
        "train.cpo.beta=0: expected a number > 0",
        "train.cpo.cpo_alpha: missing from the preset (conf/train/)",
    ]
    cfg = config(tmp_path, "stage=cpo", "train.cpo.loss_type=squared")
    assert [p.split(":")[0] for p in check(cfg, methods()["cpo"])] == ["train.cpo.loss_type='squared'"]
    assert check(config(tmp_path, "~train.dpo"), methods()["dpo"]) == [
        "train.dpo: missing from the preset (conf/train/)"
    ]


def test_paper_presets_map_onto_the_paper_settings(tmp_path):
    for preset in ("qwen3_4b", "qwen3_8b"):
        cfg = config(tmp_path, f"train={preset}")
        args = training_arguments(cfg, tmp_path / "ck")
        assert (args["learning_rate"], args["num_train_epochs"]) == (1e-5, 5)
        assert (args["per_device_train_batch_size"], args["gradient_accumulation_steps"]) == (2, 2)
        assert args["optim"] == "adamw_torch" and args["weight_decay"] == 0.0  # Adam
        assert cfg.train.method == "full" and cfg.train.tiny is None  # the paper fine-tunes fully
    assert config(tmp_path, "train=qwen3_4b").train.suggested_model == "Qwen/Qwen3-4B-Instruct-2507"
    assert config(tmp_path, "train=qwen3_4b").train.accelerate_config is None
    eight = config(tmp_path, "train=qwen3_8b").train
    assert eight.suggested_model == "Qwen/Qwen3-8B"
    assert eight.accelerate_config == "conf/accelerate/deepspeed_zero3.yml"
    assert (REPO / eight.accelerate_config).is_file()


def test_paper_presets_keep_the_papers_long_rows_within_the_models_context(tmp_path):
    # LLM CoTs run to 65,536 new tokens (B.3.2) after a prompt: the 4B (262,144 native) keeps them all;
    # the 8B stops at its native 32,768 (131,072 only with YaRN in the model folder's config.json).
    assert config(tmp_path, "train=qwen3_4b").train.max_length >= 65_536 + 4_096
    assert config(tmp_path, "train=qwen3_4b").train.max_length <= 262_144
    assert config(tmp_path, "train=qwen3_8b").train.max_length == 32_768


def test_lora_preset_has_its_own_learning_rate(tmp_path):
    cfg = config(tmp_path, "train=qwen3_4b_lora")
    assert cfg.train.method == "lora" and cfg.train.learning_rate == 1e-4
    assert training_arguments(cfg, tmp_path / "ck")["learning_rate"] == 1e-4
    assert cfg.train.epochs == 5 and cfg.train.max_length == config(tmp_path, "train=qwen3_4b").train.max_length
    args = training_arguments(config(tmp_path), tmp_path / "ck")
    assert args["use_cpu"] and not args["bf16"] and not args["fp16"]  # this machine has no GPU


def test_teacher_student_experiment_composes_teacher_and_student(tmp_path):
    cfg = config(tmp_path, "experiment=teacher_student", "llm.model=teacher", f"model.path={tmp_path}")
    assert cfg.llm.backend == "openai" and cfg.llm.model == "teacher"  # the teacher writes domains and CoT
    assert cfg.cot.style == "llm"
    assert cfg.train.learning_rate == 1e-5 and cfg.model.path == str(tmp_path)  # the student
    problems = _problems(tmp_path, "stage=sft", "experiment=teacher_student", "llm.model=teacher")
    assert any(p.startswith("model.path: required") for p in problems)


def test_max_length_over_the_models_context_is_refused(tmp_path):
    import json

    model = tmp_path / "qwen3_8b_like"
    model.mkdir()
    (model / "config.json").write_text(json.dumps({"max_position_embeddings": 40960}))  # Qwen3-8B, no YaRN
    (model / "tokenizer.json").write_text("{}")
    cfg = config(tmp_path, "train=qwen3_4b", f"model.path={model}")  # its 73,728 is for the 4B's 262,144
    found = [p for p in check(cfg, methods()["sft"]) if p.startswith("train.max_length")]
    assert found == [
        (
            f"train.max_length=73728: longer than the context of model.path={model} (40960 tokens: "
            "config.json max_position_embeddings=40960); lower train.max_length, or extend the model's "
            "context (rope_scaling yarn in its config.json, as the model card describes)"
        )
    ]
    assert not [
        p
        for p in check(config(tmp_path, "train=qwen3_8b", f"model.path={model}"), methods()["sft"])
        if p.startswith("train.max_length")
    ]


def test_report_to_names_an_installed_integration_and_maps_onto_training_arguments(tmp_path):
    import importlib.util

    assert training_arguments(config(tmp_path, "stage=sft"), tmp_path)["report_to"] == []  # none by default
    problems = check(config(tmp_path, "stage=sft", "train.report_to=[tensorboard,nosuch]"), methods()["sft"])
    assert "train.report_to: 'nosuch' is not one of none, " in problems[-1] and "wandb" in problems[-1]
    if importlib.util.find_spec("tensorboard") is None:
        assert problems[0] == (
            "train.report_to=tensorboard: needs the tensorboard package (pip install tensorboard); or set none"
        )
    else:
        assert len(problems) == 1
    args = training_arguments(config(tmp_path, "stage=sft", "train.report_to=tensorboard"), tmp_path)
    assert args["report_to"] == ["tensorboard"]
    assert _problems(tmp_path, "stage=sft", "train.report_to=7") == [
        "train.report_to=7: expected none, an integration's name (tensorboard, wandb, ...) or a list of them"
    ]


def test_grpo_use_vllm_without_vllm_is_a_config_error_naming_the_key(tmp_path):
    import importlib.util

    cfg = config(tmp_path, "stage=grpo", "train.grpo.use_vllm=true")
    problems = check(cfg, methods()["grpo"])
    if importlib.util.find_spec("vllm") is None:
        assert len(problems) == 1 and problems[0].startswith("train.grpo.use_vllm=true: vLLM is not installed")
    else:
        assert problems == []
    assert check(config(tmp_path, "stage=grpo"), methods()["grpo"]) == []
