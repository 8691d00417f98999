"""Evaluation rows: the budget must fit each row's model, and base/trained rows talk to the model as model.* says."""

from __future__ import annotations

import json
from types import SimpleNamespace

import pytest
from omegaconf import OmegaConf

from pipeline.errors import ConfigError
from pipeline.evaluation.rows import Row, model_llm_config, resolve_rows, row_sampling


def _ctx(cfg):
    """A stage context's two views of one config (tests build it plain: attribute reads work on both)."""
    return SimpleNamespace(cfg=cfg, config=cfg)


def _folder(tmp_path, context: int):
    folder = tmp_path / "small"
    folder.mkdir()
    (folder / "config.json").write_text(json.dumps({"max_position_embeddings": context}))
    (folder / "tokenizer.json").write_text("{}")
    return folder


def _cfg(models, budget, **model):
    return OmegaConf.create(
        {
            "eval": {
                "models": models,
                "max_new_tokens": budget,
                "backend": "transformers",
                "dtype": "auto",
                "device": "cpu",
                "batch_size": 1,
                "planner_mode": "lama",
            },
            "planner": {"timeout": 10},
            "llm": {"backend": "replay"},
            "model": {"path": None, "chat_template_kwargs": {}, **model},
        }
    )


def test_an_evaluation_budget_over_a_rows_context_is_refused_naming_the_keys(tmp_path):
    folder = _folder(tmp_path, 8192)
    with pytest.raises(ConfigError) as err:
        resolve_rows(_ctx(_cfg([str(folder)], 16384)))
    [problem] = err.value.problems
    assert problem.startswith(
        f"eval.max_new_tokens=16384: leaves no room for a prompt in the context of "
        f"eval.models row 'small': model={folder} (8192 tokens"
    )
    assert [r.name for r in resolve_rows(_ctx(_cfg([str(folder)], 4096)))] == ["small"]


def test_the_tiny_models_rows_are_not_checked(tmp_path):
    from pipeline.evaluation.rows import context_problems

    folder = _folder(tmp_path, 2048)
    tiny = Row("sft", "stage", str(folder), "h")
    assert context_problems(tiny, _cfg(["sft"], 16384)) == []  # model.path null: the tiny model
    assert context_problems(tiny, _cfg(["sft"], 16384, path="/models/q"))[0].startswith("eval.max_new_tokens=16384")


def test_planner_and_server_rows_are_not_checked():
    assert [r.name for r in resolve_rows(_ctx(_cfg(["planner"], 10**9)))] == ["planner"]


def test_trained_rows_get_the_base_models_chat_template_kwargs_and_sampling():
    cfg = _cfg(
        ["sft"],
        16384,
        chat_template_kwargs={"enable_thinking": False},
        sampling={"temperature": 0.7, "top_p": 0.8, "top_k": 20, "min_p": 0.0},
    )
    sft = Row("sft", "stage", "/runs/sft/model", "h")
    out = model_llm_config(sft, cfg)
    assert out["chat_template_kwargs"] == {"enable_thinking": False}
    assert row_sampling(sft, cfg) == {"temperature": 0.7, "top_p": 0.8, "top_k": 20, "min_p": 0.0}
    other = Row("gemma", "path", "/models/gemma", "h")  # another model: talked to plainly
    assert "chat_template_kwargs" not in model_llm_config(other, cfg) and row_sampling(other, cfg) is None


def test_template_kwargs_change_a_rows_fingerprint(tmp_path):
    from pipeline.evaluation.rows import _folder_row

    folder = _folder(tmp_path, 4096)
    plain = _folder_row("base", "path", folder, "x")
    off = _folder_row("base", "path", folder, "x", {"enable_thinking": False})
    assert plain.fingerprint != off.fingerprint
    assert plain.fingerprint == _folder_row("base", "path", folder, "x", {}).fingerprint  # stored answers keep keys


def test_a_model_rows_llm_config_carries_the_evaluation_budget_to_the_context_check(tmp_path):
    from pipeline.llm.config import problems, resolve

    folder = _folder(tmp_path, 512)  # the learning quickstart's tiny model: 512 positions, answers of 96 tokens
    sft = Row("sft", "stage", str(folder), "h")
    out = model_llm_config(sft, _cfg(["sft"], 96))
    assert out["sampling"] == {"max_new_tokens": 96} and out["model"] == str(folder)
    assert problems(out) == [] and resolve(out)["sampling"]["max_new_tokens"] == 96  # as make_llm resolves it
    # without it the llm group's default budget (512 new tokens) leaves no room for a prompt: the old failure
    without = {k: v for k, v in out.items() if k != "sampling"}
    assert problems(without) and problems(without)[0].startswith("llm.sampling.max_new_tokens=512")
    # a budget the model cannot hold is still refused, under the number given
    [said] = problems(model_llm_config(sft, _cfg(["sft"], 600)))
    assert said.startswith("llm.sampling.max_new_tokens=600")


def test_a_name_that_is_no_row_and_no_folder_lists_the_rows(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # "nosuchrow" is no folder here
    with pytest.raises(ConfigError) as err:
        resolve_rows(_ctx(_cfg(["nosuchrow"], 64)))
    [problem] = err.value.problems
    assert problem.startswith("eval.models: 'nosuchrow' is neither a row (") and "planner, random, llm" in problem
    assert "llm.model" not in problem  # issue 30: the old message named llm.model, which the user never set


def _model_folder(root, *parts):
    folder = root.joinpath(*parts)
    folder.mkdir(parents=True)
    (folder / "config.json").write_text(json.dumps({"max_position_embeddings": 4096}))
    (folder / "tokenizer.json").write_text("{}")
    return folder


def test_two_runs_model_folders_are_told_apart_by_run_and_stage(tmp_path):
    a, b = _model_folder(tmp_path, "run_a", "sft", "model"), _model_folder(tmp_path, "run_b", "sft", "model")
    rows = resolve_rows(_ctx(_cfg([str(a), str(b), str(_folder(tmp_path, 4096))], 64)))
    assert [r.name for r in rows] == ["run_a/sft", "run_b/sft", "small"]  # another folder keeps its last part
    assert [r.source for r in rows[:2]] == [str(a), str(b)]


def test_a_folder_row_takes_the_name_given_and_a_path_with_an_equals_sign_stays_a_folder(tmp_path):
    a, odd = _model_folder(tmp_path, "x", "sft", "model"), _model_folder(tmp_path, "lr=0.1", "ckpt")
    rows = resolve_rows(_ctx(_cfg([f"mine={a}", str(odd), "planner"], 64)))
    assert [(r.name, r.source) for r in rows] == [("mine", str(a)), ("ckpt", str(odd)), ("planner", "lama")]
    same = _model_folder(tmp_path, "y", "sft", "model")
    with pytest.raises(ConfigError, match="two rows are both named 'small'; name them"):
        resolve_rows(_ctx(_cfg([f"small={a}", str(_folder(tmp_path, 4096))], 64)))  # a name meets a folder's
    assert [r.name for r in resolve_rows(_ctx(_cfg([f"a={a}", f"b={same}"], 64)))] == ["a", "b"]


def test_bad_names_are_one_line_each_naming_the_key():
    from pipeline.evaluation.rows import spec_problems

    assert spec_problems(["planner", "a=/r/x/sft/model", "/runs/lr=0.1/model"]) == []
    said = spec_problems(["=/r/x", "a=", "b=/r/x", "b=/r/y", "base=/r/z", "c=planner"])
    assert said[0] == "eval.models: '=/r/x': the name before '=' is empty (name=folder, e.g. a=/runs/x/sft/model)"
    assert said[1].startswith("eval.models: 'a=': no model folder after '='")
    assert said[2].startswith("eval.models: 'base=/r/z': 'base' is a row of its own (")
    assert said[3] == "eval.models: 'c=planner': only a model folder takes a name; the planner row is named 'planner'"
    assert said[4] == "eval.models: two rows are both named 'b'"
    assert len(said) == 5 and all("\n" not in s for s in said)
