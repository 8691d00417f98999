"""experiment=r2c_llm: the zero-shot row asks a served model the paper's prompt every turn and is scored like any
row (against a scripted OpenAI-compatible server on 127.0.0.1)."""

from __future__ import annotations

import json

import pytest

pytest.importorskip("minigrid")


def test_the_llm_row_is_asked_the_papers_prompt_and_scored_closed_loop(tmp_path):
    from llm.llm_server import ScriptedServer
    from support.pipeline_run import run_stage

    answer = "The target is far away.\nSo the next position is [1, 1]."  # the corner: no neighbour, a failed move
    args = [
        "stage=all",
        "experiment=r2c_llm",
        "llm.model=m",
        "llm.max_retries=0",
        "sample.counts.grid_room.eval=2",
        "sample.counts.grid_unseen.eval=0",
        "grid.subgoals=truth",
        "grid.rules.max_failures=2",
        "report.plots=false",
        "+eval.variants.hlp={row:llm,settings:{grid:{subgoals:model}}}",  # the same row, decomposing first
    ]
    with ScriptedServer(default=("ok", answer)) as srv:
        run_stage(tmp_path, *args, f"llm.base_url={srv.url}")
    results = [json.loads(x) for x in (tmp_path / "r2c_llm" / "evaluate" / "results.jsonl").read_text().splitlines()]
    llm = [r for r in results if r["model"] == "m"]  # the row is named by its model
    assert len(llm) == 2 and {r["model"] for r in results} == {"planner", "random", "m", "hlp"}
    assert all(not r["success"] and r["metrics"]["failed_moves"] == 2 for r in llm)
    assert all(r["metrics"]["failure_reasons"] == {"not a neighbour": 2} for r in llm)
    hlp = [r for r in results if r["model"] == "hlp"]
    assert len(hlp) == 2 and all(r["reason"] == "decomposition: no subgoals could be read" for r in hlp)
    assert len(srv.requests) == 4 + 2  # two episodes, F = 2 failed moves each; then one decomposition each
    user = srv.requests[0]["body"]["messages"][-1]["content"]
    assert "Chessboard state:" in user and "Available positions: [" in user and "selection analysis" in user
    system = srv.requests[0]["body"]["messages"][0]["content"]
    assert "You are playing a chess game" in system
    report = (tmp_path / "r2c_llm" / "report" / "report.md").read_text()
    assert "| m | 2 | 0.00 |" in report


@pytest.mark.parametrize(
    ("variants", "said"),
    [
        ("{row:sft,settings:{grid:{subgoals:model}}}", "eval.variants.hlp.row='sft': not one of eval.models"),
        ("{row:llm,settings:{grid:{subgoals:always}}}", "eval.variants.hlp.settings.grid.subgoals='always'"),
        ("{row:llm,settings:{scene:{max_calls:3}}}", "eval.variants.hlp.settings.scene: not a config group"),
    ],
)
def test_a_bad_variant_is_one_line_naming_its_key(tmp_path, variants, said):
    from support.pipeline_run import config

    from pipeline.stages import registry

    cfg = config(tmp_path, "experiment=r2c_llm", "llm.model=m", f"+eval.variants.hlp={variants}")
    problems = registry()["evaluate"]().validate_config(cfg)
    assert len(problems) == 1 and problems[0].startswith(said), problems
