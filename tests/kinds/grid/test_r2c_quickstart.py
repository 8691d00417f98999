"""experiment=r2c_quickstart: the whole grid chain with training, shrunk to seconds; and the real run (slow)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from support.pipeline_run import run_stage

SHRINK = [
    "sample.counts.grid_room.train=8",
    "sample.counts.grid_room.eval=4",
    "sample.counts.grid_unseen.eval=4",
    "train.max_steps=2",
    "eval.max_new_tokens=16",
    "grid.rules.max_steps=6",
    "grid.rules.max_failures=2",
]


def test_the_r2c_quickstart_chain_trains_and_evaluates_every_row(tmp_path):
    run_stage(tmp_path, "stage=all", "experiment=r2c_quickstart", *SHRINK)
    run = tmp_path / "r2c_quickstart"
    for stage in ("sample_problems", "solve", "make_cot", "base_model", "sft", "evaluate", "report"):
        assert (run / stage / "manifest.json").exists(), stage
    summary = json.loads((run / "evaluate" / "summary.json").read_text())["models"]
    assert set(summary) == {"planner", "random", "base", "sft", "sft+hlp", "sft+hlp+noisy"}
    assert summary["planner"]["overall"]["success_rate"] == 1.0 and summary["planner"]["overall"]["n"] >= 4
    for row in ("base", "sft"):  # the models answered every turn themselves: one call a step
        km = summary[row]["kind_metrics"]["overall"]
        assert km["calls"] == km["steps"] > 0
    assert summary["random"]["kind_metrics"]["overall"]["calls"] == 0
    # The variants are the same model asked to decompose first: one call more an episode than its moves.
    hlp = summary["sft+hlp"]["kind_metrics"]["overall"]
    assert hlp["calls"] > hlp["steps"]
    sft = [json.loads(x) for x in (run / "make_cot" / "sft.jsonl").read_text().splitlines()]
    assert any(x["turn"] is None for x in sft) and any(x["turn"] == 0 for x in sft)  # decomposition and step rows
    assert "## Grid navigation" in (run / "report" / "report.md").read_text()


@pytest.mark.slow
def test_the_real_r2c_quickstart(tmp_path):
    """`python -m pipeline experiment=r2c_quickstart` as docs/results.md runs it (about 5 minutes on 2 cores)."""
    proc = subprocess.run(
        [sys.executable, "-m", "pipeline", "stage=all", "experiment=r2c_quickstart"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        check=False,
        timeout=1500,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    summary = json.loads((tmp_path / "outputs" / "r2c_quickstart" / "evaluate" / "summary.json").read_text())["models"]
    seen = {row: summary[row]["by_family"]["grid_room"] for row in ("planner", "random", "base", "sft")}
    assert seen["sft"]["n"] >= 100 and seen["planner"]["success_rate"] == 1.0
    # The model must clear the random floor: five training runs (seeds, thread counts) gave 0.74-0.85 against 0.46.
    assert seen["base"]["success_rate"] == 0.0
    assert seen["sft"]["success_rate"] >= seen["random"]["success_rate"] + 0.15
    spl = {row: summary[row]["kind_metrics"]["by_family"]["grid_room"]["spl"] for row in ("random", "sft")}
    assert spl["sft"] > spl["random"]  # docs/results.md's run: 0.63 against 0.22


def test_grid_rows_mix_with_pddl_rows_and_dpo_trains_on_the_grid_pairs(tmp_path):
    """The grid rows have the PDDL rows' shapes: one run of both kinds, one dataset, and DPO on the pairs."""
    mixed = [
        "experiment=quickstart",
        "run=mixed",
        "families=[bw_classic,grid_room]",
        "sample.counts.bw_classic.train=6",
        "sample.counts.bw_classic.eval=2",
        "++sample.counts.grid_room={train: 6, eval: 2}",
        "cot.plans=[optimal,oracle]",
        "cot.style=template",
        "cot.preference.pairs_per_problem=1",
        "train.max_steps=2",
        "grid.rules.max_steps=8",
    ]
    for stage in ("sample_problems", "solve", "make_cot", "base_model", "sft", "dpo"):  # dpo starts from sft
        manifest = run_stage(tmp_path, f"stage={stage}", *mixed)
    assert manifest["summary"]["counts"]["rows_trained"] > 0
    run = tmp_path / "mixed" / "make_cot"
    sft = [json.loads(x) for x in (run / "sft.jsonl").read_text().splitlines()]
    pairs = [json.loads(x) for x in (run / "preference.jsonl").read_text().splitlines()]
    assert {x["family"] for x in sft} == {"bw_classic", "grid_room"}
    assert {"illegal", "longer"} & {p["rejected_kind"] for p in pairs if p["family"] == "grid_room"}
    assert any(p["family"] == "bw_classic" for p in pairs)
