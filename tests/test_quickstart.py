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

# The quickstart's own families and formats, at a few problems: bw_classic's counts and one unseen family's,
# a preference pair per problem so that dpo and cpo have rows, two optimizer steps.
SHRINK = [
    "sample.counts.bw_classic.train=6",
    "sample.counts.bw_classic.eval=2",
    "sample.counts.prepare_experiment.eval=2",
    "eval.limit=1",
    "eval.max_new_tokens=16",
    "train.max_steps=2",
    "cot.preference.pairs_per_problem=1",
]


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
    for stage in (
        "gen_domains",
        "sample_problems",
        "solve",
        "make_cot",
        "base_model",
        "sft",
        "grpo",
        "evaluate",
        "report",
    ):
        assert (run / stage / "manifest.json").exists(), stage
    results = json.loads((run / "report" / "results.json").read_text())
    assert set(results["models"]) == {"base", "sft", "grpo", "planner"}
    for m in results["models"].values():
        assert 0.0 <= m["success_rate"] <= 1.0 and 0.0 <= m["progress_score"] <= 1.0
    assert results["models"]["planner"]["success_rate"] == 1.0
    # base (the tiny model before training), sft and grpo answer for themselves: one stored answer per row and problem
    answers = (run / "evaluate" / "results.jsonl").read_text().splitlines()
    stored = {json.loads(x)["key"] for x in (run / "evaluate" / "cache.jsonl").read_text().splitlines()}
    assert len(stored) == len(answers) == 4 * len({json.loads(a)["problem_id"] for a in answers})
    assert "| planner |" in (run / "report" / "report.md").read_text()
    # stage=all again: every stage is complete and skipped
    before = {s: (run / s / "manifest.json").stat().st_mtime_ns for s in ("sft", "grpo", "evaluate", "report")}
    assert runner.run(config(tmp_path, *overrides)) == []  # nothing ran again
    assert before == {s: (run / s / "manifest.json").stat().st_mtime_ns for s in before}
    # a DPO setting does not concern sft; a change to sft's training makes grpo (trained from it), evaluate and
    # report stale too
    assert runner.run(config(tmp_path, *overrides, "train.dpo.beta=0.2")) == []
    rerun = runner.run(
        config(tmp_path, *[o for o in overrides if not o.startswith("train.max_steps")], "train.max_steps=3")
    )
    assert [m["stage"] for m in rerun] == ["sft", "grpo", "evaluate", "report"]
    # dpo and cpo train on make_cot's real preference pairs from the sft model, and evaluate loads both
    for stage in ("dpo", "cpo"):
        m = run_stage(tmp_path, *overrides, f"stage={stage}")
        assert m["summary"]["counts"]["rows_trained"] > 0
    m = run_stage(tmp_path, *overrides, "stage=evaluate", "eval.models=[dpo,cpo]")
    assert set(m["summary"]["models"]) == {"dpo", "cpo"}


@pytest.mark.slow
def test_bare_command_is_the_quickstart(tmp_path):
    """`python -m pipeline` with no arguments: the real quickstart, as the README's set-up runs it (minutes)."""
    # outputs/ is relative to the working directory: run from tmp_path so the repo stays clean
    proc = subprocess.run(
        [sys.executable, "-m", "pipeline"], cwd=tmp_path, capture_output=True, text=True, check=False, timeout=1200
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "report: outputs/quickstart/report/report.md" in proc.stderr
    run = tmp_path / "outputs" / "quickstart"
    results = json.loads((run / "report" / "results.json").read_text())
    assert results["models"]["planner"]["success_rate"] == 1.0
    # learning you can see: on at least 100 held-out bw_classic problems, none a renaming of a training one,
    # the model trained on the run's own data plans far more of them than the same model before training
    summary = json.loads((run / "evaluate" / "summary.json").read_text())["models"]
    sft, base = summary["sft"]["by_family"]["bw_classic"], summary["base"]["by_family"]["bw_classic"]
    assert sft["n"] >= 100
    assert (
        base["success_rate"] <= 0.05 and sft["success_rate"] >= 0.55
    )  # docs/results.md: 0.69-0.70 (2 threads), 0.72 (1 thread)
    # grpo from that model, the validator as its reward: the sampled reward rose and so did held-out success
    grpo = summary["grpo"]["by_family"]["bw_classic"]
    assert grpo["success_rate"] > sft["success_rate"]  # docs/results.md: 0.70 -> 0.93 and 0.69 -> 0.77
    metrics = json.loads((run / "grpo" / "metrics.json").read_text())
    assert metrics["reward_last"] > metrics["reward_first"]
    holdout = json.loads((run / "sample_problems" / "manifest.json").read_text())["summary"]["families"]
    assert holdout["bw_classic"]["holdout"]["eval_in_train"] == 0
    assert holdout["bw_classic"]["holdout"]["eval_classes_in_train"] == 0
