"""One run of a stage per stage folder at a time: an fcntl lock held for the stage's whole run.

The lock file lies inside the stage folder (``.lock``, holding the owner's pid) while the stage
runs and is removed when it ends, so a finished folder holds only the stage's outputs;
``force=true`` wipes the folder's other entries but keeps it. The kernel drops the lock when its
holder dies (even by SIGKILL), so a file left by a killed run never blocks.

:func:`running` asks whether a stage folder's lock is held, without taking it for longer than a moment: the
runner's run-level check (a stage does not start while a stage it reads, or one that reads it, runs).
"""

from __future__ import annotations

import fcntl
import os
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from pipeline.errors import StageRunning

LOCK_FILE = ".lock"


@contextmanager
def stage_lock(stage_dir: Path, stage: str, run: str) -> Iterator[None]:
    """Hold the stage folder's lock, or raise StageRunning naming the holder's pid."""
    stage_dir.mkdir(parents=True, exist_ok=True)
    path = stage_dir / LOCK_FILE
    fd = _acquire(path, stage, run)
    try:
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield
    finally:
        # Unlink before unlocking: a waiter that opened this file sees it is gone and opens a new one.
        path.unlink(missing_ok=True)
        os.close(fd)  # closing drops the lock


# How long a lock held by no live pid is tried again: a holder writes its pid right after taking it, and a
# probe (running) holds it for a moment only, over an empty file or one a killed run left. Seconds.
PROBE_WAIT, PROBE_STEP = 0.5, 0.01


def _lock_now(fd: int) -> None:
    """The exclusive lock, or BlockingIOError; a lock held with no live pid in the file is tried again a moment."""
    deadline = time.monotonic() + PROBE_WAIT
    while True:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return
        except BlockingIOError:
            if _alive(_holder(fd)) or time.monotonic() > deadline:
                raise
            time.sleep(PROBE_STEP)


def _alive(pid: str) -> bool:
    try:
        os.kill(int(pid), 0)
    except (ValueError, ProcessLookupError):  # "unknown", or a run that was killed
        return False
    except PermissionError:  # another user's live process
        return True
    return True


def _acquire(path: Path, stage: str, run: str) -> int:
    """A locked descriptor of ``path``: retried when the file was removed (its holder ended) meanwhile."""
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            _lock_now(fd)
        except BlockingIOError:
            pid = _holder(fd)
            os.close(fd)
            raise StageRunning(stage, run, pid) from None
        try:
            if os.stat(path).st_ino == os.fstat(fd).st_ino:
                return fd
        except FileNotFoundError:
            pass
        os.close(fd)  # we locked a file its holder had just removed: take the lock of the current one


def running(stage_dir: Path) -> str | None:
    """The pid of the process running the stage in ``stage_dir`` (``unknown`` while it starts), or None.

    Probed with a shared lock taken and dropped at once; a holder starting at that instant retries (_acquire).
    No lock file is created: a stage folder that nothing runs in stays as it is.
    """
    try:
        fd = os.open(stage_dir / LOCK_FILE, os.O_RDONLY)
    except OSError:  # no lock file (nothing runs there), or one we may not read: not ours to judge
        return None
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except BlockingIOError:
        return _holder(fd)
    finally:
        os.close(fd)  # also drops the probe's lock
    return None


def _holder(fd: int) -> str:
    # The holder writes its pid right after it takes the lock: empty means it is just starting.
    return os.pread(fd, 32, 0).decode(errors="replace").strip() or "unknown"


def clear_folder(stage_dir: Path) -> None:
    """``force=true``: remove everything in the stage folder but its lock (held by this run)."""
    import shutil

    for entry in stage_dir.iterdir():
        if entry.name == LOCK_FILE:
            continue
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry)
        else:
            entry.unlink()
