"""workers past the work or the machine (issue 30): workers=24 on 6 items forked 24 processes; the local pool
now starts no more processes than the map has chunks or the machine has cores."""

from __future__ import annotations

import multiprocessing
import os

from pipeline import executor
from pipeline.executor import LocalExecutor


def _pid(_):
    return os.getpid()


def test_workers_are_capped_to_the_chunks_and_the_cores(monkeypatch):
    monkeypatch.setattr(executor, "cores", lambda: 3)
    pool = LocalExecutor(24)
    try:
        pids = set(pool.map(_pid, list(range(6))))
        started = multiprocessing.active_children()
        assert len(started) == 3 and len(pids) <= 3  # the cores
        assert list(pool.map(_pid, [0])) == [os.getpid()]  # one item: no pool needed, run here
    finally:
        pool.close()
    pool = LocalExecutor(24)
    try:
        assert len(set(pool.map(_pid, [0, 1], chunksize=1))) <= 2
        assert len(multiprocessing.active_children()) == 2  # the chunks
    finally:
        pool.close()
