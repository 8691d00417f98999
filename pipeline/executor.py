"""Fan-out of a pure function over payloads: the one implementation every stage uses.

``executor.map(fn, payloads, chunksize)`` yields ``fn(payload)`` for every
payload, in payload order, whatever ran it; the runner caches each outcome as
it arrives, so a stage's outputs are the same records for every executor and
every number of workers, and a stage killed mid-way loses only the items that
were being computed.

``local`` (:class:`LocalExecutor`): a process pool of ``workers`` processes
(in-process when 1). The pool is started on first use and kept for the stage
(sample_problems maps many small batches). Pool workers die with the stage
process: a stage killed by ``timeout`` or SIGKILL leaves no worker computing
for nobody (see ``die_with_parent``).

``ray`` (:class:`RayExecutor`): the same function as Ray tasks, on a Ray
started here or on a cluster (``executor.address``), with a bounded number of
tasks in flight. A task whose worker process or node dies is resubmitted by
Ray (``executor.max_retries``); an exception raised by the function itself is
raised here, as the local executor raises it. Planner subprocesses keep their
process groups and limits on the workers: the per-item function sets them up
itself (pipeline/planners/procgroup.py). Ray is an optional extra, imported
only when ``executor.kind=ray`` is used.
"""

from __future__ import annotations

import logging
import os
from collections import deque
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any, Protocol

from omegaconf import OmegaConf

from pipeline.errors import ConfigError
from pipeline.planners.procgroup import die_with_parent

log = logging.getLogger("pipeline")

INSTALL_HINT = "pip install -e '.[ray]'"
# Finished results waiting behind an earlier, slower item: at most this many times max_in_flight tasks' worth.
# A bound, so that a stuck first item cannot pile up a whole stage's results in memory.
READY_FACTOR = 4


class Executor(Protocol):
    def map(self, fn: Callable[[Any], Any], payloads: Sequence[Any], chunksize: int = 1) -> Iterator[Any]: ...

    def close(self, wait: bool = True) -> None: ...


def cores() -> int:
    """The CPU cores this process may run on (its affinity, which a container or Slurm may narrow)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


class LocalExecutor:
    def __init__(self, workers: int):
        self.workers = max(1, int(workers))
        self._pool: ProcessPoolExecutor | None = None
        self._size = 0

    def _processes(self, payloads: int, chunksize: int) -> int:
        """``workers``, but no more than the map has chunks or the machine has cores: a forked process per
        worker is started at once, and more than either only costs memory and start-up."""
        return max(1, min(self.workers, -(-payloads // max(1, chunksize)), cores()))

    def map(self, fn: Callable[[Any], Any], payloads: Sequence[Any], chunksize: int = 1) -> Iterator[Any]:
        size = self._processes(len(payloads), chunksize)
        if size == 1:
            return map(fn, payloads)
        if self._pool is not None and self._size < size:
            self.close()  # a later map with more chunks: a larger pool
        if self._pool is None:
            if size < self.workers and self._size == 0:
                log.info(
                    "workers=%d: %d processes (the map's chunks, the machine's %d cores)", self.workers, size, cores()
                )
            # Workers are forked from this thread (the caller's), which lives as long as the pool.
            self._pool = ProcessPoolExecutor(max_workers=size, initializer=die_with_parent, initargs=(os.getpid(),))
            self._size = size
        return self._pool.map(fn, payloads, chunksize=max(1, chunksize))

    def close(self, wait: bool = True) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=wait, cancel_futures=True)
            self._pool = None


def _run_chunk(fn: Callable[[Any], Any], chunk: list[Any]) -> list[Any]:
    """One Ray task: ``fn`` over a few payloads (``chunksize`` of them), in order."""
    return [fn(p) for p in chunk]


def import_ray():
    """The ``ray`` module, or a ConfigError saying how to install it."""
    try:
        import ray
    except ImportError as exc:
        raise ConfigError(
            [f"executor.kind=ray: Ray is not installed ({exc}); install the extra: {INSTALL_HINT}"]
        ) from None
    return ray


class RayExecutor:
    """Ray tasks, results streamed back in payload order; Ray is started (or joined) on the first map."""

    def __init__(
        self,
        address: str | None = None,
        num_cpus_per_task: float = 1,
        max_in_flight: int | None = None,
        max_retries: int = 3,
        runtime_env: Mapping[str, Any] | None = None,
        include_dashboard: bool = False,
    ):
        self.address = address
        self.num_cpus_per_task = float(num_cpus_per_task)
        self.max_in_flight = max_in_flight
        self.max_retries = int(max_retries)
        self.runtime_env = dict(runtime_env) if runtime_env else None
        self.include_dashboard = bool(include_dashboard)
        self._task = None  # the remote function, made once Ray is up
        self._open: list[Any] = []  # streams of this executor, cancelled by close()

    # ---- Ray itself -----------------------------------------------------------------------------------------
    def _ray(self):
        ray = import_ray()
        if not ray.is_initialized():
            # null is a Ray of our own ("local"), not Ray's own default: that joins whatever /tmp/ray last saw
            # started by `ray start`, which hangs when that head is gone. RAY_ADDRESS (`ray job submit` sets it)
            # still names the cluster to join.
            address = self.address or os.environ.get("RAY_ADDRESS") or "local"
            kwargs: dict[str, Any] = {"address": address, "ignore_reinit_error": True, "runtime_env": self.runtime_env}
            if address == "local":  # Ray refuses dashboard options when it joins a running cluster
                kwargs["include_dashboard"] = self.include_dashboard
            try:
                ray.init(**kwargs)
            except ConnectionError as exc:
                raise ConfigError([f"executor.address={address}: cannot reach the Ray cluster: {exc}"]) from None
        if self._task is None:
            opts = {"num_cpus": self.num_cpus_per_task, "max_retries": self.max_retries, "retry_exceptions": False}
            self._task = ray.remote(_run_chunk).options(**opts)
        return ray

    def _limit(self, ray) -> int:
        """Tasks in flight at most: the configured number, or 2x what the cluster can run at once."""
        if self.max_in_flight is not None:
            return max(1, int(self.max_in_flight))
        cpus = float(ray.cluster_resources().get("CPU", 1))  # read per map: an autoscaled cluster grows
        return max(1, int(2 * cpus / self.num_cpus_per_task))

    # ---- the fan-out ----------------------------------------------------------------------------------------
    def map(self, fn: Callable[[Any], Any], payloads: Sequence[Any], chunksize: int = 1) -> Iterator[Any]:
        payloads = list(payloads)
        if not payloads:
            return iter(())
        ray = self._ray()  # started here, not at the first next(): a missing cluster fails the call itself
        stream = self._stream(ray, fn, payloads, max(1, int(chunksize)))
        self._open = [s for s in self._open if s.gi_frame is not None]  # drop the streams that ran out
        self._open.append(stream)
        return stream

    def _stream(self, ray, fn, payloads: list[Any], chunksize: int) -> Iterator[Any]:
        chunks = [payloads[i : i + chunksize] for i in range(0, len(payloads), chunksize)]
        limit = self._limit(ray)
        window = READY_FACTOR * limit
        fn_ref = ray.put(fn)  # sent once, not with every task (a partial may hold a domain's text)
        order: deque = deque()  # submitted and not yet yielded, in payload order
        running: set = set()  # submitted and not known to be finished
        submitted = 0
        try:
            while order or submitted < len(chunks):
                while submitted < len(chunks) and len(running) < limit and len(order) < window:
                    ref = self._task.remote(fn_ref, chunks[submitted])
                    order.append(ref)
                    running.add(ref)
                    submitted += 1
                if order[0] in running:  # the next result to yield is not in yet: wait for any to finish
                    pending = list(running)
                    done, _ = ray.wait(pending, num_returns=1)
                    more, _ = ray.wait(pending, num_returns=len(pending), timeout=0)
                    running.difference_update(done, more)
                while order and order[0] not in running:
                    yield from _results(ray, order.popleft())
        finally:
            # Abandoned (the stage failed or was interrupted): do not leave its tasks computing for nobody.
            for ref in order:
                ray.cancel(ref)

    def close(self, wait: bool = True) -> None:
        """Cancel what this executor's unfinished maps still run; Ray itself stays up for the next stage
        (a local Ray ends with this process: Ray ties its processes to the driver's life). Nothing to ``wait`` for."""
        while self._open:
            self._open.pop().close()


def _results(ray, ref) -> list[Any]:
    """A finished task's results; the function's own exception is raised as itself (as the local executor's)."""
    try:
        return ray.get(ref)
    except ray.exceptions.RayTaskError as exc:
        cause = getattr(exc, "cause", None)
        if isinstance(cause, BaseException):
            raise cause from exc  # the remote traceback is in exc's text
        raise


def make_executor(cfg) -> Executor:
    """The executor the config's ``executor`` group names (a config without the group: local)."""
    group = cfg.get("executor") if hasattr(cfg, "get") else None
    kind = (group.get("kind") if group is not None else None) or "local"
    if kind == "local":
        return LocalExecutor(int(cfg.workers))
    if kind == "ray":
        import_ray()  # fail before the stage starts, with the install command
        env = group.get("runtime_env")
        if OmegaConf.is_config(env):  # Ray pickles runtime_env and wants plain dicts
            env = OmegaConf.to_container(env, resolve=True)
        return RayExecutor(
            address=group.get("address"),
            num_cpus_per_task=group.get("num_cpus_per_task", 1),
            max_in_flight=group.get("max_in_flight"),
            max_retries=group.get("max_retries", 3),
            runtime_env=env,
            include_dashboard=group.get("include_dashboard", False),
        )
    raise ConfigError([f"executor.kind={kind!r}: expected local or ray"])
