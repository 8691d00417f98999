"""Grid sampling: oracle lengths in their bins, layout streams per split, and a bin that cannot fill starves no
split."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest


def test_a_train_bin_that_cannot_fill_does_not_starve_the_eval_split(tmp_path):
    out = tmp_path / "out"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "pipeline",
            "stage=sample_problems",
            "families=[grid_room]",
            "sample.n=8",
            "sample.eval_ratio=0.25",
            "sample.bins=[1,6,40,200]",
            "sample.train_ratio=[1,0,1]",
            "sample.give_up_after=40",
            "sample.max_draws_per_problem=8",
            "run=s",
            f"outputs_dir={out}",
            "workers=1",
        ],
        capture_output=True,
        text=True,
        check=False,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr[-2000:]
    summary = json.loads((out / "s" / "sample_problems" / "manifest.json").read_text())["summary"]["families"][
        "grid_room"
    ]
    assert summary["unfilled_bins"] == {"train": ["40-200"]}  # no single room takes 40 moves
    assert sum(summary["filled"]["eval"]) == 2
    problems = [json.loads(x) for x in (out / "s" / "sample_problems" / "problems.jsonl").read_text().splitlines()]
    assert all(1 <= p["reference_length"] < 6 for p in problems if p["split"] == "train")  # bin 6-40 has no train quota
    assert all(p["id"] == f"grid_room-{p['split']}-{p['data']['seed']}" for p in problems)


@pytest.mark.parametrize(
    ("sizes", "said"),
    [
        ("{min:2,max:3}", "sizes={min: 2, max: 3}: expected 5 <= min <= max"),
        ("{min:4,max:9}", "sizes={min: 4, max: 9}: expected 5 <= min <= max"),
    ],
)
def test_a_bad_house_size_is_one_line_naming_the_family_before_any_draw(tmp_path, sizes, said):
    from support.pipeline_run import config

    from pipeline.stages import registry

    cfg = config(tmp_path, "experiment=r2c_houses", f"+sample.families.grid_house.sizes={sizes}")
    problems = registry()["sample_problems"]().validate_config(cfg)
    assert len(problems) == 1 and problems[0].startswith(f"family 'grid_house': {said}")
    assert registry()["sample_problems"]().validate_config(config(tmp_path, "experiment=r2c_houses")) == []
