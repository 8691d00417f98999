"""sft on the tiny model: it learns, it resumes, its model reloads and generates."""

from __future__ import annotations

import json

import pytest
import torch
from safetensors.torch import load_file
from support.cot_data import FAST, ready_to_train
from support.pipeline_run import run_stage

from pipeline.errors import MissingUpstreamError
from pipeline.train.progress import ProgressBar


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """Full fine-tuning (the tiny preset's method) on 8 rows, 5 epochs: enough to overfit visibly."""
    out = tmp_path_factory.mktemp("sft")
    ready_to_train(out, "demo")
    manifest = run_stage(out, "stage=sft", "run=demo", *FAST, "train.epochs=5")
    return out / "demo" / "sft", manifest


def _checkpoints(stage) -> list[str]:
    """checkpoint-N folders, under the one key folder of the training that made them."""
    return sorted(p.name for key in (stage / "checkpoints").iterdir() for p in key.iterdir())


def test_loss_falls_and_weights_change(trained):
    stage, manifest = trained
    metrics = json.loads((stage / "metrics.json").read_text())
    assert metrics["steps"] == 10  # 8 rows / (batch 2 x accumulation 2) x 5 epochs
    assert metrics["train_loss_last"] < 0.8 * metrics["train_loss_first"]
    assert metrics["eval_loss"] is not None and metrics["tokens"] == 5 * metrics["tokens_per_epoch"] > 0
    assert metrics["tokens_per_second"] > 0 and metrics["init"] == "tiny"
    base = load_file(stage.parent / "base_model" / "model" / "model.safetensors")
    tuned = load_file(stage / "model" / "model.safetensors")
    assert base.keys() == tuned.keys()
    assert all(not torch.equal(base[k], tuned[k]) for k in base if k.endswith("proj.weight"))
    assert manifest["summary"]["counts"] == {"rows_trained": 8, "rows_eval": 2, "dropped_too_long": 0}
    assert manifest["counts"]["computed"] == 1 and manifest["counts"]["rejected"] == 0
    assert manifest["summary"]["train_loss_last"] == metrics["train_loss_last"]
    assert set(manifest["outputs"]) == {"model", "metrics", "loss_plot", "checkpoints"}  # no adapter: full
    assert manifest["upstream"].keys() == {"make_cot", "base_model"}
    assert (stage / "loss.png").stat().st_size > 1000
    assert _checkpoints(stage) and not (stage / "checkpoints" / "stamp.json").exists()


def test_saved_model_reloads_with_transformers_and_generates(trained):
    from transformers import AutoModelForCausalLM, AutoTokenizer

    from pipeline.llm.transformers_backend import check_model_dir

    stage, _ = trained
    check_model_dir(str(stage / "model"))
    tok = AutoTokenizer.from_pretrained(stage / "model")
    model = AutoModelForCausalLM.from_pretrained(stage / "model")
    chat = [{"role": "system", "content": "You are a planner."}, {"role": "user", "content": "Problem 1: plan."}]
    enc = tok.apply_chat_template(chat, add_generation_prompt=True, return_tensors="pt", return_dict=True)
    out = model.generate(**enc, max_new_tokens=8, do_sample=False, pad_token_id=tok.pad_token_id)
    assert out.shape[1] > enc["input_ids"].shape[1]
    assert isinstance(tok.decode(out[0, enc["input_ids"].shape[1] :]), str)


def test_rerun_of_a_finished_stage_does_not_train_again(trained):
    stage, manifest = trained
    before = (stage / "model" / "model.safetensors").stat().st_mtime_ns
    again = run_stage(stage.parents[1], "stage=sft", "run=demo", *FAST, "train.epochs=5")
    assert again["summary"] == manifest["summary"]
    assert again["counts"]["reused"] == 1 and again["counts"]["computed"] == 0  # the runner's cache, by key
    assert (stage / "model" / "model.safetensors").stat().st_mtime_ns == before


def test_lora_trains_an_adapter_and_merges_it(tmp_path):
    ready_to_train(tmp_path, "demo")
    m = run_stage(tmp_path, "stage=sft", "run=demo", *FAST, "train.method=lora", "train.learning_rate=5e-3")
    stage = tmp_path / "demo" / "sft"
    metrics = json.loads((stage / "metrics.json").read_text())
    assert metrics["method"] == "lora" and metrics["train_loss_last"] < metrics["train_loss_first"]
    assert (stage / "adapter" / "adapter_config.json").exists() and "adapter" in m["outputs"]
    base = load_file(tmp_path / "demo" / "base_model" / "model" / "model.safetensors")
    merged = load_file(stage / "model" / "model.safetensors")
    assert base.keys() == merged.keys()  # merged: a plain model, no lora_ weights left
    q = "model.layers.0.self_attn.q_proj.weight"
    assert not torch.equal(base[q], merged[q])


def test_interrupted_training_resumes_from_its_last_checkpoint(tmp_path, monkeypatch):
    ready_to_train(tmp_path, "demo")
    args = ("stage=sft", "run=demo", *FAST, "train.epochs=3", "train.save_steps=1")

    def crash_after_step_2(self, args, state, control, **kwargs):
        if state.global_step == 2:
            raise KeyboardInterrupt  # as if the user pressed Ctrl-C right after checkpoint-2 was written

    monkeypatch.setattr(ProgressBar, "on_save", crash_after_step_2)
    with pytest.raises(KeyboardInterrupt):
        run_stage(tmp_path, *args)
    stage = tmp_path / "demo" / "sft"
    assert not (stage / "manifest.json").exists() and "checkpoint-2" in _checkpoints(stage)
    monkeypatch.undo()
    run_stage(tmp_path, *args)
    metrics = json.loads((stage / "metrics.json").read_text())
    assert metrics["resumed_from_step"] == 2 and metrics["steps"] == 6
    assert [x["step"] for x in metrics["losses"]] == [1, 2, 3, 4, 5, 6]  # the history continues, not restarted
    assert metrics["session_tokens"] == round(metrics["tokens_per_epoch"] * (6 - 2) / 2)


def test_changed_config_starts_over_instead_of_resuming(tmp_path):
    ready_to_train(tmp_path, "demo")
    run_stage(tmp_path, "stage=sft", "run=demo", *FAST, "train.max_steps=1", "train.save_steps=1")
    first = {p.name for p in (tmp_path / "demo" / "sft" / "checkpoints").iterdir()}
    run_stage(tmp_path, "stage=sft", "run=demo", *FAST, "train.max_steps=2")
    metrics = json.loads((tmp_path / "demo" / "sft" / "metrics.json").read_text())
    assert metrics["resumed_from_step"] == 0 and metrics["steps"] == 2
    second = {p.name for p in (tmp_path / "demo" / "sft" / "checkpoints").iterdir()}
    assert len(first) == len(second) == 1 and first != second  # the other config's checkpoints are gone


def test_too_long_rows_are_counted_and_listed(tmp_path):
    ready_to_train(tmp_path, "demo", n_train=8, n_eval=0, long_every=4)
    manifest = run_stage(tmp_path, "stage=sft", "run=demo", *FAST, "train.max_steps=1")
    assert manifest["summary"]["counts"] == {"rows_trained": 6, "rows_eval": 0, "dropped_too_long": 2}
    assert manifest["counts"]["rejected_by_reason"] == {"too_long": 2}
    stage = tmp_path / "demo" / "sft"
    rejected = [json.loads(line) for line in (stage / "rejected.jsonl").read_text().splitlines()]
    assert [r["problem_id"] for r in rejected] == ["p003", "p007"] and rejected[0]["info"]["split"] == "train"
    metrics = json.loads((stage / "metrics.json").read_text())
    assert metrics["rows"]["dropped_too_long"] == {"train": 2, "eval": 0}
    assert metrics["eval_loss"] is None  # empty eval split: nothing to evaluate


def test_missing_dataset_names_make_cot(tmp_path):
    with pytest.raises(MissingUpstreamError, match="stage=make_cot run=demo"):
        run_stage(tmp_path, "stage=sft", "run=demo")


def test_several_processes_that_accelerate_cannot_see_are_refused(tmp_path, monkeypatch):
    """torchrun on CPU: each process would think it is alone and they would overwrite each other's files."""
    from pipeline.errors import ConfigError

    ready_to_train(tmp_path, "demo")
    monkeypatch.setenv("WORLD_SIZE", "2")  # what a launcher sets; accelerate here still sees one process
    with pytest.raises(ConfigError, match="2 processes were launched but accelerate sees 1"):
        run_stage(tmp_path, "stage=sft", "run=demo", *FAST, "train.max_steps=1")
