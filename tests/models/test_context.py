"""A model folder's context, read from config.json as vLLM derives it, and the budgets checked against it."""

from __future__ import annotations

import json

from pipeline.models.context import budget_problems, limit, model_context, prompt_problem


def _folder(tmp_path, **config):
    (tmp_path / "config.json").write_text(json.dumps(config))
    return tmp_path


def test_native_context(tmp_path):
    ctx = model_context(_folder(tmp_path, max_position_embeddings=262144))  # Qwen3-4B-Instruct-2507
    assert ctx.tokens == 262144 and ctx.how == "config.json max_position_embeddings=262144"


def test_yarn_extends_the_original_length(tmp_path):
    # Qwen3-8B with the YaRN block its model card gives: 32,768 x 4
    rope = {"rope_type": "yarn", "factor": 4.0, "original_max_position_embeddings": 32768}
    ctx = model_context(_folder(tmp_path, max_position_embeddings=40960, rope_scaling=rope))
    assert ctx.tokens == 131072 and "rope_scaling yarn x4 of 32768" in ctx.how


def test_linear_scaling_multiplies_and_llama3_does_not(tmp_path):
    assert (
        model_context(
            _folder(tmp_path, max_position_embeddings=4096, rope_scaling={"type": "linear", "factor": 2.0})
        ).tokens
        == 8192
    )
    assert (
        model_context(
            _folder(tmp_path, max_position_embeddings=131072, rope_scaling={"rope_type": "llama3", "factor": 8.0})
        ).tokens
        == 131072
    )


def test_no_folder_or_no_length_checks_nothing(tmp_path):
    assert model_context("Qwen/Qwen3-8B") is None and model_context(None) is None
    assert model_context(_folder(tmp_path, hidden_size=8)) is None
    assert budget_problems("Qwen/Qwen3-8B", "llm.model", 65536, "llm.sampling.max_new_tokens") == []


def test_the_papers_cot_budget_does_not_fit_qwen3_8b_without_yarn(tmp_path):
    folder = _folder(tmp_path, max_position_embeddings=40960)  # Qwen3-8B's config.json
    [problem] = budget_problems(folder, "llm.model", 65536, "llm.sampling.max_new_tokens")
    assert problem.startswith(
        f"llm.sampling.max_new_tokens=65536: leaves no room for a prompt in the context of "
        f"llm.model={folder} (40960 tokens"
    )
    assert budget_problems(folder, "eval row base", 16384, "eval.max_new_tokens") == []


def test_limit_is_the_engines_when_set_and_the_prompt_must_fit(tmp_path):
    folder = _folder(tmp_path, max_position_embeddings=1000)
    assert limit(folder) == 1000 and limit(folder, 600) == 600
    assert prompt_problem(400, 600, 1000, "m") is None
    assert "a prompt of 401 tokens and max_new_tokens=600 do not fit the 1000-token context of m" in prompt_problem(
        401, 600, 1000, "m"
    )
