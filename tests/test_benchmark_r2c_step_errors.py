"""benchmarks/r2c_step_errors.py: the first wrong line of an answer, and a whole pass over a shrunk grid run."""

from __future__ import annotations

import json

import pytest
from support.paths import load_benchmark
from support.pipeline_run import run_stage

SHRINK = [
    "sample.counts.grid_room.train=4",
    "sample.counts.grid_room.eval=3",
    "sample.counts.grid_unseen.eval=0",
    "grid.rules.max_steps=6",
    "grid.rules.max_failures=2",
]


@pytest.fixture(scope="module")
def bench():
    return load_benchmark("r2c_step_errors")


def test_the_first_wrong_line_is_named_by_its_first_word(bench):
    ref = "up 2,1 free 5\ndown 4,1 free 7\nnext 2,1"
    assert bench.first_wrong(ref, ref) is None
    assert bench.first_wrong("up 2,1 free 5\ndown 4,1 free 6\nnext 2,1", ref) == "down"  # a wrong distance
    assert bench.first_wrong("up 2,1 free 5\ndown 4,1 free 7\nnext 4,1", ref) == "next"
    assert bench.first_wrong("up 2,1 free 5", ref) == "down"  # cut short


def test_a_pass_over_the_held_out_steps_counts_every_step(bench, tmp_path, capsys):
    for stage in ("sample_problems", "solve", "make_cot", "base_model"):
        run_stage(tmp_path, f"stage={stage}", "experiment=r2c_quickstart", *SHRINK)
    run = tmp_path / "r2c_quickstart"
    steps = bench.steps_of(run, "grid_room")
    assert steps and all(i >= 0 for i, _, _ in steps)
    out = tmp_path / "errors.json"
    assert bench.main([str(run), "--model", "base_model/model", "--json", str(out)]) == 0
    result = json.loads(out.read_text())
    assert result["steps"] == len(steps)
    # the untrained model answers noise: nearly every answer has a wrong line, and the counts add up to them
    wrong = sum(row["count"] for row in result["first_wrong"])
    assert wrong <= len(steps) and wrong >= len(steps) - round(result["oracle_move"] * len(steps))
    assert "first wrong line" in capsys.readouterr().out


def test_a_folder_that_is_no_grid_run_is_one_line_and_exit_2(bench, tmp_path, capsys):
    assert bench.main([str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "is not a grid run" in err and "solutions.jsonl" in err
