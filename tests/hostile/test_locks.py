"""One run of a stage per stage folder: a second is exit 2 naming the pid, and force=true never wipes a
folder another process is running in; a folder that cannot be written is exit 2 before any work."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

import pytest
from support.pipeline_run import config
from support.unprivileged import raised_as_nobody, shared_tmp

from pipeline import runner
from pipeline.errors import OutputLocationError, StageRunning
from pipeline.lock import LOCK_FILE, stage_lock

COUNT = ("plugins=[support.stages]", "stage=count", "+count.n=4", "+count.power=2", "run=demo")

HOLD = """
import sys, time
from pathlib import Path
from pipeline.lock import stage_lock
with stage_lock(Path(sys.argv[1]), "count", "demo"):
    print("held", flush=True)
    time.sleep(60)
"""


@pytest.fixture
def holder(tmp_path):
    """Another process holding the lock of <tmp>/demo/count."""
    stage_dir = tmp_path / "demo" / "count"
    proc = subprocess.Popen([sys.executable, "-c", HOLD, str(stage_dir)], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "held"
        yield proc
    finally:
        proc.kill()
        proc.wait()


def test_a_second_run_of_a_running_stage_is_refused_naming_the_pid(tmp_path, holder):
    with pytest.raises(StageRunning, match=f"stage count of run demo is running \\(pid {holder.pid}\\)"):
        runner.run(config(tmp_path, *COUNT))
    assert not (tmp_path / "demo" / "count" / "squares.jsonl").exists()


def test_force_does_not_wipe_a_folder_another_run_works_in(tmp_path, holder):
    work = tmp_path / "demo" / "count" / "cache.jsonl"
    work.write_text("in progress\n")
    with pytest.raises(StageRunning):
        runner.run(config(tmp_path, *COUNT, "force=true"))
    assert work.read_text() == "in progress\n"


def test_the_lock_is_released_when_the_stage_ends_or_its_holder_dies(tmp_path, holder):
    holder.kill()  # SIGKILL: the kernel drops the lock
    holder.wait()
    manifest = runner.run(config(tmp_path, *COUNT))[-1]
    assert manifest["counts"]["kept"] == 2
    again = runner.run(config(tmp_path, *COUNT, "force=true"))[-1]  # force keeps the lock file, wipes the rest
    assert again["counts"]["computed"] == 4
    stage_dir = tmp_path / "demo" / "count"
    assert not (stage_dir / LOCK_FILE).exists()  # a finished folder holds only the stage's files
    with stage_lock(stage_dir, "count", "demo"):  # free after the run
        assert (stage_dir / LOCK_FILE).read_text().strip() == str(os.getpid())


def test_a_stage_folder_that_is_a_file_is_exit_2_before_any_work(tmp_path):
    (tmp_path / "demo").mkdir()
    (tmp_path / "demo" / "count").write_text("")
    with pytest.raises(OutputLocationError, match=f"the stage folder {tmp_path / 'demo' / 'count'} is a file"):
        runner.run(config(tmp_path, *COUNT))


def test_a_read_only_stage_folder_is_exit_2_naming_it():
    out = shared_tmp()
    stage_dir = out / "demo" / "count"
    stage_dir.mkdir(parents=True)
    (out / "demo").chmod(0o777)
    stage_dir.chmod(0o555)
    cfg = config(out, *COUNT)
    try:
        raised = raised_as_nobody(lambda: runner.run(cfg))
        assert raised is not None and raised[0] == "OutputLocationError", raised
        assert raised[1].startswith(f"the stage folder {stage_dir} is not writable"), raised
        assert list(stage_dir.iterdir()) == []  # refused before any work
    finally:
        shutil.rmtree(out)


def _hold(stage_dir) -> subprocess.Popen:
    proc = subprocess.Popen([sys.executable, "-c", HOLD, str(stage_dir)], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "held"
    return proc


def test_a_stage_does_not_start_while_a_stage_of_the_run_it_reads_or_that_reads_it_runs(tmp_path):
    """The issue's case: sample_problems force=true while solve ran wiped the solutions solve was writing."""
    runner.run(config(tmp_path, *COUNT))
    work = tmp_path / "demo" / "count" / "squares.jsonl"
    before = work.read_text()
    downstream = _hold(tmp_path / "demo" / "after_count")  # after_count reads count: it is running
    try:
        expected = (
            f"stage after_count of run demo is running \\(pid {downstream.pid}\\), and it reads what stage count writes"
        )
        with pytest.raises(StageRunning, match=expected) as raised:
            runner.run(config(tmp_path, *COUNT, "force=true"))
        assert raised.value.exit_code == 2
        assert work.read_text() == before  # nothing wiped under the reader
    finally:
        downstream.kill()
        downstream.wait()
    upstream = _hold(tmp_path / "demo" / "count")  # and the other way: count rewriting what after_count reads
    try:
        with pytest.raises(StageRunning, match=f"stage count of run demo is running \\(pid {upstream.pid}\\), and "):
            runner.run(config(tmp_path, *COUNT, "stage=after_count"))
        assert not (tmp_path / "demo" / "after_count" / "summary.json").exists()
    finally:
        upstream.kill()
        upstream.wait()
    sibling = _hold(tmp_path / "demo" / "peek")  # reads count too, but neither reads the other: both may run
    try:
        assert runner.run(config(tmp_path, *COUNT, "stage=after_count"))[-1]["stage"] == "after_count"
    finally:
        sibling.kill()
        sibling.wait()
