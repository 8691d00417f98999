"""The stage runner through the real command line, with stages registered only by the tests."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from support.paths import TESTS


def pipeline(tmp_path: Path, *overrides: str, env: dict | None = None):
    full_env = {**os.environ, "PYTHONPATH": str(TESTS), **(env or {})}
    return subprocess.run(
        [sys.executable, "-m", "pipeline", "plugins=[support.stages]", f"outputs_dir={tmp_path / 'out'}", *overrides],
        capture_output=True,
        text=True,
        check=False,
        cwd=tmp_path,
        env=full_env,
        timeout=120,
    )


COUNT = ("stage=count", "+count.n=6", "+count.power=2", "workers=1")


def records(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_stage_writes_records_rejects_and_manifest_last(tmp_path):
    r = pipeline(tmp_path, *COUNT, "run=demo")
    assert r.returncode == 0, r.stderr
    stage = tmp_path / "out" / "demo" / "count"
    kept = records(stage / "squares.jsonl")
    assert [x["result"] for x in kept] == [0, 4, 16]
    rejected = records(stage / "rejected.jsonl")
    assert [x["info"]["value"] for x in rejected] == [1, 3, 5]
    assert all(x["reason"] == "other" and x["detail"] == "odd number" and x["key"] for x in rejected)
    manifest = json.loads((stage / "manifest.json").read_text())
    assert manifest["counts"] == {
        "computed": 6,
        "reused": 0,
        "transient": 0,
        "kept": 3,
        "rejected": 3,
        "rejected_by_reason": {"other": 3},
    }
    assert manifest["outputs"] == {"squares": "squares.jsonl"}
    assert manifest["config"] == {"count": {"n": 6, "power": 2}} and len(manifest["config_hash"]) == 64
    assert manifest["versions"]["unified-planning"] and manifest["timings"]["seconds"] >= 0
    # The manifest is the last file written.
    newest = max(stage.iterdir(), key=lambda p: p.stat().st_mtime_ns)
    assert newest.name == "manifest.json"


def test_no_litter_outside_the_run_folder(tmp_path):
    pipeline(tmp_path, *COUNT, "run=demo")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["demo"]
    assert sorted(p.name for p in (tmp_path / "out" / "demo").iterdir()) == [".hydra", "count", "pipeline.log"]


def test_rerun_skips_done_work_and_interrupted_run_resumes(tmp_path):
    log = tmp_path / "computed.txt"
    crashed = pipeline(tmp_path, *COUNT, "run=demo", env={"COUNT_CRASH_AT": "3", "COUNT_LOG": str(log)})
    assert crashed.returncode == 130 and "rerun the same command to resume" in crashed.stderr
    stage = tmp_path / "out" / "demo" / "count"
    assert not (stage / "manifest.json").exists()
    assert len(records(stage / "cache.jsonl")) == 3  # 0, 1 and 2 finished before the crash
    log.unlink()
    resumed = pipeline(tmp_path, *COUNT, "run=demo", env={"COUNT_LOG": str(log)})
    assert resumed.returncode == 0
    assert log.read_text() == "3 4 5 "
    log.unlink()
    again = pipeline(tmp_path, *COUNT, "run=demo", env={"COUNT_LOG": str(log)})
    assert again.returncode == 0 and not log.exists()
    assert json.loads((stage / "manifest.json").read_text())["counts"]["reused"] == 6
    forced = pipeline(tmp_path, *COUNT, "run=demo", "force=true", env={"COUNT_LOG": str(log)})
    assert forced.returncode == 0 and log.read_text() == "0 1 2 3 4 5 "


def test_truncated_last_line_is_dropped_on_resume(tmp_path):
    pipeline(tmp_path, *COUNT, "run=demo", env={"COUNT_CRASH_AT": "3"})
    path = tmp_path / "out" / "demo" / "count" / "cache.jsonl"
    path.write_text(path.read_text() + '{"key": "cut sho')
    r = pipeline(tmp_path, *COUNT, "run=demo")
    assert r.returncode == 0
    out = tmp_path / "out" / "demo" / "count" / "squares.jsonl"
    assert [x["result"] for x in records(out)] == [0, 4, 16]
    assert len(records(path)) == 6


def test_changed_parameters_drop_stale_records(tmp_path):
    pipeline(tmp_path, *COUNT, "run=demo")
    pipeline(tmp_path, "stage=count", "+count.n=6", "+count.power=3", "run=demo")
    stage = tmp_path / "out" / "demo" / "count"
    assert [x["result"] for x in records(stage / "squares.jsonl")] == [0, 8, 64]
    assert len(records(stage / "cache.jsonl")) == 6  # the power=2 outcomes are gone


def test_one_and_two_workers_give_the_same_outputs(tmp_path):
    one = pipeline(tmp_path, "stage=count", "+count.n=9", "+count.power=2", "run=one", "workers=1")
    two = pipeline(tmp_path, "stage=count", "+count.n=9", "+count.power=2", "run=two", "workers=2")
    assert one.returncode == two.returncode == 0
    for name in ("squares.jsonl", "rejected.jsonl", "cache.jsonl"):
        assert (tmp_path / "out/one/count" / name).read_text() == (tmp_path / "out/two/count" / name).read_text()


def test_reading_an_undeclared_output_or_stage_is_refused(tmp_path):
    pipeline(tmp_path, *COUNT, "run=x")
    r = pipeline(tmp_path, "stage=peek", "run=x", env={"PEEK": "count:nothing"})
    assert r.returncode == 2 and "declares no output 'nothing'" in r.stderr and "squares" in r.stderr
    r = pipeline(tmp_path, "stage=peek", "run=x", env={"PEEK": "after_count:summary"})
    assert r.returncode == 2 and "is not among its upstream stages" in r.stderr
    r = pipeline(tmp_path, "stage=peek", "run=x", env={"PEEK": "count:squares"})
    assert r.returncode == 0, r.stderr


def test_unknown_stage_lists_valid_ones(tmp_path):
    r = pipeline(tmp_path, "stage=nope")
    assert r.returncode == 2 and "unknown stage 'nope'" in r.stderr
    assert "count" in r.stderr and "after_count" in r.stderr and "Traceback" not in r.stderr


def test_missing_upstream_names_the_stage_to_run(tmp_path):
    r = pipeline(tmp_path, "stage=after_count", "run=x")
    assert r.returncode == 2
    assert "python -m pipeline stage=count run=x" in r.stderr and "Traceback" not in r.stderr


def test_upstream_then_downstream(tmp_path):
    pipeline(tmp_path, *COUNT, "run=x")
    r = pipeline(tmp_path, "stage=after_count", "run=x")
    assert r.returncode == 0
    m = json.loads((tmp_path / "out" / "x" / "after_count" / "manifest.json").read_text())
    assert set(m["upstream"]) == {"count"} and m["summary"] == {"upstream_records": 3}


def test_invalid_config_reports_every_problem(tmp_path):
    r = pipeline(tmp_path, "stage=count", "+count.n=-1", "workers=0", "families=[nope]", "planner.timeout=0", "run=x")
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "5 problem(s)" in r.stderr
    for fragment in ("count.n=-1", "count.power", "workers=0", "family 'nope'", "planner.timeout=0"):
        assert fragment in r.stderr


def test_unknown_key_is_bad_input(tmp_path):
    r = pipeline(tmp_path, "stage=count", "nosuchkey=1")
    assert r.returncode == 2 and "nosuchkey" in r.stderr and "Traceback" not in r.stderr


def test_stage_failure_exits_1(tmp_path):
    pipeline(tmp_path, *COUNT, "run=x")
    r = pipeline(tmp_path, "stage=after_count", "run=x", env={"AFTER_COUNT_FAIL": "1"})
    assert r.returncode == 1 and "every input failed" in r.stderr


def test_stage_all_skips_complete_stages(tmp_path):
    chain = "stages=[count,after_count]"
    first = pipeline(tmp_path, "stage=all", chain, "+count.n=3", "+count.power=1", "run=x")
    assert first.returncode == 0 and "timings:" in first.stderr
    second = pipeline(tmp_path, "stage=all", chain, "+count.n=3", "+count.power=1", "run=x")
    assert "stage count: complete, skipped" in second.stderr
    assert "stage after_count: complete, skipped" in second.stderr
