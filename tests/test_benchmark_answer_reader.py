"""benchmarks/answer_reader.py: agreement with PlanBench's verdicts, on the sample in tests/fixtures/planbench."""

from __future__ import annotations

import json

import pytest
from support.paths import FIXTURES, load_benchmark


@pytest.fixture(scope="module")
def bench():
    return load_benchmark("answer_reader")


@pytest.mark.slow
def test_the_table_counts_each_results_file_and_the_total(bench, tmp_path, capsys):
    out = tmp_path / "agree.json"
    assert bench.main([str(FIXTURES / "planbench"), "--json", str(out)]) == 0
    report = json.loads(out.read_text())
    total = report["table"][-1]
    assert total["results"] == "total" and total["answers"] == 30 and total["planbench_valid"] == 21
    assert total["lenient_agree"] == 28 and total["strict_agree"] < 20
    assert sum(r["answers"] for r in report["table"][:-1]) == 30
    # The two answers that state the plan twice, in words first: the reader keeps those words as failed steps.
    assert sorted(d["instance"] for d in report["lenient_disagreements"]) == [48, 98]
    assert "28 ( 93.3%)" in capsys.readouterr().out


def test_a_folder_without_planbench_results_is_exit_2_saying_what_was_expected(bench, tmp_path, capsys):
    assert bench.main([str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "no results/ and instances/" in err and "PlanBench" in err and len(err.strip().splitlines()) == 1
