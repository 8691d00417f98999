"""conf/llm/*.yaml checked by the llm schema through make_llm, and sampling_params; the vllm backend without vllm."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest
from omegaconf import OmegaConf

from pipeline.errors import ConfigError, PipelineError
from pipeline.llm import LLM, LLMError, SamplingParams, make_llm, sampling_params
from pipeline.llm.config import CONF_DIR, resolve

REQUIRED = {
    "replay": {"replay_file": "r.jsonl"},
    "transformers": {"model": "/m"},
    "openai": {"model": "m"},
    "vllm": {"model": "/m"},
}


@pytest.mark.parametrize("backend", sorted(REQUIRED))
def test_every_yaml_resolves_once_its_required_keys_are_set(backend):
    cfg = OmegaConf.load(CONF_DIR / f"{backend}.yaml")
    assert cfg.backend == backend and cfg.cache_dir is None and cfg.record is None
    with pytest.raises(ConfigError, match="needs"):
        resolve(cfg)
    full = resolve(OmegaConf.merge(cfg, REQUIRED[backend]))
    assert full["sampling"] == {
        "temperature": 0.0,
        "top_p": 1.0,
        "max_new_tokens": 512,
        "seed": 0,
        "stop": [],
        "top_k": 0,
        "min_p": 0.0,
    }
    assert full["chat_template_kwargs"] == {}


def test_every_problem_is_listed_at_once():
    with pytest.raises(ConfigError) as err:
        make_llm(
            {
                "backend": "openai",
                "modle": "x",
                "timeout": 0,
                "concurrency": 0,
                "sampling": {"top_p": 2, "temprature": 1},
            }
        )
    text = str(err.value)
    for part in (
        "llm.modle: unknown key",
        "llm.timeout=0",
        "llm.concurrency=0",
        "llm.sampling.top_p=2",
        "llm.sampling.temprature: unknown",
        "llm.model=None",
    ):
        assert part in text
    assert isinstance(err.value, PipelineError)
    with pytest.raises(ConfigError, match="expected one of replay, transformers, openai, vllm"):
        make_llm({"backend": "gpt"})


def test_keys_of_another_backend_are_ignored(tmp_path):
    script = tmp_path / "s.jsonl"
    script.write_text(json.dumps({"answer": "a"}) + "\n")
    cfg = OmegaConf.merge(OmegaConf.load(CONF_DIR / "openai.yaml"), {"backend": "replay", "replay_file": str(script)})
    llm = make_llm(cfg)
    assert isinstance(llm, LLM) and llm.backend == "replay" and llm.model == "replay"
    assert "base_url" in cfg and "base_url" not in resolve(cfg)  # the resolved config has the backend's keys only


def test_problems_are_listed_before_any_llm_is_built():
    from pipeline.llm.config import problems

    assert problems({"backend": "openai"}) == ["llm.model=None: needs the served model's name"]
    assert problems(OmegaConf.create({"run": "x", "llm": {"backend": "openai", "model": "m"}})) == []


def test_sampling_params_from_each_shape():
    llm_cfg = OmegaConf.create(
        {"backend": "openai", "model": "m", "sampling": {"temperature": 0.7, "stop": ["</FINAL>"], "seed": 3}}
    )
    want = SamplingParams(temperature=0.7, top_p=1.0, max_new_tokens=512, seed=3, stop=("</FINAL>",))
    assert sampling_params(llm_cfg) == want
    assert sampling_params(OmegaConf.create({"llm": llm_cfg, "run": "x"})) == want  # the whole run config
    assert sampling_params({"max_new_tokens": 64}) == SamplingParams(max_new_tokens=64)
    with pytest.raises(ConfigError, match="max_new_tokens"):
        sampling_params({"max_new_tokens": 0})


def test_run_config_with_llm_group(tmp_path):
    script = tmp_path / "s.jsonl"
    script.write_text(json.dumps({"answer": "a"}) + "\n")
    cfg = OmegaConf.create({"run": "x", "llm": {"backend": "replay", "replay_file": str(script)}})
    assert make_llm(cfg).generate([[{"role": "user", "content": "q"}]], sampling_params(cfg))[0].text == "a"


def test_bad_chat_is_a_clear_error(tmp_path):
    script = tmp_path / "s.jsonl"
    script.write_text(json.dumps({"answer": "a"}) + "\n")
    llm = make_llm({"backend": "replay", "replay_file": str(script)})
    with pytest.raises(LLMError, match=r"batch\[0\]\[0\]"):
        llm.generate([[{"role": "robot", "content": "x"}]], SamplingParams())
    assert llm.generate([], SamplingParams()) == []


@pytest.mark.skipif(importlib.util.find_spec("vllm") is not None, reason="vllm is installed here")
def test_vllm_without_the_extra_is_a_clear_error():
    with pytest.raises(LLMError, match="install the vllm extra on a GPU machine"):
        make_llm({"backend": "vllm", "model": str(Path("/nonexistent/model"))})


def test_without_the_conf_folder_the_callers_config_is_taken_whole(tmp_path, monkeypatch):
    from pipeline.llm import config

    monkeypatch.setattr(config, "CONF_DIR", tmp_path)
    script = tmp_path / "s.jsonl"
    script.write_text(json.dumps({"answer": "a"}) + "\n")
    sampling = {"temperature": 0.0, "top_p": 1.0, "max_new_tokens": 5, "seed": 0, "stop": [], "top_k": 0, "min_p": 0.0}
    cfg = {
        "backend": "replay",
        "model": None,
        "replay_file": str(script),
        "record": None,
        "cache_dir": None,
        "chat_template_kwargs": {},
        "sampling": sampling,
    }
    assert make_llm(cfg).model == "replay"
    with pytest.raises(ConfigError, match="llm.sampling.seed: missing"):
        resolve({**cfg, "sampling": {k: v for k, v in sampling.items() if k != "seed"}})
