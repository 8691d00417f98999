"""The whole chain through `stage=all` on the quickstart experiment, shrunk to seconds; and its composition."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from hydra import compose, initialize_config_dir
from support.pipeline_run import CONF, config, run_stage

from pipeline import runner
from pipeline.__main__ import QUICKSTART

SHRINK = ["sample.n=6", "eval.limit=1", "eval.max_new_tokens=16", "train.max_steps=2", "train.max_length=8192",
          "train.tiny.max_positions=8192", "cot.template.alternatives=0", "solve.variants=0"]  # fmt: skip


def test_every_experiment_composes_and_passes_the_stage_checks():
    from omegaconf import OmegaConf

    from pipeline.runner import check_config
    from pipeline.stages import registry

    for exp in sorted(p.stem for p in (CONF / "experiment").glob("*.yaml")):
        with initialize_config_dir(str(CONF), version_base="1.3"):
            cfg = compose("config", overrides=[f"experiment={exp}", "model.path=/models/m", "llm.model=m"])
        OmegaConf.to_container(cfg, resolve=True)  # every interpolation resolves
        names = list(cfg.stages or registry())
        check_config(cfg, [registry()[n]() for n in names if n in ("make_cot", "evaluate", "report")])


def test_the_quickstart_chain_runs_end_to_end_and_resumes(tmp_path):
    overrides = [*QUICKSTART, "families=[bw_classic,prepare_experiment]", *SHRINK]
    run_stage(tmp_path, *overrides)
    run = tmp_path / "quickstart"
    for stage in ("gen_domains", "sample_problems", "solve", "make_cot", "base_model", "sft", "evaluate", "report"):
        assert (run / stage / "manifest.json").exists(), stage
    results = json.loads((run / "report" / "results.json").read_text())
    assert set(results["models"]) == {"base", "sft", "planner"}
    for m in results["models"].values():
        assert 0.0 <= m["success_rate"] <= 1.0 and 0.0 <= m["progress_score"] <= 1.0
    assert results["models"]["planner"]["success_rate"] == 1.0
    # base (the tiny model before training) and sft answer for themselves: one stored answer per row and problem
    answers = (run / "evaluate" / "results.jsonl").read_text().splitlines()
    stored = {json.loads(x)["key"] for x in (run / "evaluate" / "cache.jsonl").read_text().splitlines()}
    assert len(stored) == len(answers) == 3 * len({json.loads(a)["problem_id"] for a in answers})
    assert "| planner |" in (run / "report" / "report.md").read_text()
    # stage=all again: every stage is complete and skipped
    before = {s: (run / s / "manifest.json").stat().st_mtime_ns for s in ("sft", "evaluate", "report")}
    assert runner.run(config(tmp_path, *overrides)) == []  # nothing ran again
    assert before == {s: (run / s / "manifest.json").stat().st_mtime_ns for s in before}
    # a DPO setting does not concern sft; a change to sft's training makes evaluate and report stale too
    assert runner.run(config(tmp_path, *overrides, "train.dpo.beta=0.2")) == []
    rerun = runner.run(config(tmp_path, *[o for o in overrides if not o.startswith("train.max_steps")],
                              "train.max_steps=3"))  # fmt: skip
    assert [m["stage"] for m in rerun] == ["sft", "evaluate", "report"]
    # dpo and cpo train on make_cot's real preference pairs from the sft model, and evaluate loads both
    for stage in ("dpo", "cpo"):
        m = run_stage(tmp_path, *overrides, f"stage={stage}")
        assert m["summary"]["counts"]["rows_trained"] > 0
    m = run_stage(tmp_path, *overrides, "stage=evaluate", "eval.models=[dpo,cpo]")
    assert set(m["summary"]["models"]) == {"dpo", "cpo"}


@pytest.mark.slow
def test_bare_command_is_the_quickstart(tmp_path):
    """`python -m pipeline` with no arguments: the real quickstart, as the README runs it (minutes)."""
    # outputs/ is relative to the working directory: run from tmp_path so the repo stays clean
    proc = subprocess.run([sys.executable, "-m", "pipeline"], cwd=tmp_path, capture_output=True, text=True, check=False,
                          timeout=1200)  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "report: outputs/quickstart/report/report.md" in proc.stderr
    results = json.loads((tmp_path / "outputs" / "quickstart" / "report" / "results.json").read_text())
    assert results["models"]["planner"]["success_rate"] == 1.0
