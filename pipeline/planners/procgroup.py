"""Run a planner command in its own process group, with a time and a memory limit.

Fast Downward's driver is a Python process that starts the translator and the
search binary as children. Killing only the driver leaves the search running,
so every planner call gets a new session (its own process group) and, on
timeout, the whole group is killed.

No planner outlives its caller, however the caller ends:

- a watchdog process (``watchdog.py``) kills the planner groups and removes the
  folders of a caller that died, SIGKILL included (grandchildren such as Fast
  Downward's translator are out of reach of the next point);
- each child gets a CPU-time limit of its own (``RLIMIT_CPU``, inherited by
  its children), so even an orphan stops when its time is up;
- on Linux each child is killed when its caller dies (``PR_SET_PDEATHSIG``),
  SIGKILL of the caller included;
- SIGTERM (``timeout``, Slurm, ``docker stop``) in the caller kills every live
  planner group and removes the planners' temporary folders, then ends the
  caller as SIGTERM would have;
- the planners' temporary folders (``p2e-<kind>-<pid>-*``) are removed on every
  exit path, and folders left by a caller that was SIGKILLed (whose pid is
  gone) are swept when the next planner folder is made.
"""

from __future__ import annotations

import atexit
import contextlib
import ctypes
import math
import os
import re
import resource
import secrets
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path


@dataclass
class ProcResult:
    returncode: int | None  # None when killed for running past the timeout
    stdout: str
    stderr: str
    seconds: float
    timed_out: bool
    pgid: int


# ---- death with the parent ---------------------------------------------------------------------------------

_PR_SET_PDEATHSIG = 1  # from <linux/prctl.h>
# Loaded once in the parent: the child, between fork and exec, only calls it.
_LIBC = ctypes.CDLL(None, use_errno=True) if sys.platform.startswith("linux") else None


def die_with_parent(parent_pid: int, sig: int = signal.SIGKILL) -> None:
    """Have the kernel send ``sig`` to this process when its parent dies (Linux; elsewhere a no-op).

    The parent may already have died before this ran (the request then never fires): in that case exit now.
    The signal follows the death of the parent *thread* that forked us; every caller here forks from the
    thread that waits for the child, so the two end together.
    """
    if _LIBC is not None:
        _LIBC.prctl(_PR_SET_PDEATHSIG, int(sig), 0, 0, 0)
    if os.getppid() != parent_pid:
        os._exit(1)


def _cpu_limit(timeout: float) -> int | None:
    """Whole CPU seconds a child may use: past the wall-clock limit, so it only stops an orphan."""
    if not math.isfinite(timeout):
        return None
    return math.ceil(timeout) + 1


def _child_setup(memory_mb: int | None, cpu_seconds: int | None, parent_pid: int):
    def setup():  # runs in the child between fork and exec
        os.setsid()
        die_with_parent(parent_pid)
        if memory_mb:
            limit = memory_mb * 1024 * 1024
            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        if cpu_seconds is not None:
            # SIGXCPU at the soft limit (it ends Python and Fast Downward alike), and no core file. The hard
            # limit stays as it is: Fast Downward's driver sets its own (T, T+1) on its children, which a
            # lowered hard limit would refuse, and a batch system's hard limit cannot be raised anyway.
            _, hard = resource.getrlimit(resource.RLIMIT_CPU)
            soft = cpu_seconds if hard == resource.RLIM_INFINITY else min(cpu_seconds, hard)
            resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
            resource.setrlimit(resource.RLIMIT_CPU, (soft, hard))

    return setup


# ---- what this process has running, for its SIGTERM handler and exit ----------------------------------------

_live_groups: set[int] = set()
_temp_dirs: set[str] = set()
_handler_pid: int | None = None  # the process whose SIGTERM handler is ours
_swept_pid: int | None = None  # the process that has swept stale folders
_watchdog: subprocess.Popen | None = None  # this process's watchdog (see watchdog.py), started on first use
_watchdog_pid: int | None = None  # the process that started it
_inherited: list[subprocess.Popen] = []  # a parent's watchdog, as a forked child holds it (its pipe closed)


def _forget_after_fork() -> None:
    # A forked child (a pool worker) owns none of its parent's planners or folders; and it must not hold the
    # parent's watchdog pipe open, or that watchdog would not see its caller die.
    global _watchdog
    _live_groups.clear()
    _temp_dirs.clear()
    if _watchdog is not None:
        # Close this process's copy of the pipe by its number: the file object's lock may be held by another
        # thread of the parent. The object is kept, never closed, so it cannot close a reused number later.
        with contextlib.suppress(OSError):
            os.close(_watchdog.stdin.fileno())
        _inherited.append(_watchdog)
        _watchdog = None


def _tell_watchdog(line: str) -> None:
    """Tell this process's watchdog what to clean up if we die; without one we still have pdeathsig and the sweep."""
    global _watchdog, _watchdog_pid
    if _watchdog_pid != os.getpid():
        _watchdog_pid = os.getpid()  # one try per process: a watchdog that cannot start is not retried per call
        # Its own session: Ctrl-C and `timeout` signal our group, and the watchdog must outlast us.
        # -I keeps this folder (it has a types.py) off its sys.path; -S skips site-packages: a fast start.
        try:
            _watchdog = subprocess.Popen(
                [sys.executable, "-I", "-S", str(Path(__file__).with_name("watchdog.py"))],
                stdin=subprocess.PIPE,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                start_new_session=True,
                text=True,
                bufsize=1,
            )
        except OSError:  # no process to spare: the planner still runs, with pdeathsig, its CPU limit and the sweep
            _watchdog = None
    if _watchdog is None:
        return
    try:
        _watchdog.stdin.write(line + "\n")
    except OSError:  # it died: pdeathsig, the CPU limit and the sweep remain
        _watchdog = None


os.register_at_fork(after_in_child=_forget_after_fork)


def kill_group(pgid: int) -> None:
    """SIGKILL every process of the group; a group that is already gone is fine."""
    with contextlib.suppress(ProcessLookupError):
        os.killpg(pgid, signal.SIGKILL)


def _clean_up() -> None:
    for pgid in list(_live_groups):
        kill_group(pgid)
    for path in list(_temp_dirs):
        shutil.rmtree(path, ignore_errors=True)
        _temp_dirs.discard(path)


atexit.register(_clean_up)


def _install_sigterm_handler() -> None:
    """Once per process, from its main thread (only it may): SIGTERM kills our planners first."""
    global _handler_pid
    if _handler_pid == os.getpid() or threading.current_thread() is not threading.main_thread():
        return
    _handler_pid = os.getpid()
    previous = signal.getsignal(signal.SIGTERM)

    def on_sigterm(signum, frame):
        _clean_up()
        if callable(previous):
            previous(signum, frame)
            return
        if previous == signal.SIG_IGN:
            return
        # End as the signal says: the caller's parent sees "killed by SIGTERM", not an exit code we made up.
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        os.kill(os.getpid(), signal.SIGTERM)

    signal.signal(signal.SIGTERM, on_sigterm)


# ---- temporary folders ---------------------------------------------------------------------------------------

_FOLDER = re.compile(r"^p2e-[A-Za-z0-9]+-(\d+)-")


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process: alive, and its folder is not ours to remove
        return True
    return True


def sweep_stale(root: str | None = None) -> list[Path]:
    """Remove planner folders whose owner process is gone (it was SIGKILLed); returns what was removed."""
    removed = []
    for path in Path(root or tempfile.gettempdir()).glob("p2e-*"):
        m = _FOLDER.match(path.name)
        if m and int(m.group(1)) != os.getpid() and not _alive(int(m.group(1))) and path.is_dir():
            shutil.rmtree(path, ignore_errors=True)
            removed.append(path)
    return removed


def _make_folder(root: Path, prefix: str) -> Path:
    """A new private folder, the watchdog told of it *before* it exists: a kill in between leaves nothing."""
    while True:
        path = root / f"{prefix}{secrets.token_hex(4)}"
        _temp_dirs.add(str(path))
        _tell_watchdog(f"+D {path}")
        try:
            path.mkdir(mode=0o700)
            return path
        except FileExistsError:  # someone else's: never ours to remove
            _temp_dirs.discard(str(path))
            _tell_watchdog(f"-D {path}")


class TempDir:
    """A planner's folder ``p2e-<kind>-<pid>-*``: removed by ``cleanup``, at exit, or on SIGTERM."""

    def __init__(self, kind: str):
        global _swept_pid
        if _swept_pid != os.getpid():
            _swept_pid = os.getpid()
            sweep_stale()
        _install_sigterm_handler()
        self.path = _make_folder(Path(tempfile.gettempdir()), f"p2e-{kind}-{os.getpid()}-")

    def cleanup(self) -> None:
        shutil.rmtree(self.path, ignore_errors=True)
        if str(self.path) in _temp_dirs:
            _temp_dirs.discard(str(self.path))
            _tell_watchdog(f"-D {self.path}")

    def __enter__(self) -> Path:
        return self.path

    def __exit__(self, *exc) -> None:
        self.cleanup()


# ---- one planner call ------------------------------------------------------------------------------------------


def run_in_group(
    cmd: list[str],
    timeout: float,
    memory_mb: int | None = None,
    cwd: str | None = None,
    env: dict[str, str] | None = None,
    stdin_path: str | None = None,
) -> ProcResult:
    _install_sigterm_handler()
    start = time.monotonic()
    setup = _child_setup(memory_mb, _cpu_limit(timeout), os.getpid())
    with open(stdin_path, "rb") if stdin_path else contextlib.nullcontext(subprocess.DEVNULL) as stdin:
        # The group and the limits must be set between fork and exec, which only preexec_fn does;
        # it calls setsid, prctl and setrlimit alone, taking no lock another thread of the parent could hold.
        proc = subprocess.Popen(
            cmd,
            stdin=stdin,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            cwd=cwd,
            env=env,
            preexec_fn=setup,  # noqa: PLW1509
        )
    pgid = proc.pid  # setsid() made the child the leader of a new group with its own pid
    _live_groups.add(pgid)
    _tell_watchdog(f"+G {pgid}")
    timed_out = False
    try:
        out, err = proc.communicate(timeout=None if math.isinf(timeout) else timeout)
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
        _live_groups.discard(pgid)
        _tell_watchdog(f"-G {pgid}")
    return ProcResult(
        returncode=None if timed_out else proc.returncode,
        stdout=out or "",
        stderr=err or "",
        seconds=time.monotonic() - start,
        timed_out=timed_out,
        pgid=pgid,
    )
