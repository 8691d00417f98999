"""sample.benchmark_holdout: the benchmark is drawn first and no training draw is a renaming of one of its problems."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from support.pipeline_run import config, run_stage

from pipeline.problems import problem_task
from pipeline.records import Problem
from pipeline.sampling.canonical import renaming_key
from pipeline.stages import chain

REPO = Path(__file__).resolve().parents[2]


def tiny_family(root: Path) -> Path:
    """bw_classic with 3 or 4 blocks and short bins: few problems up to renaming, so draws meet the benchmark."""
    folder = root / "tiny_bw"
    shutil.copytree(REPO / "domains" / "bw_classic", folder)
    text = (folder / "family.yaml").read_text()
    text = text.replace("sizes: {min: 3, max: 8}", "sizes: {min: 3, max: 4}")
    start = text.index("length:")
    (folder / "family.yaml").write_text(
        text[:start] + "length: {max: 8, bins: [0, 8], train_ratio: [1], eval_ratio: [1]}\n"
    )
    return folder


def keys(folder: Path) -> list[str]:
    out = []
    for line in (folder / "problems.jsonl").read_text().splitlines():
        p = Problem.from_json(json.loads(line))
        out.append(renaming_key(problem_task(p, folder / "pddl").strips))
    return out


def args(out: Path) -> tuple[str, ...]:
    fam = tiny_family(out)
    return (
        "stage=all",
        "stages=[benchmark,sample_problems]",
        f"families=[{fam}]",
        "~benchmark.sets",
        f"+benchmark.sets={{{fam}: {{n: 8, per_task_type: null, lengths: uniform}}}}",
        "benchmark.bins=[0,8]",
        "sample.n=12",
    )


@pytest.mark.slow  # the overlap the holdout removes, shown on the same seeded draw (about 5 s)
def test_without_the_holdout_the_seeded_draw_trains_on_benchmark_problems(tmp_path):
    out = tmp_path
    plain = run_stage(out, "run=plain", *args(out))
    bench = set(keys(out / "plain" / "benchmark"))
    train = keys(out / "plain" / "sample_problems")
    assert len(bench) == 8 and sum(k in bench for k in train) > 0  # the overlap the holdout removes
    assert "benchmark_classes" not in plain["summary"]["families"]["tiny_bw"]["holdout"]


def test_with_the_holdout_no_training_problem_is_a_renaming_of_a_benchmark_one(tmp_path):
    out = tmp_path
    held = run_stage(out, "run=held", *args(out), "sample.benchmark_holdout=true")
    bench = set(keys(out / "held" / "benchmark"))
    train = keys(out / "held" / "sample_problems")
    assert len(train) == 12 and not any(k in bench for k in train)
    holdout = held["summary"]["families"]["tiny_bw"]["holdout"]
    assert (holdout["benchmark_classes"], holdout["in_benchmark"]) == (8, 0)
    rejected = [json.loads(x) for x in (out / "held" / "sample_problems" / "rejected.jsonl").read_text().splitlines()]
    assert any(r["reason"] == "in_benchmark" for r in rejected)
    assert held["summary"]["families"]["tiny_bw"]["dropped"]["in_benchmark"] > 0


def test_the_holdout_makes_sample_problems_need_the_benchmark(tmp_path):
    assert "benchmark" not in chain(config(tmp_path, "stages=[sample_problems]"))
    order = chain(config(tmp_path, "stages=[sample_problems]", "sample.benchmark_holdout=true"))
    assert order.index("benchmark") < order.index("sample_problems")
