"""eval.decoding=model: the base and trained rows answer with their model card's sampling, not greedily."""

from __future__ import annotations

from types import SimpleNamespace

from support.pipeline_run import config

from pipeline.config import typed_config
from pipeline.evaluation.rows import Row
from pipeline.stages.evaluate import Evaluate

BASE = Row("base", "stage", "base_model", "f")
FOLDER = Row("/models/x", "path", "/models/x", "g")


def params(tmp_path, row, baseline, *overrides):
    composed = config(tmp_path, *overrides)  # a stage context's two views: typed (ctx.cfg) and composed
    return Evaluate()._params(SimpleNamespace(cfg=typed_config(composed), config=composed), row, baseline)


def test_greedy_by_default_and_the_card_with_decoding_model(tmp_path):
    assert params(tmp_path, BASE, "plain", "model=qwen3_4b_instruct_2507")["temperature"] == 0.0
    assert "cuts" not in params(tmp_path, BASE, "plain", "model=qwen3_4b_instruct_2507")
    card = params(tmp_path, BASE, "plain", "model=qwen3_4b_instruct_2507", "eval.decoding=model")
    assert card["temperature"] == 0.7 and card["cuts"] == {"top_p": 0.8, "top_k": 20, "min_p": 0.0}
    voted = params(tmp_path, BASE, "majority", "model=qwen3_8b", "eval.decoding=model")
    assert voted["temperature"] == 0.6 and voted["cuts"]["top_p"] == 0.95 and voted["k"] == 5


def test_rows_without_a_card_keep_the_default(tmp_path):
    # No preset (conf/model/default.yaml: greedy), or a folder row: nothing recommended, nothing changed.
    assert params(tmp_path, BASE, "plain", "eval.decoding=model")["temperature"] == 0.0
    folder = params(tmp_path, FOLDER, "pass_k", "model=qwen3_8b", "eval.decoding=model")
    assert folder["temperature"] == 0.7 and "cuts" not in folder  # eval.sample_temperature
