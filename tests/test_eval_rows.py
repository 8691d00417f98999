"""eval_rows presets: the paper's GPT-4o, Gemma-3 and Llama-3.1 rows compose with experiment=paper and refuse
to run with their placeholders unset."""

from __future__ import annotations

import subprocess
import sys

import pytest
from hydra import compose, initialize_config_dir
from support.paths import REPO

from pipeline.config import check_schema
from pipeline.errors import ConfigError
from pipeline.runner import planned


def composed(*overrides: str):
    with initialize_config_dir(str(REPO / "conf"), version_base="1.3"):
        return compose("config", overrides=["experiment=paper", "outputs_dir=/out", *overrides])


def test_gpt4o_row_is_the_served_llm_and_an_unset_endpoint_is_refused():
    cfg = composed("eval_rows=gpt4o", "model.path=/models/none")
    assert (cfg.llm.backend, list(cfg.eval.models), cfg.llm.model) == ("openai", ["llm"], None)
    assert any(p.startswith("llm.base_url=None") for p in check_schema(cfg))
    cfg = composed("eval_rows=gpt4o", "model.path=/models/none", "llm.model=gpt-4o", "llm.base_url=http://h/v1")
    assert check_schema(cfg) == [] and cfg.eval.benchmark == "/out/paper/benchmark"


def test_gpt4o_row_with_its_model_unset_is_refused_before_the_first_stage():
    row = ["eval_rows=gpt4o", "model.path=/models/none", "llm.base_url=http://h/v1", "stage=all", "stages=[evaluate]"]
    cfg = composed(*row)
    assert check_schema(cfg) == []  # the schema alone lets it by: llm.model is needed only where an llm is built
    with pytest.raises(ConfigError) as refused:
        planned(cfg)
    assert refused.value.problems == ["llm.model=None: needs the served model's name"]
    assert [s.name for s in planned(composed(*row, "llm.model=gpt-4o"))] == ["benchmark", "evaluate"]
    # a run whose rows do not include llm does not need it
    assert [s.name for s in planned(composed(*row, "eval.models=[planner]"))] == ["benchmark", "evaluate"]


@pytest.mark.slow  # a subprocess (~5-7 s); the test above covers the refusal in-process
def test_gpt4o_row_with_its_model_unset_is_exit_2_in_one_line_and_no_stage_runs(tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "pipeline", "stage=all", "experiment=paper", "eval_rows=gpt4o", "stages=[evaluate]"]
        + ["model.path=/models/none", "llm.base_url=http://h/v1", f"outputs_dir={tmp_path}"],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
        cwd=REPO,
    )
    assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
    assert "llm.model=None: needs the served model's name" in r.stderr
    assert not (tmp_path / "paper" / "benchmark").exists()  # refused before the benchmark was drawn


@pytest.mark.parametrize(
    ("row", "name", "temperature"),
    [("gemma3_4b", "google/gemma-3-4b-it", 1.0), ("llama31_8b", "meta-llama/Llama-3.1-8B-Instruct", 0.6)],
)
def test_local_rows_are_the_base_row_with_the_cards_sampling_and_need_model_path(row, name, temperature):
    cfg = composed(f"eval_rows={row}", "model.path=/models/x")
    assert (list(cfg.eval.models), cfg.model.name, cfg.model.sampling.temperature) == (["base"], name, temperature)
    assert cfg.train.tiny is None and cfg.train.suggested_model == name  # no tiny stand-in for an unset path
    assert check_schema(cfg) == []
