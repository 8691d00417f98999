"""Run a planner command in its own process group, with a time and a memory limit.

Fast Downward's driver is a Python process that starts the translator and the
search binary as children. Killing only the driver leaves the search running,
so every planner call gets a new session (its own process group) and, on
timeout, the whole group is killed.
"""

from __future__ import annotations

import contextlib
import os
import resource
import signal
import subprocess
import time
from dataclasses import dataclass


@dataclass
class ProcResult:
    returncode: int | None  # None when killed for running past the timeout
    stdout: str
    stderr: str
    seconds: float
    timed_out: bool
    pgid: int


def _limit_memory(memory_mb: int | None):
    def setup():  # runs in the child between fork and exec
        os.setsid()
        if memory_mb:
            limit = memory_mb * 1024 * 1024
            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    return setup


def kill_group(pgid: int) -> None:
    """SIGKILL every process of the group; a group that is already gone is fine."""
    try:
        os.killpg(pgid, signal.SIGKILL)
    except ProcessLookupError:
        pass


def run_in_group(
    cmd: list[str],
    timeout: float,
    memory_mb: int | None = None,
    cwd: str | None = None,
    env: dict[str, str] | None = None,
    stdin_path: str | None = None,
) -> ProcResult:
    start = time.monotonic()
    with open(stdin_path, "rb") if stdin_path else contextlib.nullcontext(subprocess.DEVNULL) as stdin:
        # The group and the memory limit must be set between fork and exec, which only preexec_fn does;
        # it calls setsid and setrlimit alone, taking no lock another thread of the parent could hold.
        proc = subprocess.Popen(
            cmd,
            stdin=stdin,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            cwd=cwd,
            env=env,
            preexec_fn=_limit_memory(memory_mb),  # noqa: PLW1509
        )
    pgid = proc.pid  # setsid() made the child the leader of a new group with its own pid
    timed_out = False
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        timed_out = True
        kill_group(pgid)
        out, err = proc.communicate()
    except BaseException:  # KeyboardInterrupt included: never leave a planner behind
        kill_group(pgid)
        proc.wait()
        raise
    finally:
        # Children that outlived a normally exiting leader are killed too.
        kill_group(pgid)
    return ProcResult(
        returncode=None if timed_out else proc.returncode,
        stdout=out or "",
        stderr=err or "",
        seconds=time.monotonic() - start,
        timed_out=timed_out,
        pgid=pgid,
    )
