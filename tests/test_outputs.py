"""Reading declared outputs by handle: another run's folder (RunReader), a stage folder anywhere, kept lines only."""

from __future__ import annotations

import json

import pytest

from pipeline.errors import InputFileError, PipelineError
from pipeline.outputs import Output, RunReader
from pipeline.records import Problem
from pipeline.stages.benchmark import Benchmark
from pipeline.stages.evaluate import Evaluate
from pipeline.stages.make_cot import MakeCot

PROBLEM = Problem(
    id="p1",
    family="bw",
    family_split="seen",
    split="eval",
    task_kind="pddl",
    task_type="stack",
    size=3,
    reference_length=2,
    optimal_length=2,
    optimal=True,
    length_bin="0-10",
    labeler="bw-optimal",
    reference_plan=["(pick-up a)", "(stack a b)"],
    key="k",
    domain_file="domains/bw/domain.pddl",
    problem_file="problems/bw/p1.pddl",
    objects={"a": "block"},
    init=["(clear a)"],
    goal=["(on a b)"],
)


def test_a_reader_finds_each_output_where_its_stage_declares_it(tmp_path):
    run = RunReader(tmp_path / "other")
    assert run.path(Evaluate.summary) == tmp_path / "other" / "evaluate" / "summary.json"
    assert run.path(MakeCot.sft_dataset) == tmp_path / "other" / "make_cot" / "sft"
    assert run.manifest(Evaluate) is None  # not finished
    (tmp_path / "other" / "evaluate").mkdir(parents=True)
    (tmp_path / "other" / "evaluate" / "summary.json").write_text('{"models": {}}')
    assert run.read(Evaluate.summary) == {"models": {}}
    run.manifest_path(Evaluate).write_text(json.dumps({"stage": "evaluate", "status": "complete"}))
    assert run.manifest("evaluate") == {"stage": "evaluate", "status": "complete"}
    run.manifest_path(Evaluate).write_text("{")
    with pytest.raises(InputFileError, match="evaluate's manifest is unreadable"):
        run.manifest(Evaluate)
    with pytest.raises(InputFileError, match=r"stats.json: missing \(make_cot's stats\); rerun make_cot"):
        run.read(MakeCot.stats)
    with pytest.raises(PipelineError, match="belongs to no stage"):
        run.path(Output("loose", "loose.json", format="json"))


def test_a_stage_folder_copied_anywhere_reads_as_that_stage(tmp_path):
    folder = tmp_path / "my_bench"
    folder.mkdir()
    (folder / "problems.jsonl").write_text(json.dumps(PROBLEM.to_json()) + "\n")
    bench = RunReader.stage_folder(Benchmark, folder)
    assert bench.read(Benchmark.problems) == [PROBLEM]
    assert bench.path(Benchmark.pddl) == folder / "pddl"


def test_keep_parses_only_the_lines_it_accepts(tmp_path):
    folder = tmp_path / "run" / "benchmark"
    folder.mkdir(parents=True)
    other = {**PROBLEM.to_json(), "id": "p2", "no_such_field": 1}  # would be refused as a Problem
    (folder / "problems.jsonl").write_text(json.dumps(PROBLEM.to_json()) + "\n" + json.dumps(other) + "\n")
    run = RunReader(tmp_path / "run")
    assert run.read(Benchmark.problems, keep=lambda d: d["id"] == "p1") == [PROBLEM]
    with pytest.raises(InputFileError, match=r"problems.jsonl:2: unknown field"):
        run.read(Benchmark.problems)
