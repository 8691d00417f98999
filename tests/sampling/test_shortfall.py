"""sample.allow_shortfall: a quota not met is a warning by default and the stage's failure when it is false."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from support.paths import REPO
from support.pipeline_run import config, run_stage

from pipeline.errors import StageFailed


def stack_three(root: Path) -> Path:
    """Stack tasks of 3 blocks only: two problems up to renaming (a tower of 2, a tower of 3), so 6 cannot be met."""
    folder = root / "stack3"
    shutil.copytree(REPO / "domains" / "bw_classic", folder)
    (folder / "family.yaml").write_text(
        "generator: pipeline.generators.blocksworld:generate\nlabeler: bw-optimal\nsizes: {min: 3, max: 3}\n"
        "task_types: [stack]\nlength: {max: 8, bins: [0, 8], train_ratio: [1], eval_ratio: [1]}\n"
    )
    return folder


def sample_args(fam: Path) -> tuple[str, ...]:
    return ("stage=sample_problems", "run=t", f"families=[{fam}]", "sample.n=6", "sample.give_up_after=20")


def test_a_short_bin_is_a_warning_by_default_and_fails_the_stage_with_allow_shortfall_false(tmp_path):
    fam = stack_three(tmp_path)
    summary = run_stage(tmp_path, *sample_args(fam))["summary"]["families"]["stack3"]
    assert summary["problems"] == 2
    assert summary["unfilled"] == {"train": {"0-8": 4}}  # 5 train + 1 eval asked; the eval one came first
    strict = (*sample_args(fam), "run=strict", "sample.allow_shortfall=false")  # the same draws, from the cache
    with pytest.raises(StageFailed, match=r"sample_problems: quotas not met \(stack3 train bin 0-8: 4 short\)") as e:
        run_stage(tmp_path, *strict)
    assert e.value.exit_code == 1 and "sample.allow_shortfall=true accepts fewer" in str(e.value)
    assert (tmp_path / "strict" / "sample_problems" / "problems.jsonl").exists()  # what was drawn, kept to read


def test_with_allow_shortfall_false_a_short_benchmark_set_fails_the_benchmark(tmp_path):
    fam = stack_three(tmp_path)
    bench = (
        "stage=benchmark",
        "run=t",
        "~benchmark.sets",
        f"+benchmark.sets={{{fam}: {{n: null, per_task_type: {{stack: 5}}, lengths: uniform}}}}",
        "benchmark.bins=[0,8]",
        "sample.give_up_after=20",
    )
    assert run_stage(tmp_path, *bench)["summary"]["short_sets"] == ["stack3"]
    with pytest.raises(StageFailed, match=r"benchmark: quotas not met \(stack3 stack eval bin 0-8: 3 short\)"):
        run_stage(tmp_path, *bench, "run=strict", "sample.allow_shortfall=false")


def test_the_paper_experiment_fails_on_a_shortfall(tmp_path):
    cfg = config(tmp_path, "experiment=paper", "model.path=/models/none")
    assert cfg.sample.allow_shortfall is False
    assert config(tmp_path).sample.allow_shortfall is True  # the quickstarts keep running
