"""The training-method registry is the one list of the stages that train: the chain, evaluate and report read it."""

from __future__ import annotations

import shutil

import pytest
from support.pipeline_run import config

from pipeline.evaluation.rows import row_stages
from pipeline.stages import chain, registry
from pipeline.train.methods import methods
from pipeline.train.stage import TrainingStage


def test_each_method_is_a_stage_after_base_model_in_registry_order():
    assert list(methods()) == ["sft", "dpo", "cpo", "grpo"]
    names = chain()
    assert names[names.index("make_cot") :] == [
        "make_cot",
        "base_model",
        "sft",
        "dpo",
        "cpo",
        "grpo",
        "evaluate",
        "report",
    ]
    for name, method in methods().items():
        stage = registry()[name]
        assert issubclass(stage, TrainingStage) and stage.method is method
        assert [o.name for o in stage.outputs][:2] == ["model", "metrics"]


def test_where_a_method_starts_decides_its_upstream_and_what_it_hashes(tmp_path):
    cfg = config(tmp_path)  # the tiny preset: train.init=sft
    sft, dpo = registry()["sft"](), registry()["dpo"]()
    assert sft.upstream(cfg) == ("make_cot", "base_model")  # sft has one start, whatever train.init says
    assert dpo.upstream(cfg) == ("make_cot", "sft")
    assert dpo.upstream(config(tmp_path, "train.init=base")) == ("make_cot", "base_model")
    assert set(sft.config_ignored(cfg)) == {
        "train.dpo",
        "train.cpo",
        "train.grpo",
        "train.init",
        "train.tiny",
        "train.suggested_model",
    }
    assert "train.init" not in dpo.config_ignored(cfg) and "train.dpo" not in dpo.config_ignored(cfg)


def test_evaluation_rows_and_the_report_read_the_registry(tmp_path):
    assert row_stages(config(tmp_path, "eval.models=[base,sft,planner,cpo,llm]")) == ("base_model", "sft", "cpo")
    assert row_stages(config(tmp_path, "eval.models=[planner]")) == ()
    assert registry()["report"]().optional == (
        "gen_domains",
        "sample_problems",
        "make_cot",
        "base_model",
        "sft",
        "dpo",
        "cpo",
        "grpo",
    )


def _evaluate_context(tmp_path, *overrides):
    """What evaluate's run sees: its config and the manifests of the stages its rows read."""
    from pipeline.runner import StageContext, _upstream

    cfg = config(tmp_path, "run=demo", *overrides)
    stage = registry()["evaluate"]()
    manifests, hashes = _upstream(cfg, stage)
    return StageContext(cfg, stage, tmp_path / "demo", tmp_path / "demo" / "evaluate", manifests, hashes)


def test_rows_read_models_through_the_stages_that_made_them(tmp_path):
    from support.cot_data import ready_to_train
    from support.pipeline_run import run_stage

    from pipeline.errors import ConfigError, PipelineError
    from pipeline.evaluation.rows import resolve_rows

    ready_to_train(tmp_path, "demo")
    (tmp_path / "demo" / "sample_problems").mkdir()
    (tmp_path / "demo" / "sample_problems" / "manifest.json").write_text("{}")  # evaluate's other upstream
    base, planner = resolve_rows(_evaluate_context(tmp_path, "eval.models=[base,planner]", "planner.timeout=7"))
    assert (base.name, base.kind, base.source) == ("base", "path", str(tmp_path / "demo" / "base_model" / "model"))
    assert planner.kind == "planner" and planner.fingerprint.endswith(":7")  # a new timeout: new planner answers
    # the base_model stage holds the tiny model: a config asking for another base model is refused, naming the fix
    given = shutil.copytree(base.source, tmp_path / "given")
    with pytest.raises(PipelineError, match="stage=base_model run=demo"):
        resolve_rows(_evaluate_context(tmp_path, "eval.models=[base]", f"model.path={given}"))
    run_stage(tmp_path, "stage=base_model", "run=demo", f"model.path={given}")  # now it records model.path
    with pytest.raises(ConfigError, match="eval.max_new_tokens=16384: leaves no room for a prompt"):
        resolve_rows(_evaluate_context(tmp_path, "eval.models=[base]", f"model.path={given}"))  # a 2048 context
    [row] = resolve_rows(
        _evaluate_context(tmp_path, "eval.models=[base]", f"model.path={given}", "eval.max_new_tokens=1024")
    )
    assert (row.name, row.kind, row.source) == ("base", "path", str(given))
