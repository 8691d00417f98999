"""No planner or worker outlives its caller, and no p2e-* folder is left behind (issue 13).

Each test starts a caller in a subprocess (its own TMPDIR, so other runs' folders are not ours to judge),
waits until the planner or pool worker is busy, kills the caller as `timeout`, Slurm or the OOM killer would,
and checks what is left a few seconds later.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import psutil
import pytest
from support.paths import REPO

from pipeline.planners import procgroup

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux only")

# Seconds for a caller to get busy (imports, parsing, translating: 4-7 s on a loaded 2-core machine; a
# wait, not a cost, when it is quicker), and for what it started to be gone once it is killed (it is
# immediate: no next write to a closed pipe, no CPU limit).
STARTUP, DEATH = 20, 3

# A planner call that runs far past the test: 40 blocks, optimal search, a minute's limit.
PLANNER_CALLER = textwrap.dedent("""
    import sys
    from pipeline.generators.blocksworld import random_problem
    from pipeline.pddl import parse_task
    from pipeline.planners import solve
    domain = open(sys.argv[2]).read()
    solve(parse_task(domain, random_problem(int(sys.argv[3]), 1)), mode=sys.argv[1], timeout=60)
""")

# A stage's pool: two workers, each busy for a minute.
POOL_CALLER = textwrap.dedent("""
    import time
    from pipeline.executor import LocalExecutor
    list(LocalExecutor(2).map(time.sleep, [60, 60, 60]))
""")

# What the busy planner looks like among the caller's descendants, per mode.
# lama is caught translating: the translator is the driver's child, out of reach of PR_SET_PDEATHSIG.
BUSY = {"pyperplan-optimal": "pyperplan_worker", "optimal": "bin/downward", "lama": "fast_downward.translate"}
BLOCKS = {"pyperplan-optimal": 14, "optimal": 40, "lama": 150}


def _start(tmp_path: Path, code: str, *args: str) -> subprocess.Popen:
    env = {**os.environ, "TMPDIR": str(tmp_path)}
    return subprocess.Popen(
        [sys.executable, "-c", code, *args], cwd=REPO, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE
    )


def _wait_for(predicate, seconds: float, what: str):
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.05)
    raise AssertionError(f"not within {seconds}s: {what}")


def _descendants(proc: subprocess.Popen) -> list[psutil.Process]:
    try:
        return psutil.Process(proc.pid).children(recursive=True)
    except psutil.NoSuchProcess:
        return []


def _busy(proc: subprocess.Popen, name: str) -> list[psutil.Process] | None:
    """The caller's descendants, once one of them is the busy planner (or worker)."""
    kids = _descendants(proc)
    for kid in kids:
        try:
            if name in " ".join(kid.cmdline()):
                return kids
        except psutil.Error:
            continue
    return None


def _alive(procs: list[psutil.Process]) -> list[psutil.Process]:
    left = []
    for p in procs:
        try:
            if p.is_running() and p.status() != psutil.STATUS_ZOMBIE:
                left.append(p)
        except psutil.NoSuchProcess:
            continue
    return left


def _folders(tmp_path: Path) -> list[Path]:
    return sorted(tmp_path.glob("p2e-*"))


def _kill_and_check(proc: subprocess.Popen, kids: list[psutil.Process], sig: int) -> None:
    proc.send_signal(sig)
    try:
        assert proc.wait(timeout=5) == -sig, proc.stderr.read().decode()[-2000:]
        # Death with the caller is immediate (pdeathsig, the watchdog): not at the next write, nor the CPU limit.
        _wait_for(lambda: not _alive(kids), DEATH, f"descendants to die: {_alive(kids)}")
    finally:
        for p in _alive(kids):  # never leave them to the rest of the suite
            p.kill()
        proc.kill()
        proc.wait()
        proc.stderr.close()


@pytest.mark.parametrize("mode", ["pyperplan-optimal", "optimal", "lama"])
def test_sigkill_of_the_caller_kills_its_planner_and_its_watchdog_removes_its_folder(tmp_path, mode):
    domain = str(REPO / "domains" / "blocksworld" / "domain.pddl")
    proc = _start(tmp_path, PLANNER_CALLER, mode, domain, str(BLOCKS[mode]))
    kids = _wait_for(lambda: _busy(proc, BUSY[mode]), STARTUP, f"{mode} to start searching")
    assert _folders(tmp_path)
    _kill_and_check(proc, kids, signal.SIGKILL)
    # A SIGKILLed caller cannot clean up: its watchdog does (and the next start's sweep would).
    _wait_for(lambda: not _folders(tmp_path), DEATH, "the caller's watchdog to remove its folder")


@pytest.mark.parametrize("mode", ["pyperplan-optimal", "optimal"])
def test_sigterm_of_the_caller_kills_its_planner_and_removes_its_folder(tmp_path, mode):
    domain = str(REPO / "domains" / "blocksworld" / "domain.pddl")
    proc = _start(tmp_path, PLANNER_CALLER, mode, domain, str(BLOCKS[mode]))
    kids = _wait_for(lambda: _busy(proc, BUSY[mode]), STARTUP, f"{mode} to start searching")
    _kill_and_check(proc, kids, signal.SIGTERM)  # exits as SIGTERM says, after cleaning up
    assert not _folders(tmp_path)


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM], ids=["SIGKILL", "SIGTERM"])
def test_a_killed_stage_leaves_no_pool_worker(tmp_path, sig):
    proc = _start(tmp_path, POOL_CALLER)
    kids = _wait_for(lambda: len(_descendants(proc)) >= 2 and _descendants(proc), STARTUP, "two pool workers")
    _kill_and_check(proc, kids, sig)


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM], ids=["SIGKILL", "SIGTERM"])
def test_a_killed_sample_problems_run_leaves_no_worker_planner_or_folder(tmp_path, sig):
    """The issue's case: its two pool workers were still drawing 8 minutes after the stage was killed."""
    env = {**os.environ, "TMPDIR": str(tmp_path)}
    cmd = [
        sys.executable,
        "-m",
        "pipeline",
        "stage=sample_problems",
        "run=t",
        f"outputs_dir={tmp_path / 'out'}",
        "families=[blocksworld]",
        "sample.n=400",
        "workers=2",
    ]
    proc = subprocess.Popen(cmd, cwd=REPO, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    # Mid-way: both workers forked and solving (a worker starts its watchdog with its first planner call).
    kids = _wait_for(lambda: len(_descendants(proc)) >= 3 and _busy(proc, "watchdog.py"), STARTUP, "workers solving")
    _kill_and_check(proc, kids, sig)
    _wait_for(lambda: not _folders(tmp_path), DEATH, "the workers' watchdogs to remove their folders")


# A caller with a planner folder (so a watchdog) that forks a child which outlives it, as a pool worker may.
FORKING_CALLER = textwrap.dedent("""
    import os, time
    from pipeline.planners.procgroup import TempDir
    TempDir("fd")
    if os.fork() == 0:
        time.sleep(60)
        os._exit(0)
    time.sleep(60)
""")


def test_a_forked_child_does_not_keep_its_parents_watchdog_waiting(tmp_path):
    proc = _start(tmp_path, FORKING_CALLER)
    kids = _wait_for(lambda: len(_descendants(proc)) >= 2 and _descendants(proc), STARTUP, "the watchdog and the fork")
    survivor = [k for k in kids if "watchdog.py" not in " ".join(k.cmdline())]
    try:
        proc.kill()
        proc.wait()
        _wait_for(lambda: not _folders(tmp_path), DEATH, "the watchdog to remove the folder while the fork lives")
    finally:
        for k in survivor:
            with contextlib.suppress(psutil.NoSuchProcess):
                k.kill()
        proc.stderr.close()


def test_a_folder_whose_owner_is_alive_is_kept(tmp_path):
    mine = tmp_path / f"p2e-fd-{os.getpid()}-x"
    mine.mkdir()
    legacy = tmp_path / "p2e-fd-abcdef"  # no pid in its name: whose it is cannot be told, so it stays
    legacy.mkdir()
    assert procgroup.sweep_stale(str(tmp_path)) == []
    assert mine.exists() and legacy.exists()


def test_the_first_planner_folder_of_a_process_sweeps_stale_ones(tmp_path, monkeypatch):
    dead = subprocess.Popen(["true"])
    dead.wait()
    stale = tmp_path / f"p2e-pyperplan-{dead.pid}-x"
    stale.mkdir()
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    monkeypatch.setattr(procgroup.tempfile, "tempdir", None)  # re-read TMPDIR
    monkeypatch.setattr(procgroup, "_swept_pid", None)
    with procgroup.TempDir("fd") as path:
        assert path.parent == tmp_path and str(os.getpid()) in path.name
        assert not stale.exists()
    assert not path.exists()


def test_a_planner_child_has_a_cpu_limit_of_its_own():
    r = procgroup.run_in_group(
        [sys.executable, "-c", "import resource; print(resource.getrlimit(resource.RLIMIT_CPU)[0])"], timeout=7.2
    )
    assert int(r.stdout) == 9  # whole seconds past the wall-clock limit


def test_an_orphaned_planner_stops_at_its_own_cpu_limit():
    """Whatever else fails, a planner child ends by itself: SIGXCPU at its CPU limit."""
    busy = subprocess.Popen(
        [sys.executable, "-c", "while True: pass"], preexec_fn=procgroup._child_setup(None, 1, os.getpid())
    )  # noqa: PLW1509
    try:
        assert busy.wait(timeout=6) == -signal.SIGXCPU
    finally:
        busy.kill()
        busy.wait()


def _ignores(pid: int, sig: int) -> bool:
    status = Path(f"/proc/{pid}/status").read_text()
    mask = int(next(line.split()[1] for line in status.splitlines() if line.startswith("SigIgn:")), 16)
    return bool(mask & (1 << (sig - 1)))


def test_the_watchdog_cleans_what_is_still_listed_at_end_of_file_and_ignores_sigterm(tmp_path):
    sleeper = subprocess.Popen(["sleep", "30"], start_new_session=True)
    listed, released = tmp_path / "listed", tmp_path / "released"
    listed.mkdir()
    released.mkdir()
    watchdog = subprocess.Popen(
        [sys.executable, "-I", "-S", str(Path(procgroup.__file__).with_name("watchdog.py"))],
        stdin=subprocess.PIPE,
        text=True,
    )
    try:
        watchdog.stdin.write(f"+G {sleeper.pid}\n+D {listed}\n+D {released}\n-D {released}\n")
        watchdog.stdin.flush()
        _wait_for(lambda: _ignores(watchdog.pid, signal.SIGTERM), STARTUP, "the watchdog to ignore SIGTERM")
        watchdog.send_signal(signal.SIGTERM)
        time.sleep(0.1)
        assert watchdog.poll() is None
        watchdog.stdin.close()  # the caller is gone
        assert watchdog.wait(timeout=DEATH) == 0
        assert sleeper.wait(timeout=DEATH) == -signal.SIGKILL
        assert not listed.exists() and released.exists()
    finally:
        sleeper.kill()
        sleeper.wait()
        watchdog.kill()
        watchdog.wait()


@pytest.mark.slow  # a CLI start (imports, config) and the signal: 5-10 s on a loaded machine
def test_sigterm_of_a_stage_says_what_ctrl_c_says_and_still_ends_as_sigterm(tmp_path):
    """`timeout`, Slurm and `docker stop` send SIGTERM: the run once ended with no word of what was kept."""
    from support.misbehaving_family import family

    out = tmp_path / "out"
    env = {**os.environ, "TMPDIR": str(tmp_path), "PYTHONPATH": str(REPO / "tests")}
    cmd = [
        sys.executable,
        "-m",
        "pipeline",
        "stage=sample_problems",
        "run=t",
        f"outputs_dir={out}",
        f"families=[{family(tmp_path, 'hangs')}]",  # busy in its generator until the signal comes
        "sample.generator_timeout=600",
        "workers=1",
    ]
    proc = subprocess.Popen(cmd, cwd=REPO, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    lock = out / "t" / "sample_problems" / ".lock"
    try:
        _wait_for(lock.exists, STARTUP, "the stage to start")
        time.sleep(0.5)  # into the generator
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=10)
    finally:
        proc.kill()
        proc.wait()
    assert proc.returncode == -signal.SIGTERM, err[-2000:]  # a shell sees 143, as for a plain SIGTERM
    assert "terminated (SIGTERM): finished records are kept; rerun the same command to resume" in err, err[-2000:]
    assert "Traceback" not in err
    assert not lock.exists()  # unwound: the lock is released for the rerun
