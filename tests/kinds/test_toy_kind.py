"""docs/adding-a-task-kind.md, followed: a kind from outside the package runs from sample_problems to report.

The guide's three files are the kind's module (tests/support/toy_kind.py: the kind, its config group's schema
and its report section), a family folder (written here) and this test; the kind's config group is given as
``+counter.extra_turns=...`` overrides, as the guide says.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys

from support.paths import REPO, TESTS

from pipeline.kinds import TaskKind

GUIDE = REPO / "docs" / "adding-a-task-kind.md"
EXTRA_TURNS = 3


def _lines(path):
    return [json.loads(x) for x in path.read_text().splitlines()]


def _run(tmp_path, *args: str) -> subprocess.CompletedProcess:
    path = os.pathsep.join(p for p in (str(TESTS), os.environ.get("PYTHONPATH")) if p)
    return subprocess.run(
        [sys.executable, "-m", "pipeline", *args],
        capture_output=True,
        text=True,
        check=False,
        cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": path},
        timeout=300,
    )


def test_a_plugin_kind_runs_through_every_stage_with_its_config_group_and_report_section(tmp_path):
    family = tmp_path / "counting"
    family.mkdir()
    (family / "family.yaml").write_text("kind: counter\n")
    answers = tmp_path / "answers.jsonl"
    answers.write_text(json.dumps({"match": "", "answer": "(inc)"}) + "\n")  # a model that always steps up
    out = tmp_path / "out"
    r = _run(
        tmp_path,
        "stage=all",
        "plugins=[support.toy_kind]",
        f"families=[{family}]",
        "stages=[sample_problems,solve,make_cot,evaluate,report]",
        f"+counter.extra_turns={EXTRA_TURNS}",
        "eval.models=[planner,llm]",
        "llm=replay",
        f"llm.replay_file={answers}",
        "sample.n=12",
        "run=toy",
        f"outputs_dir={out}",
        "workers=2",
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
    # The closed loop: the always-(inc) model takes every turn the episode allows (the kind's own setting).
    model = {x["problem_id"]: x for x in results if x["model"] == "replay"}
    for p in evaluated:
        turns = 2 * abs(p["data"]["goal"] - p["data"]["start"]) + EXTRA_TURNS
        assert model[p["id"]]["plan"] == ["(inc)"] * turns and not model[p["id"]]["success"]
    summary = json.loads((run / "evaluate" / "summary.json").read_text())
    assert summary["models"]["planner"]["overall"]["success_rate"] == 1.0
    assert summary["models"]["replay"]["overall"]["success_rate"] == 0.0
    # The kind's config group is hashed by the stages that ask the kind (its runs have a family of it).
    for stage in ("sample_problems", "solve", "make_cot", "evaluate"):
        manifest = json.loads((run / stage / "manifest.json").read_text())
        assert manifest["config"]["counter"] == {"extra_turns": EXTRA_TURNS}, stage
    # Its report section, in the page and in results.json.
    report = (run / "report" / "report.md").read_text()
    assert "## Counter episodes" in report and report.index("## Overall") < report.index("## Counter episodes")
    section = report.split("## Counter episodes")[1].split("\n## ")[0]
    n = len(evaluated)
    assert f"| planner | {n} | 1.00 |" in section and f"| replay | {n} | 0.00 |" in section, section
    numbers = json.loads((run / "report" / "results.json").read_text())["counter"]["models"]
    assert numbers["planner"]["success_rate"] == 1.0 and numbers["replay"]["success_rate"] == 0.0
    assert numbers["replay"]["episodes"] == len(evaluated)


def test_the_kinds_config_group_is_checked_by_its_schema(tmp_path):
    family = tmp_path / "counting"
    family.mkdir()
    (family / "family.yaml").write_text("kind: counter\n")
    args = ["stage=sample_problems", "plugins=[support.toy_kind]", f"families=[{family}]", f"outputs_dir={tmp_path}"]
    r = _run(tmp_path, *args, "+counter.extra_turns=-1")
    assert r.returncode == 2 and "counter.extra_turns=-1: expected a whole number >= 0" in r.stderr, r.stderr
    r = _run(tmp_path, *args)
    assert r.returncode == 2 and "counter: missing" in r.stderr, r.stderr


def test_the_guide_names_every_method_of_the_kind_api():
    """The guide's table is the API: every public TaskKind method and class attribute is in it."""
    table = "\n".join(line for line in GUIDE.read_text().splitlines() if line.lstrip().startswith("|"))
    named = set(re.findall(r"`(\w+)(?:\(|`)", table))
    api = {n for n in vars(TaskKind) if not n.startswith("_") and n != "name"}
    assert api - named == set(), f"not in the guide's table: {sorted(api - named)}"
    assert "built-in kinds only" not in GUIDE.read_text()
