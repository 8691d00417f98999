"""executor=ray (pipeline/executor.py's RayExecutor) on a local Ray: the same records as executor=local, results in
payload order and streamed, bounded submission, and a worker killed mid-stage retried with no record lost or
duplicated. Needs the ray extra (pip install -e '.[ray]'); CI, without it, skips this file."""

from __future__ import annotations

import json
import os
import signal
import time
from pathlib import Path

import pytest

ray = pytest.importorskip("ray")

from support.paths import TESTS  # noqa: E402 (after importorskip: without ray the file is skipped)
from support.pipeline_run import run_stage  # noqa: E402

from pipeline.executor import RayExecutor, make_executor  # noqa: E402


@pytest.fixture(scope="module", autouse=True)
def local_ray():
    """One local Ray for the whole file (starting one costs seconds); RayExecutor joins it. Its workers import
    this file's functions and the test stage's by name, so tests/ is on their path (a plugin's module must be
    importable on the workers, as on a cluster)."""
    started = not ray.is_initialized()
    if started:
        path = os.pathsep.join(p for p in (str(TESTS), os.environ.get("PYTHONPATH")) if p)
        ray.init(
            num_cpus=2, include_dashboard=False, log_to_driver=False, runtime_env={"env_vars": {"PYTHONPATH": path}}
        )
    yield
    if started:
        ray.shutdown()


# ---- per-item functions: module-level, as a stage's are -------------------------------------------------------


def square_after(payload: tuple[int, float]) -> int:
    i, delay = payload
    time.sleep(delay)
    return i * i


def first_fast_second_waits(payload: tuple[int, str]) -> tuple[int, bool]:
    """Item 0 returns at once; item 1 waits (at most 30 s) for a file the test writes after it got item 0."""
    i, gate = payload
    if i == 1:
        deadline = time.monotonic() + 30
        while not Path(gate).exists():
            if time.monotonic() > deadline:
                return i, False
            time.sleep(0.02)
    return i, True


def running_alongside(payload: tuple[int, str]) -> int:
    """How many other tasks had started and not ended when this one started."""
    i, folder = payload
    d = Path(folder)
    others = {p.name.split("-")[1] for p in d.glob("start-*")} - {p.name.split("-")[1] for p in d.glob("end-*")}
    (d / f"start-{i}").touch()
    time.sleep(0.15)
    (d / f"end-{i}").touch()
    return len(others)


def die_once(payload: tuple[int, str]) -> int:
    i, folder = payload
    marker = Path(folder) / f"killed-{i}"
    if i == 2 and not marker.exists():
        marker.touch()
        os.kill(os.getpid(), signal.SIGKILL)  # what a lost worker or node looks like to Ray
    return i * 10


def fails(i: int) -> int:
    if i == 3:
        raise ValueError(f"bad item {i}")
    return i


# ---- the executor -------------------------------------------------------------------------------------------


def test_results_come_in_payload_order_whatever_finishes_first():
    ex = RayExecutor(max_in_flight=4)
    delays = [0.3, 0.0, 0.2, 0.0, 0.1, 0.0, 0.25, 0.05]  # later items finish before earlier ones
    try:
        assert list(ex.map(square_after, list(enumerate(delays)))) == [i * i for i in range(len(delays))]
        assert list(ex.map(square_after, list(enumerate(delays)), chunksize=3)) == [i * i for i in range(8)]
        assert list(ex.map(square_after, [])) == []
    finally:
        ex.close()


def test_a_result_is_yielded_while_later_items_still_run(tmp_path):
    gate = tmp_path / "gate"
    results = RayExecutor(max_in_flight=2).map(first_fast_second_waits, [(0, str(gate)), (1, str(gate))])
    assert next(results) == (0, True)  # streamed: item 1 is still waiting for the gate
    gate.touch()
    assert list(results) == [(1, True)]  # it saw the gate, so it was still running when item 0 came back


def test_submission_is_bounded_by_max_in_flight(tmp_path):
    payloads = [(i, str(tmp_path)) for i in range(5)]
    assert list(RayExecutor(max_in_flight=1).map(running_alongside, payloads)) == [0] * 5
    again = tmp_path / "two"
    again.mkdir()
    # The check above can fail: with two in flight on two CPUs, tasks do overlap.
    assert max(RayExecutor(max_in_flight=2).map(running_alongside, [(i, str(again)) for i in range(6)])) >= 1


def test_a_killed_worker_is_retried_and_every_result_comes_once(tmp_path):
    payloads = [(i, str(tmp_path)) for i in range(6)]
    assert list(RayExecutor(max_retries=3).map(die_once, payloads)) == [0, 10, 20, 30, 40, 50]
    assert (tmp_path / "killed-2").exists()  # the worker did die once


def test_a_task_that_keeps_losing_its_worker_fails_the_map(tmp_path):
    with pytest.raises(ray.exceptions.RayError):
        list(RayExecutor(max_retries=0).map(die_once, [(i, str(tmp_path)) for i in range(4)]))


def test_the_functions_own_exception_is_raised_as_itself():
    with pytest.raises(ValueError, match="bad item 3") as info:
        list(RayExecutor().map(fails, list(range(6))))
    assert type(info.value) is ValueError  # as the local executor raises it, not Ray's wrapper


def test_close_cancels_an_abandoned_map():
    ex = RayExecutor(max_in_flight=2)
    results = ex.map(square_after, [(0, 0.0), (1, 20.0), (2, 20.0)])
    assert next(results) == 0
    start = time.monotonic()
    ex.close()
    assert time.monotonic() - start < 10
    with pytest.raises(StopIteration):
        next(results)


def test_make_executor_builds_ray_from_the_config(tmp_path):
    from support.pipeline_run import config

    ex = make_executor(
        config(
            tmp_path,
            "executor=ray",
            "executor.max_in_flight=7",
            "executor.max_retries=1",
            "executor.runtime_env={env_vars: {A: '1'}}",
        )
    )
    assert isinstance(ex, RayExecutor)
    assert (ex.max_in_flight, ex.max_retries, ex.runtime_env) == (7, 1, {"env_vars": {"A": "1"}})


# ---- whole stages -------------------------------------------------------------------------------------------


def _lines(path: Path, drop: tuple[str, ...] = ()) -> list[dict]:
    rows = [json.loads(x) for x in path.read_text().splitlines()]
    return [{k: v for k, v in r.items() if k not in drop} for r in rows]


@pytest.mark.slow
def test_sample_problems_and_solve_give_the_same_records_with_ray_and_local(tmp_path):
    common = ("families=[bw_classic]", "sample.n=12", "workers=2")
    for kind in ("local", "ray"):
        out = tmp_path / kind
        run_stage(out, "stage=sample_problems", f"executor={kind}", *common)
        run_stage(out, "stage=solve", f"executor={kind}", *common)
    local, on_ray = tmp_path / "local" / "default", tmp_path / "ray" / "default"
    for name in ("problems.jsonl", "rejected.jsonl"):
        assert (local / "sample_problems" / name).read_bytes() == (on_ray / "sample_problems" / name).read_bytes()
    assert (local / "solve" / "rejected.jsonl").read_bytes() == (on_ray / "solve" / "rejected.jsonl").read_bytes()
    # A solution records the planner's wall time, which no two runs share; everything else is the same.
    solutions = _lines(local / "solve" / "solutions.jsonl", drop=("seconds",))
    assert solutions and solutions == _lines(on_ray / "solve" / "solutions.jsonl", drop=("seconds",))
    manifests = [json.loads((d / "solve" / "manifest.json").read_text()) for d in (local, on_ray)]
    assert manifests[0]["config_hash"] == manifests[1]["config_hash"]  # the executor is not hashed


def test_a_worker_killed_mid_stage_loses_no_record_and_duplicates_none(tmp_path):
    marker = tmp_path / "markers"
    marker.mkdir()
    manifest = run_stage(
        tmp_path,
        "plugins=[support.ray_stage]",
        "stage=killcount",
        "executor=ray",
        "+killcount.n=6",
        "+killcount.kill_at=3",
        f"+killcount.marker_dir={marker}",
    )
    assert (marker / "killed-3").exists()
    stage = tmp_path / "default" / "killcount"
    assert [r["value"] for r in _lines(stage / "squares.jsonl")] == list(range(6))
    assert [r["result"] for r in _lines(stage / "squares.jsonl")] == [i * i for i in range(6)]
    cached = [r["key"] for r in _lines(stage / "cache.jsonl")]
    assert len(cached) == len(set(cached)) == 6
    assert manifest["counts"]["computed"] == 6
    assert sorted(int(p.name.split("-")[1]) for p in marker.glob("computed-*")) == list(range(6))  # each once
