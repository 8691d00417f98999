"""One run of a stage per stage folder at a time: an fcntl lock held for the stage's whole run.

The lock file lies inside the stage folder (``.lock``, holding the owner's pid) so a run
folder holds nothing new; ``force=true`` wipes the folder's other entries but keeps it.
The kernel drops the lock when its holder dies (even by SIGKILL), so a stale file never blocks.
"""

from __future__ import annotations

import fcntl
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from pipeline.errors import PipelineError

LOCK_FILE = ".lock"


class StageRunning(PipelineError):
    """Another process is running the same stage of the same run."""

    def __init__(self, stage: str, run: str, pid: str):
        super().__init__(f"stage {stage} of run {run} is running (pid {pid}); wait for it to end, or use another run=")


@contextmanager
def stage_lock(stage_dir: Path, stage: str, run: str) -> Iterator[None]:
    """Hold the stage folder's lock, or raise StageRunning naming the holder's pid."""
    stage_dir.mkdir(parents=True, exist_ok=True)
    fd = os.open(stage_dir / LOCK_FILE, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise StageRunning(stage, run, _holder(fd)) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield
    finally:
        os.close(fd)  # closing drops the lock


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
