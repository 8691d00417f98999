"""One run of a stage per stage folder at a time: an fcntl lock held for the stage's whole run.

The lock file lies inside the stage folder (``.lock``, holding the owner's pid) while the stage
runs and is removed when it ends, so a finished folder holds only the stage's outputs;
``force=true`` wipes the folder's other entries but keeps it. The kernel drops the lock when its
holder dies (even by SIGKILL), so a file left by a killed run never blocks.
"""

from __future__ import annotations

import fcntl
import os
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


def _acquire(path: Path, stage: str, run: str) -> int:
    """A locked descriptor of ``path``: retried when the file was removed (its holder ended) meanwhile."""
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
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
