"""Fan-out of a pure function over payloads: the one implementation every stage uses.

``local``: a process pool of ``workers`` processes (in-process when 1). Results
come back in payload order, whatever the number of workers, so the outputs are
the same for 1 and N workers. The pool is started on first use and kept for
the stage (sample_problems maps many small batches).

Pool workers die with the stage process: a stage killed by ``timeout`` or
SIGKILL leaves no worker computing for nobody (see ``die_with_parent``).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from pipeline.planners.procgroup import die_with_parent


class LocalExecutor:
    def __init__(self, workers: int):
        self.workers = max(1, int(workers))
        self._pool: ProcessPoolExecutor | None = None

    def map(self, fn: Callable[[Any], Any], payloads: Sequence[Any], chunksize: int = 1) -> Iterator[Any]:
        if self.workers == 1 or len(payloads) <= 1:
            return map(fn, payloads)
        if self._pool is None:
            # Workers are forked from this thread (the caller's), which lives as long as the pool.
            self._pool = ProcessPoolExecutor(
                max_workers=self.workers, initializer=die_with_parent, initargs=(os.getpid(),)
            )
        return self._pool.map(fn, payloads, chunksize=max(1, chunksize))

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None


def make_executor(cfg) -> LocalExecutor:
    return LocalExecutor(int(cfg.workers))
