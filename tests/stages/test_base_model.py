"""base_model: the tiny model built from make_cot's texts, or model.path recorded without a copy."""

from __future__ import annotations

import json

import pytest
from safetensors.torch import load_file
from support.cot_data import FAST, ready_to_train, write_make_cot
from support.pipeline_run import run_stage

from pipeline.errors import ConfigError, MissingUpstreamError, PipelineError


def test_tiny_model_is_built_from_make_cots_texts_and_is_the_same_for_the_same_texts(tmp_path):
    from transformers import AutoModelForCausalLM, AutoTokenizer

    manifest = ready_to_train(tmp_path / "a", "demo")
    folder = tmp_path / "a" / "demo" / "base_model"
    source = json.loads((folder / "source.json").read_text())
    assert source["kind"] == "tiny" and source["model_path"] is None and len(source["fingerprint"]) == 16
    assert manifest["summary"]["source"] == source and manifest["upstream"].keys() == {"make_cot"}
    tok = AutoTokenizer.from_pretrained(folder / "model")
    assert "<FINAL>" in tok.decode(tok("<FINAL>")["input_ids"])  # learnt from the texts: no unknown pieces
    AutoModelForCausalLM.from_pretrained(folder / "model")
    assert not [p for p in folder.iterdir() if p.name.startswith(".")]  # built beside, then renamed
    ready_to_train(tmp_path / "b", "demo")
    weights = [load_file(tmp_path / r / "demo" / "base_model" / "model" / "model.safetensors") for r in "ab"]
    assert weights[0].keys() == weights[1].keys() and all((weights[0][k] == weights[1][k]).all() for k in weights[0])


def test_model_path_is_recorded_without_a_copy_and_needs_no_make_cot(tmp_path):
    ready_to_train(tmp_path, "tiny")  # any real model folder will do: the tiny one
    given = tmp_path / "tiny" / "base_model" / "model"
    manifest = run_stage(tmp_path, "stage=base_model", "run=demo", f"model.path={given}", "train=qwen3_4b")
    folder = tmp_path / "demo" / "base_model"
    assert sorted(p.name for p in folder.iterdir()) == ["manifest.json", "rejected.jsonl", "source.json"]
    source = json.loads((folder / "source.json").read_text())
    assert source["kind"] == "path" and source["path"] == str(given) and source["model_path"] == str(given)
    assert manifest["upstream"] == {} and not manifest["config"].get("train")  # no train key shapes this model


def test_a_bad_model_path_is_refused_before_anything_runs(tmp_path):
    with pytest.raises(ConfigError) as err:
        run_stage(tmp_path, "stage=base_model", "run=demo", f"model.path={tmp_path / 'nope'}")
    assert err.value.problems == [
        (
            f"model.path={tmp_path / 'nope'}: no such folder (expected a local model folder "
            "with config.json and a tokenizer)"
        )
    ]
    assert not (tmp_path / "demo" / "base_model").exists()


def test_the_tiny_model_needs_make_cot(tmp_path):
    with pytest.raises(MissingUpstreamError, match=r"stage=make_cot run=demo"):
        run_stage(tmp_path, "stage=base_model", "run=demo")


def test_training_from_base_needs_the_base_model_stage(tmp_path):
    write_make_cot(tmp_path, "demo")
    with pytest.raises(MissingUpstreamError, match=r"stage=base_model run=demo"):
        run_stage(tmp_path, "stage=sft", "run=demo", *FAST)


def test_training_refuses_a_base_model_made_for_another_model_path(tmp_path):
    ready_to_train(tmp_path, "demo")
    other = tmp_path / "demo" / "base_model" / "model"  # a valid folder, but not what base_model recorded
    with pytest.raises(PipelineError, match=r"holds the tiny model .* rerun `python -m pipeline stage=base_model"):
        run_stage(tmp_path, "stage=sft", "run=demo", *FAST, f"model.path={other}")


def test_train_tiny_pieces_reaches_the_tokenizer_base_model_builds(tmp_path):
    from transformers import AutoTokenizer

    def pieces_of(run: str, *overrides: str) -> list[str]:
        ready_to_train(tmp_path, run, *overrides)
        tok = AutoTokenizer.from_pretrained(tmp_path / run / "base_model" / "model")
        return [tok.decode([i]) for i in tok(" (unstack a b)", add_special_tokens=False)["input_ids"]]

    atoms = pieces_of("atoms", "train.tiny.pieces=atoms")
    # one piece, learnt from the stand-in's plans; gpt2's pieces cannot hold it (" (" and the name stand apart)
    assert atoms[0] == " (unstack" and "".join(atoms) == " (unstack a b)"
