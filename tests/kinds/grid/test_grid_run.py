"""The grid kind from sample_problems to report: layout-seed splits, oracle solutions, checked CoT-D rows, the
closed-loop evaluation of the oracle, random and replayed rows, the report's grid section."""

from __future__ import annotations

import json
import os
import subprocess
import sys


def _lines(path):
    return [json.loads(x) for x in path.read_text().splitlines()]


def test_a_grid_run_through_every_stage_but_training(tmp_path):
    answers = tmp_path / "answers.jsonl"
    # The first answer is no move at all; then, again and again, a move off the board (the outer wall's corner).
    answers.write_text(
        json.dumps({"match": "", "answer": "I am lost"}) + "\n" + json.dumps({"match": "", "answer": "next 0,0"}) + "\n"
    )
    out = tmp_path / "out"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "pipeline",
            "stage=all",
            "families=[grid_room,grid_unseen]",
            "stages=[sample_problems,solve,make_cot,evaluate,report]",
            "eval.models=[planner,random,llm]",
            "llm=replay",
            f"llm.replay_file={answers}",
            "sample.n=12",
            "sample.bins=[1,4,7,13]",
            "sample.train_ratio=[1,1,1]",
            "cot.format=compact",
            "cot.plans=[oracle]",
            "cot.paraphrase=none",
            "grid.rules.max_steps=24",
            "grid.rules.max_failures=3",
            "grid.subgoals=truth",
            "run=grid",
            f"outputs_dir={out}",
            "workers=2",
        ],
        capture_output=True,
        text=True,
        check=False,
        cwd=tmp_path,
        env=dict(os.environ),
        timeout=300,
    )
    assert r.returncode == 0, r.stderr[-3000:]
    run = out / "grid"
    problems = _lines(run / "sample_problems" / "problems.jsonl")
    assert {p["task_kind"] for p in problems} == {"grid"} and len({p["id"] for p in problems}) == len(problems)
    seeds = {split: {p["data"]["seed"] for p in problems if p["split"] == split} for split in ("train", "eval")}
    assert seeds["train"] and seeds["eval"] and not seeds["train"] & seeds["eval"]  # no layout in both splits
    assert all(p["split"] == "eval" for p in problems if p["family"] == "grid_unseen")
    assert all(1 <= p["reference_length"] < 13 for p in problems)
    solutions = _lines(run / "solve" / "solutions.jsonl")
    assert {s["plan_kind"] for s in solutions} == {"oracle"} and all(
        len(s["data"]["steps"]) == s["length"] for s in solutions
    )
    sft = _lines(run / "make_cot" / "sft.jsonl")
    trained = [p for p in problems if p["split"] == "train"]
    steps = [x for x in sft if x["turn"] is not None]
    assert {x["family"] for x in sft} == {"grid_room"}  # unseen families are evaluation only
    assert len(steps) == sum(s["length"] for s in solutions if s["family"] == "grid_room")
    assert len(sft) - len(steps) == len({p["id"] for p in problems if p["family"] == "grid_room"})  # one TD row each
    assert trained and all(x["messages"][-1]["content"].splitlines()[-1].startswith("next ") for x in steps)
    results = _lines(run / "evaluate" / "results.jsonl")
    evaluated = [p for p in problems if p["split"] == "eval"]
    by_row = {m: [x for x in results if x["model"] == m] for m in ("planner", "random", "replay")}
    assert all(len(v) == len(evaluated) for v in by_row.values())
    assert all(x["success"] and x["metrics"]["spl"] == 1.0 for x in by_row["planner"])
    assert all(x["metrics"]["failed_moves"] == 0 for x in by_row["random"])
    for x in by_row["replay"]:  # every answer a failed move, and F of them end the episode
        assert not x["success"] and x["metrics"]["failed_moves"] == 3 == x["metrics"]["calls"]
    reasons = [r for x in by_row["replay"] for r, n in x["metrics"]["failure_reasons"].items() for _ in range(n)]
    assert reasons.count("unparsable") == 1 and reasons.count("off the board") == 3 * len(evaluated) - 1
    summary = json.loads((run / "evaluate" / "summary.json").read_text())
    assert summary["models"]["planner"]["kind_metrics"]["overall"]["spl"] == 1.0
    report = (run / "report" / "report.md").read_text()
    assert "## Grid navigation" in report and "grid_episode_1.png" in report
    assert (run / "report" / "grid_episode_1.png").stat().st_size > 0
