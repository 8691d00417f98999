"""benchmarks/scaling.py: the reader's side-by-side timing, the growth ratios and table from points, and (slow)
the whole chain twice at a tiny n."""

from __future__ import annotations

import pytest
from support.paths import load_benchmark


@pytest.fixture(scope="module")
def sc():
    return load_benchmark("scaling")


STAGES = ("sample_problems", "solve", "make_cot", "evaluate")


def _point(n: int, problems: int, seconds: float) -> dict:
    row = {
        p: {
            "seconds": seconds * f,
            "peak_mb": 100.0,
            "computed": 1,
            "reused": 0,
            "s_per_problem": seconds * f / problems,
        }
        for p, f in (("first", 1.0), ("rerun", 0.05))
    }
    return {"n": n, "problems": problems, "stages": {s: {**row, "rerun_share": 0.05} for s in STAGES}}


def test_the_reader_reads_every_line_beside_json_loads(sc):
    rows = sc.reader([10, 200])
    assert [r["lines"] for r in rows] == [10, 200]
    assert all(r["read_jsonl_s"] > 0 and r["json_loads_s"] > 0 for r in rows)
    assert "| 200 |" in sc.reader_table(rows)


def test_growth_is_seconds_per_problem_at_the_largest_n_over_the_smallest(sc):
    points = [_point(100, 90, 9.0), _point(1000, 900, 180.0)]  # 0.1 s a problem, then 0.2
    g = sc.growth(points)
    assert g["solve"]["first"] == pytest.approx(2.0) and g["make_cot"]["rerun"] == pytest.approx(2.0)
    assert sc.growth(points[:1]) == {}
    text = sc.table({"points": points, "growth": g})
    assert "| 1000 (900) | solve | 180.00 | 0.2000 |" in text and "| solve | 2.00 | 2.00 |" in text


def test_the_plot_is_written(sc, tmp_path):
    points = [_point(100, 90, 9.0), _point(1000, 900, 180.0)]
    sc.plot({"points": points, "families": ["bw_hard"], "workers": 2}, tmp_path / "s.png")
    assert (tmp_path / "s.png").stat().st_size > 1000


@pytest.mark.slow
def test_a_tiny_chain_runs_twice_and_the_rerun_reuses_its_work(sc):
    assert tuple(s for s, _ in sc.CHAIN) == STAGES
    point = sc.measure(20, ["bw_classic"], 1, ["planner.timeout=5"], timeout=600)  # 20: two held out
    assert point["problems"] > 0
    for stage, _ in sc.CHAIN:
        first, rerun = point["stages"][stage]["first"], point["stages"][stage]["rerun"]
        assert first["computed"] > 0 and rerun["computed"] == 0 and rerun["reused"] == first["computed"], stage
        assert first["peak_mb"] > 10 and first["s_per_problem"] > 0
