"""The transformers backend end to end on a tiny random Llama built in a temporary folder."""

from __future__ import annotations

import json

import pytest
from llm_fakes import chat

from pipeline.llm import LLMError, SamplingParams, make_llm
from pipeline.models import build_tiny_model

TEXTS = [
    "(define (domain blocksworld) (:action pick-up :parameters (?x)))",
    "The goal is to have block a on block b. Plan: (unstack c a) (put-down c) (stack a b)",
    "You are a planner. Think step by step and give the plan between <FINAL> and </FINAL>.",
] * 4


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    return build_tiny_model(tmp_path_factory.mktemp("tiny") / "model", TEXTS, init_std=0.2)


@pytest.fixture(scope="module")
def llm(tiny):
    return make_llm({"backend": "transformers", "model": str(tiny), "device": "cpu", "batch_size": 2})


BATCH = [chat("Stack a on b.", system="You are a planner."), chat("Pick up the red block, please, now.")]


def test_tiny_model_folder_loads_with_auto_classes(tiny):
    from transformers import AutoModelForCausalLM, AutoTokenizer

    tok = AutoTokenizer.from_pretrained(tiny)
    model = AutoModelForCausalLM.from_pretrained(tiny)
    assert model.config.vocab_size == len(tok) and model.config.num_hidden_layers == 2
    text = tok.apply_chat_template(BATCH[0] + [{"role": "assistant", "content": "(stack a b)"}], tokenize=False)
    assert text == (
        "<s><|system|>\nYou are a planner.<|end|>\n<|user|>\nStack a on b.<|end|>\n<|assistant|>(stack a b)<|end|>\n"
    )
    assert tok.apply_chat_template(BATCH[1], tokenize=False, add_generation_prompt=True).endswith("<|assistant|>")
    assert tok.decode(tok("(stack a b)")["input_ids"]) == "(stack a b)"


def test_batch_of_two_greedy_is_deterministic(llm):
    params = SamplingParams(max_new_tokens=8)
    gens = llm.generate(BATCH, params)
    assert len(gens) == 2
    assert all(
        g.prompt_tokens > 0 and 0 < g.completion_tokens <= 8 and g.finish_reason in ("stop", "length") for g in gens
    )
    assert gens[0].prompt_tokens != gens[1].prompt_tokens  # counted without the left padding
    assert llm.generate(BATCH, params) == gens
    assert llm.generate(BATCH[1:], params)[0].text == gens[1].text  # padding does not change a greedy answer
    assert llm.usage.generated == 5 and llm.usage.completion_tokens > 0


def test_sampling_is_seeded(llm):
    hot = SamplingParams(temperature=1.0, max_new_tokens=8, seed=7)
    first = [g.text for g in llm.generate(BATCH, hot)]
    assert [g.text for g in llm.generate(BATCH, hot)] == first
    others = {
        tuple(g.text for g in llm.generate(BATCH, SamplingParams(temperature=1.0, max_new_tokens=8, seed=s)))
        for s in range(4)
    }
    assert len(others) > 1


def test_stop_strings_cut_the_answer(llm):
    [full] = llm.generate(BATCH[:1], SamplingParams(max_new_tokens=12))
    assert len(full.text) >= 4
    stop = full.text[2:4]
    [cut] = llm.generate(BATCH[:1], SamplingParams(max_new_tokens=12, stop=(stop,)))
    assert cut.text == full.text[: full.text.find(stop)] and cut.finish_reason == "stop"


def test_missing_folder_or_tokenizer_is_a_clear_error(tmp_path):
    with pytest.raises(LLMError, match="no such model folder"):
        make_llm({"backend": "transformers", "model": str(tmp_path / "absent")})
    (tmp_path / "config.json").write_text(json.dumps({"model_type": "llama"}))
    with pytest.raises(LLMError, match="has no tokenizer"):
        make_llm({"backend": "transformers", "model": str(tmp_path)})
