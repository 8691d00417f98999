"""A training stage's metrics.json counts its rows and the rows it dropped per plan-length bin; its model card."""

from __future__ import annotations

import importlib.util
import json

import pytest
from support.cot_data import FAST, ready_to_train
from support.pipeline_run import run_stage

from pipeline.io import file_hash


def test_metrics_count_rows_and_drops_per_bin_and_the_model_card_says_what_was_trained(tmp_path, caplog):
    ready_to_train(tmp_path, "demo", n_train=8, n_eval=2, long_every=4)  # rows 3 and 7 (train) are long
    with caplog.at_level("WARNING", logger="pipeline.train"):
        manifest = run_stage(tmp_path, "stage=sft", "run=demo", *FAST, "train.max_steps=1", "train.learning_rate=0.004")
    metrics = json.loads((tmp_path / "demo" / "sft" / "metrics.json").read_text())
    assert metrics["rows_per_bin"] == {"train": {"0-5": 8}, "eval": {"0-5": 2}}
    assert metrics["dropped_over_max_length"] == {"train": {"0-5": 2}, "eval": {"0-5": 0}}
    assert manifest["summary"]["dropped_over_max_length"] == {"train": {"0-5": 2}}  # only the splits that lost rows
    assert any("dropped per plan-length bin: 0-5: 2 of 8" in r.getMessage() for r in caplog.records)
    _model_card_says_what_was_trained(tmp_path, metrics)  # the same training: one run of the stage for both


def _model_card_says_what_was_trained(tmp_path, metrics: dict) -> None:
    from huggingface_hub import ModelCard

    card = ModelCard.load(tmp_path / "demo" / "sft" / "model" / "README.md")
    data = card.data
    assert data.library_name == "transformers" and {"sft", "full", "trl"} <= set(data.tags)
    assert data.base_model is None  # the tiny model is a local folder, not a Hub id
    own = data.to_dict()["plan2evolve"]
    assert own["data"]["config"] == "sft" and own["run"] == "demo" and own["init"] == "tiny"
    assert own["data"]["manifest"] == file_hash(tmp_path / "demo" / "make_cot" / "manifest.json")
    assert own["hyperparameters"]["learning_rate"] == 0.004 and "dpo" not in own["hyperparameters"]
    [result] = data.eval_results
    assert result.metric_type == "loss" and result.metric_value == metrics["eval_loss"] is not None
    assert "| `learning_rate` | `0.004` |" in card.text


@pytest.mark.slow  # a base_model and an sft run (~20 s)
@pytest.mark.skipif(importlib.util.find_spec("tensorboard") is None, reason="tensorboard is not installed")
def test_report_to_tensorboard_writes_event_files_in_the_stage_folder(tmp_path):
    ready_to_train(tmp_path, "demo", n_train=4, n_eval=0)
    run_stage(tmp_path, "stage=sft", "run=demo", *FAST, "train.max_steps=2", "train.report_to=tensorboard")
    events = list((tmp_path / "demo" / "sft" / "checkpoints").rglob("events.out.tfevents.*"))
    assert events and all(e.stat().st_size > 0 for e in events)
