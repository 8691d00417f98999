"""A task kind registered from outside the package runs from sample_problems to report (docs/adding-a-task-kind.md)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

from support.paths import TESTS


def _lines(path):
    return [json.loads(x) for x in path.read_text().splitlines()]


def test_a_plugin_kind_runs_through_every_stage(tmp_path):
    family = tmp_path / "counting"
    family.mkdir()
    (family / "family.yaml").write_text("kind: counter\n")
    answers = tmp_path / "answers.jsonl"
    answers.write_text(json.dumps({"match": "", "answer": "(inc)"}) + "\n")  # a model that always steps up
    out = tmp_path / "out"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "pipeline",
            "stage=all",
            "plugins=[support.toy_kind]",
            f"families=[{family}]",
            "stages=[sample_problems,solve,make_cot,evaluate,report]",
            "eval.models=[planner,llm]",
            "llm=replay",
            f"llm.replay_file={answers}",
            "sample.n=12",
            "run=toy",
            f"outputs_dir={out}",
            "workers=2",
        ],
        capture_output=True,
        text=True,
        check=False,
        cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": os.pathsep.join(p for p in (str(TESTS), os.environ.get("PYTHONPATH")) if p)},
        timeout=300,
    )
    assert r.returncode == 0, r.stderr[-3000:]
    run = out / "toy"
    problems = _lines(run / "sample_problems" / "problems.jsonl")
    assert problems and {p["task_kind"] for p in problems} == {"counter"}
    assert len({p["id"] for p in problems}) == len(problems)
    solutions = _lines(run / "solve" / "solutions.jsonl")
    assert [s["problem_id"] for s in solutions] == [p["id"] for p in problems]
    sft = _lines(run / "make_cot" / "sft.jsonl")
    assert len(sft) == len(problems) and all(x["messages"][-1]["role"] == "assistant" for x in sft)
    results = _lines(run / "evaluate" / "results.jsonl")
    evaluated = [p for p in problems if p["split"] == "eval"]
    planner = [x for x in results if x["model"] == "planner"]
    assert len(planner) == len(evaluated) and all(x["success"] and x["progress_score"] == 1.0 for x in planner)
    # The closed loop: the always-(inc) model takes every turn the episode allows and never stops.
    model = {x["problem_id"]: x for x in results if x["model"] == "replay"}
    for p in evaluated:
        turns = 2 * abs(p["data"]["goal"] - p["data"]["start"]) + 2
        assert model[p["id"]]["plan"] == ["(inc)"] * turns and not model[p["id"]]["success"]
    summary = json.loads((run / "evaluate" / "summary.json").read_text())
    assert summary["models"]["planner"]["overall"]["success_rate"] == 1.0
    assert summary["models"]["replay"]["overall"]["success_rate"] == 0.0
    report = (run / "report" / "report.md").read_text()
    assert "planner" in report and "replay" in report
