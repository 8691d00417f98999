"""benchmarks/planners.py's IPC mode: which files it pairs, how it computes the ratios, and one real run."""

from __future__ import annotations

import json
import shutil

import pytest
from support.paths import BLOCKSWORLD, load_benchmark

bench = load_benchmark("planners")


def test_problems_pair_with_their_own_domain_file_or_the_shared_one_in_natural_order(tmp_path):
    for name in ("domain.pddl", "p10.pddl", "p2.pddl", "p1.pddl", "domain_p2.pddl"):
        (tmp_path / name).write_text("")
    pairs = bench.ipc_problems(tmp_path, 3)
    assert [(d.name, p.name) for d, p in pairs] == [
        ("domain.pddl", "p1.pddl"),
        ("domain_p2.pddl", "p2.pddl"),
        ("domain.pddl", "p10.pddl"),
    ]
    assert len(bench.ipc_problems(tmp_path, 1)) == 1


def test_a_folder_without_a_domain_file_is_a_clear_error(tmp_path):
    (tmp_path / "p01.pddl").write_text("")
    with pytest.raises(SystemExit, match="no domain.pddl and no domain_p01.pddl for p01.pddl"):
        bench.ipc_problems(tmp_path, 1)


def _run(problem, mode, seconds, raw=None, short=None, elim=0.5):
    status = "solved" if raw else "timeout"
    run = {"domain": "d", "problem": problem, "mode": mode, "status": status, "seconds": seconds}
    if raw:
        run.update(length_raw=raw, length=short, eliminate_seconds=elim)
    return run


def test_ratios_compare_the_problems_both_solved_and_count_a_failure_as_the_time_limit():
    runs = [
        _run("p1", "ff", 2.0, raw=30, short=20),
        _run("p2", "ff", 31.0),  # not solved: its time counts as the 10 s limit, its length not at all
        _run("p3", "ff", 4.0, raw=50, short=40),
        _run("p1", "lama-first", 1.0, raw=10, short=10, elim=0.0),
        _run("p2", "lama-first", 3.0, raw=12, short=12, elim=0.0),
        _run("p3", "lama-first", 2.0, raw=20, short=18, elim=0.0),
    ]
    rows = {r["mode"]: r for r in bench.ipc_rows(runs, timeout=10.0)}
    assert rows["ff"]["solved"] == 2 and rows["ff"]["length_ratio"] == pytest.approx(80 / 30)
    assert rows["ff+elim"]["length_ratio"] == pytest.approx(60 / 30)
    assert rows["lama-first+elim"]["length_ratio"] == pytest.approx(40 / 42)
    # Medians: ff raw (1.5, 10, 3.5) -> 3.5; ff+elim (2, 10, 4) -> 4; lama-first (1, 3, 2) -> 2.
    assert rows["ff"]["time_ratio"] == pytest.approx(3.5 / 2) and rows["ff+elim"]["time_ratio"] == pytest.approx(2)
    table = bench.ipc_table(list(rows.values()), 10.0, 3)
    assert "| d | ff | 2/3 | 3.5 | 40.0 | 2.67 | 1.75 |" in table


def test_a_small_real_run_prints_both_modes_with_and_without_elimination(tmp_path, capsys):
    folder = tmp_path / "bw"
    folder.mkdir()
    shutil.copy(BLOCKSWORLD / "domain.pddl", folder / "domain.pddl")
    shutil.copy(BLOCKSWORLD / "problems" / "p03.pddl", folder / "p03.pddl")
    out = tmp_path / "runs.json"
    args = ["--ipc", str(tmp_path), "--domains", "bw", "--problems", "1", "--timeout", "20", "--json", str(out)]
    assert bench.main(args) == 0
    table = capsys.readouterr().out
    for mode in ("ff", "ff+elim", "lama-first", "lama-first+elim"):
        assert f"| bw | {mode} | 1/1 |" in table
    runs = json.loads(out.read_text())
    assert {r["mode"] for r in runs} == {"ff", "lama-first"}
    assert all(r["length"] <= r["length_raw"] for r in runs)
    assert bench.main(["--render", str(out), "--timeout", "20", "--problems", "1"]) == 0
    assert capsys.readouterr().out == table
