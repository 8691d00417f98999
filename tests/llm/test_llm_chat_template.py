"""Chat template arguments (Qwen3's enable_thinking) and the top_k/min_p cuts reach the model and the request keys."""

from __future__ import annotations

import pytest
from llm_fakes import CountingBackend, chat

from pipeline.errors import ConfigError
from pipeline.llm import CachedLLM, SamplingParams, make_llm, request, request_key
from pipeline.models import build_tiny_model
from pipeline.models.tiny import CHAT_TEMPLATE

TEXTS = ["You are a planner. Stack a on b. Plan: (pick-up a) (stack a b) <think> </think>"] * 8
THINK_SWITCH = (
    "{% if add_generation_prompt and enable_thinking is defined and not enable_thinking %}<think> </think>{% endif %}"
)


@pytest.fixture(scope="module")
def thinking_model(tmp_path_factory):
    """The tiny model with a template that, like Qwen3's, writes an empty think block when enable_thinking=False."""
    from transformers import AutoTokenizer

    folder = build_tiny_model(tmp_path_factory.mktemp("tiny") / "model", TEXTS, layers=1, max_positions=256)
    tok = AutoTokenizer.from_pretrained(folder)
    tok.chat_template = CHAT_TEMPLATE + THINK_SWITCH
    tok.save_pretrained(folder)
    return folder


def test_neutral_cuts_leave_the_request_as_it_was():
    # replay files and caches written before top_k/min_p existed keep their keys
    req = request("m", chat("hi"), SamplingParams(), 3)
    assert req == {
        "model": "m",
        "messages": chat("hi"),
        "sampling": {"temperature": 0.0, "top_p": 1.0, "max_new_tokens": 512, "seed": 3, "stop": []},
    }
    cut = request("m", chat("hi"), SamplingParams(top_k=20, min_p=0.05), 3)
    assert cut["sampling"]["top_k"] == 20 and cut["sampling"]["min_p"] == 0.05
    assert request_key(cut) != request_key(req)


def test_chat_template_kwargs_are_part_of_the_request():
    plain = request("m", chat("hi"), SamplingParams(), 0)
    off = request("m", chat("hi"), SamplingParams(), 0, {"enable_thinking": False})
    assert off["chat_template_kwargs"] == {"enable_thinking": False} and "chat_template_kwargs" not in plain
    assert request_key(off) != request_key(plain)


def test_cache_keeps_thinking_and_non_thinking_answers_apart(tmp_path):
    on, off = CountingBackend(), CountingBackend()
    off.chat_template_kwargs = {"enable_thinking": False}
    CachedLLM(on, tmp_path).generate([chat("x")], SamplingParams())
    CachedLLM(off, tmp_path).generate([chat("x")], SamplingParams())
    assert len(off.calls) == 1  # not answered from the other mode's cache entry
    assert CachedLLM(off, tmp_path).chat_template_kwargs == {"enable_thinking": False}


def test_transformers_backend_renders_the_prompt_with_the_kwargs(thinking_model):
    base = {
        "backend": "transformers",
        "model": str(thinking_model),
        "device": "cpu",
        "batch_size": 1,
        "sampling": {"max_new_tokens": 8},
    }
    params = SamplingParams(max_new_tokens=2)
    plain = make_llm(base).generate([chat("Stack a on b.")], params)[0]
    off_llm = make_llm({**base, "chat_template_kwargs": {"enable_thinking": False}})
    off = off_llm.generate([chat("Stack a on b.")], params)[0]
    assert off_llm.chat_template_kwargs == {"enable_thinking": False}
    assert off.prompt_tokens > plain.prompt_tokens  # the empty think block is in the prompt


def test_transformers_backend_samples_with_top_k_and_min_p(thinking_model):
    llm = make_llm(
        {
            "backend": "transformers",
            "model": str(thinking_model),
            "device": "cpu",
            "batch_size": 1,
            "sampling": {"max_new_tokens": 8},
        }
    )
    # top_k=1 is greedy whatever the temperature: two seeds give the same answer
    a, b = (
        llm.generate([chat("Stack a on b.")], SamplingParams(temperature=1.0, top_k=1, max_new_tokens=6, seed=s))[0]
        for s in (1, 2)
    )
    assert a.text == b.text


def test_a_budget_over_the_models_context_is_refused_before_loading(thinking_model):
    with pytest.raises(ConfigError) as err:
        make_llm({"backend": "transformers", "model": str(thinking_model), "sampling": {"max_new_tokens": 256}})
    [problem] = err.value.problems
    assert problem.startswith(
        "llm.sampling.max_new_tokens=256: leaves no room for a prompt in the context of "
        f"llm.model={thinking_model} (256 tokens: config.json max_position_embeddings=256)"
    )


def test_vllm_max_model_len_must_fit_the_model_and_hold_the_budget(thinking_model):
    from pipeline.llm.config import problems

    found = problems(
        {"backend": "vllm", "model": str(thinking_model), "max_model_len": 512, "sampling": {"max_new_tokens": 600}}
    )
    assert any(p.startswith("llm.max_model_len=512: longer than the context of llm.model=") for p in found)
    assert any(
        p.startswith("llm.sampling.max_new_tokens=600: leaves no room for a prompt in llm.max_model_len=512")
        for p in found
    )


def test_a_prompt_that_does_not_fit_with_its_budget_is_warned_about(thinking_model, caplog):
    llm = make_llm(
        {"backend": "transformers", "model": str(thinking_model), "device": "cpu", "sampling": {"max_new_tokens": 250}}
    )
    with caplog.at_level("WARNING", logger="pipeline.llm"):
        llm.generate([chat("Stack a on b. " * 4)], SamplingParams(max_new_tokens=250))
        llm.generate([chat("Stack a on b. " * 4)], SamplingParams(max_new_tokens=250))
    [warning] = [r.getMessage() for r in caplog.records if r.name == "pipeline.llm"]  # once, not per batch
    assert "max_new_tokens=250 do not fit the 256-token context of llm.model=" in warning
