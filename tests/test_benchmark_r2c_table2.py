"""benchmarks/r2c_table2.py: the ablation table read from each row's runs, mean and range over seeds, the paper's
figures beside them."""

from __future__ import annotations

import json

import pytest
from support.paths import load_benchmark


@pytest.fixture(scope="module")
def bench():
    return load_benchmark("r2c_table2")


def _results(root, run, sft, floor=(0.4, 0.4, 0.3, 0.3)):
    def split(values):
        return {
            "seen": {"success_rate": values[0], "goal_condition": values[1]},
            "unseen": {"success_rate": values[2], "goal_condition": values[3]},
        }

    models = {"sft": {"by_split": split(sft)}, "random": {"by_split": split(floor)}}
    path = root / run / "report" / "results.json"
    path.parent.mkdir(parents=True)
    path.write_text(json.dumps({"grid": {"models": models}}))


def test_each_row_is_its_experiments_seeds_with_the_range_and_the_papers_figures(bench, tmp_path):
    _results(tmp_path, "r2c_quickstart__seed_0", (0.70, 0.75, 0.60, 0.65))
    _results(tmp_path, "r2c_quickstart__seed_1", (0.80, 0.85, 0.50, 0.55))
    _results(tmp_path, "r2c_no_cotd__seed_0", (0.10, 0.10, 0.0, 0.0))
    text = bench.table(tmp_path, [0, 1])
    rows = {line.split(" | ")[0].strip("| "): line.split(" | ") for line in text.splitlines() if line.startswith("|")}
    goal = rows["+ GT Seg., GT Goal"]
    assert goal[1] == "`r2c_quickstart` sft" and goal[2] == "2"
    assert goal[3:7] == ["75.0 (70–80)", "80.0 (75–85)", "55.0 (50–60)", "60.0 (55–65)"]
    assert goal[7:11] == ["48.18", "55.13", "53.33", "58.18 |"]
    cot = rows["+ GT Seg., GT Goal, - CoT"]
    assert cot[2] == "1" and cot[3] == "10.0"  # one seed's run: no range
    assert rows["Base Model"][1] == "`r2c_quickstart` sft+hlp+noisy"
    assert rows["Base Model"][2] == "0" and rows["Base Model"][3] == "–"  # no such row in the runs: said, not invented
    assert (
        rows["random legal move (our floor)"][2] == "3" and rows["random legal move (our floor)"][3] == "40.0 (40–40)"
    )
