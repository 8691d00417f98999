"""The model presets compose to the paper's models, their thinking switch and their model cards' sampling."""

from __future__ import annotations

from hydra import compose, initialize_config_dir
from support.paths import REPO

from pipeline.config import check_schema


def _compose(*overrides):
    with initialize_config_dir(str(REPO / "conf"), version_base="1.3"):
        return compose("config", overrides=list(overrides))


def test_default_model_is_talked_to_plainly():
    m = _compose().model
    assert m.path is None and m.chat_template_kwargs == {} and m.sampling.temperature == 0.0


def test_the_papers_4b_is_the_instruct_2507_model_without_a_thinking_switch():
    cfg = _compose("model=qwen3_4b_instruct_2507", "model.path=/models/q4")
    assert cfg.model.name == "Qwen/Qwen3-4B-Instruct-2507" and cfg.model.path == "/models/q4"
    assert cfg.model.chat_template_kwargs == {}  # non-thinking only
    assert dict(cfg.model.sampling) == {"temperature": 0.7, "top_p": 0.8, "top_k": 20, "min_p": 0.0}
    assert check_schema(cfg) == []


def test_qwen3_8b_thinks_by_default_and_the_other_reading_switches_it_off():
    think = _compose("model=qwen3_8b").model
    assert think.name == "Qwen/Qwen3-8B" and think.chat_template_kwargs == {"enable_thinking": True}
    assert dict(think.sampling) == {"temperature": 0.6, "top_p": 0.95, "top_k": 20, "min_p": 0.0}
    off = _compose("model=qwen3_8b_no_thinking").model
    assert off.name == "Qwen/Qwen3-8B" and off.chat_template_kwargs == {"enable_thinking": False}
    assert dict(off.sampling) == {"temperature": 0.7, "top_p": 0.8, "top_k": 20, "min_p": 0.0}


def test_the_llm_can_take_the_models_settings_by_interpolation():
    cfg = _compose(
        "model=qwen3_8b",
        "llm=vllm",
        "llm.model=${model.path}",
        "model.path=/m",
        "llm.chat_template_kwargs=${model.chat_template_kwargs}",
        "llm.sampling.top_k=${model.sampling.top_k}",
    )
    assert cfg.llm.model == "/m" and cfg.llm.chat_template_kwargs == {"enable_thinking": True}
    assert cfg.llm.sampling.top_k == 20
