"""Run a stage under the stage contract.

- outputs only under ``<outputs_dir>/<run>/<stage>/``;
- upstream stages must have finished (their ``manifest.json`` exists), else a
  clear error names the stage to run first;
- records go through a :class:`RecordStore` keyed by content hash, so a rerun
  skips done work, an interrupted run resumes, and ``force=true`` redoes it;
- ``manifest.json`` is written last and atomically: config, config hash,
  upstream manifest hashes, counts, timings, package versions. A stage folder
  without a manifest is an unfinished stage.
- one process runs a stage folder at a time (:mod:`pipeline.lock`), and a stage does not start
  while a stage of the same run that it reads, or that reads it, is running (the run-level lock);
  a folder that cannot be written is a clear error before any work.
"""

from __future__ import annotations

import importlib
import logging
import os
import platform
import time
from collections import Counter
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from datetime import UTC, datetime
from functools import cached_property
from importlib import metadata
from pathlib import Path
from typing import Any

from omegaconf import DictConfig

from pipeline import signals
from pipeline.config import check_folder, check_schema, stage_config, typed_config
from pipeline.errors import (
    ConfigError,
    ForeignExit,
    MissingUpstreamError,
    PipelineError,
    RelatedStageRunning,
    StageFailed,
    UnknownStageError,
)
from pipeline.executor import Executor, make_executor
from pipeline.io import atomic_write_json, atomic_write_jsonl, content_hash, file_hash, remove_stale_temps
from pipeline.lock import clear_folder, running, stage_lock
from pipeline.outputs import MANIFEST, Output, RunReader, read_manifest, write_output
from pipeline.progress import Bar
from pipeline.records import Rejection
from pipeline.stages import Stage, chain, registry, related
from pipeline.store import CACHE_FILE, REJECTED_FILE, WorkCache
from pipeline.work import Item, Outcome

log = logging.getLogger("pipeline")

VERSIONED_PACKAGES = (
    "plan2evolve",
    "unified-planning",
    "up-fast-downward",
    "up-pyperplan",
    "pyperplan",
    "hydra-core",
    "omegaconf",
    "torch",
    "transformers",
    "trl",
    "peft",
    "datasets",
)


def package_versions() -> dict[str, str]:
    out = {"python": platform.python_version()}
    for name in VERSIONED_PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
    return out


@dataclass
class StageContext:
    """What a running stage sees: its config, its folder, its upstream outputs, and the runner's services.

    ``cfg`` is the run's config as the schema's dataclasses (typed, checked: ``ctx.cfg.solve.ff`` is a bool);
    ``config`` the composed config it was built from, for what takes one (hashes, an LLM client's settings).
    """

    config: DictConfig
    stage: Stage
    run_dir: Path
    dir: Path
    upstream: dict[str, dict] = field(default_factory=dict)  # name -> manifest
    upstream_hashes: dict[str, str] = field(default_factory=dict)
    _cache: WorkCache | None = None
    _executor: Executor | None = None
    rejections: list[Rejection] = field(default_factory=list)
    written: dict[str, int] = field(default_factory=dict)  # output name -> records written
    tally: Counter = field(default_factory=Counter)  # computed, reused, transient

    @cached_property
    def cfg(self) -> Any:
        return typed_config(self.config)

    @property
    def force(self) -> bool:
        return self.cfg.force

    @property
    def cache(self) -> WorkCache:
        if self._cache is None:
            self._cache = WorkCache(self.dir)
        return self._cache

    @property
    def executor(self) -> Executor:
        if self._executor is None:
            self._executor = make_executor(self.config)
        return self._executor

    # ---- declared outputs ------------------------------------------------------------------
    @property
    def reader(self) -> RunReader:
        """This run's folder (the checks of ``read`` and ``path`` are the context's)."""
        return RunReader(self.run_dir)

    def _upstream_output(self, out: Output) -> Output:
        """``out`` as its stage declares it, when this stage may read it (its own, or an upstream stage's)."""
        if not isinstance(out, Output):
            raise TypeError(
                f"stage '{self.stage.name}': ctx.read and ctx.path take an output handle such as "
                f"SampleProblems.problems, not {out!r}"
            )
        name = out.stage
        if name is None:
            raise PipelineError(f"stage '{self.stage.name}' reads output '{out.name}', which no stage declares")
        if name != self.stage.name and name not in self.upstream:
            optional = name in self.stage.optional
            why = "did not finish in this run" if optional else "is not among its upstream stages"
            raise PipelineError(f"stage '{self.stage.name}' reads '{name}', which {why}")
        cls = registry().get(name)
        if cls is None:
            raise PipelineError(f"stage '{self.stage.name}' reads unknown stage '{name}'")
        return cls.output(out.name)

    def _own(self, output: str | Output) -> Output:
        """One of this stage's declared outputs, by name or handle."""
        if isinstance(output, Output) and output.stage != self.stage.name:
            raise PipelineError(f"stage '{self.stage.name}' writes only its own outputs, not {output.stage}'s")
        return self.stage.output(output.name if isinstance(output, Output) else output)

    def finished(self, stage: str | type[Stage]) -> bool:
        """True when an upstream (or optional upstream) stage's outputs can be read in this run."""
        return (stage if isinstance(stage, str) else stage.name) in self.upstream

    def read(self, out: Output, keep: Callable[[dict], bool] | None = None):
        """An upstream stage's declared output (``SampleProblems.problems``): records (jsonl), a dict (json), a
        text, or a folder's path. ``keep``: only the jsonl lines it accepts become records."""
        return self.reader.read(self._upstream_output(out), keep)

    def path(self, out: Output) -> Path:
        """Where an upstream stage's declared output lies (for folders, and files another library reads)."""
        return self.reader.path(self._upstream_output(out))

    def output_path(self, output: str | Output) -> Path:
        """Where this stage's own declared output goes (the stage fills folders itself)."""
        return self.dir / self._own(output).file

    def write(self, output: str | Output, value) -> Path:
        """Write one of this stage's declared outputs, atomically; a jsonl output's records may be any iterable
        (a generator: written as they come, never all held)."""
        out = self._own(output)
        remove_stale_temps(self.dir / out.file)  # under the stage's lock: the folder is this run's alone
        if out.format != "jsonl":
            self.written[out.name] = 1
            return write_output(self.dir, out, value)
        self.written[out.name] = 0

        def counted():  # records may come one by one (ctx.stream): counted as they are written
            for record in value:
                self.written[out.name] += 1
                yield record

        return write_output(self.dir, out, counted())

    # ---- work ------------------------------------------------------------------------------
    def key(self, *parts: Any) -> str:
        """Content hash of a record's inputs and parameters."""
        return content_hash(parts)

    def reject(self, rejection: Rejection) -> None:
        """Drop something in the stage's own selection step (map outcomes' rejections are collected already)."""
        self.rejections.append(rejection)

    def map(
        self,
        fn: Callable,
        items: Sequence[Item],
        *,
        progress: str | Bar | None = None,
        batch: int | None = None,
        chunksize: int = 1,
        collect: bool = True,
        cache: bool = True,
    ) -> list[Outcome]:
        """The outcome of every item, in item order: cached ones read back, the others computed.

        ``fn`` is pure: one payload -> :class:`Outcome`, fanned out over ``workers``
        processes; with ``batch`` it takes a list of payloads and returns their outcomes,
        in this process (LLM generation batches its own way). Outcomes are cached by key
        as they arrive, except transient ones. ``progress``: a bar's title, or a bar to
        advance. ``collect``: add the outcomes' rejections to rejected.jsonl. ``cache=False``: work
        that costs less to redo than to store (a rerun computes it again; nothing is written).
        A stage that need not hold every outcome at once takes them one by one from :meth:`stream`.
        """
        opts = {"progress": progress, "batch": batch, "chunksize": chunksize, "collect": collect, "cache": cache}
        return [outcome for _, outcome in self.stream(fn, items, **opts)]

    def stream(
        self,
        fn: Callable,
        items: Sequence[Item],
        *,
        progress: str | Bar | None = None,
        batch: int | None = None,
        chunksize: int = 1,
        collect: bool = True,
        cache: bool = True,
    ) -> Iterator[tuple[Item, Outcome]]:
        """:meth:`map`'s outcomes as ``(item, outcome)`` pairs in item order, each as soon as it and those before
        it are known, holding none of them after it is yielded (a cached one is read back from the file when its
        turn comes): what a stage needs whose outputs grow with n (solve's state traces, issue 33). Only an
        outcome whose key comes again later in ``items`` is kept until then. Consume it to the end: the cache
        learns which keys this run used only then."""
        store = self.cache if cache else None
        cached = set() if store is None or self.force else {it.key for it in items if it.key in store}
        todo = list({it.key: it for it in items if it.key not in cached}.values())
        self.tally["reused"] += len(cached)
        counts = Counter(it.key for it in items)
        again: dict[str, Outcome] = {}  # the outcomes of keys that come again later
        seen: set[str] = set()
        with _bar(progress, len(items)) as bar:
            if batch:
                results = (o for i in range(0, len(todo), batch) for o in fn([t.payload for t in todo[i : i + batch]]))
            else:
                results = self.executor.map(fn, [t.payload for t in todo], chunksize)
            results = iter(results)
            for it in items:
                first = it.key not in seen
                if not first:
                    outcome = again[it.key]
                elif it.key in cached:
                    outcome = store.get(it.key)
                else:
                    outcome = next(results)
                    for r in outcome.rejections:
                        r.key = r.key or it.key
                    if outcome.transient:
                        self.tally["transient"] += 1
                    else:
                        if store is not None:
                            store.put(it.key, outcome)
                        self.tally["computed"] += 1
                if first:
                    seen.add(it.key)
                    if collect:
                        self.rejections += outcome.rejections
                counts[it.key] -= 1
                if counts[it.key]:
                    again[it.key] = outcome
                else:
                    again.pop(it.key, None)
                bar.advance()
                yield it, outcome
        if store is not None:
            store.use(it.key for it in items)

    def close(self, wait: bool = True) -> None:
        """End the executor; ``wait=False`` on an interrupt: running items are not waited for."""
        if self._executor is not None:
            self._executor.close(wait)
            self._executor = None


@contextmanager
def _bar(progress, total: int):
    from pipeline.progress import Bar, NullBar, progress_bar

    if isinstance(progress, (Bar, NullBar)):
        yield progress
    elif progress:
        with progress_bar(total, progress) as bar:
            yield bar
    else:
        yield NullBar()


def _import_plugins(cfg: DictConfig) -> None:
    for module in cfg.get("plugins") or []:
        try:
            importlib.import_module(module)
        except ImportError as exc:
            raise ConfigError([f"plugins: cannot import '{module}': {exc}"]) from None
        except (SystemExit, KeyboardInterrupt) as exc:  # its module tried to end the process on import
            if signals.from_signal(exc):
                raise
            raise ConfigError([f"plugins: importing '{module}' {signals.exit_words(exc)}"]) from None


def _stage_dir(cfg: DictConfig, name: str) -> Path:
    return RunReader.of(cfg).folder(name)


def _upstream(cfg: DictConfig, stage: Stage) -> tuple[dict[str, dict], dict[str, str]]:
    """Manifests and hashes of the stages this one reads: every required one, and optional ones that finished."""

    manifests, hashes = {}, {}
    for name in stage.upstream(cfg):
        path = _stage_dir(cfg, name) / MANIFEST
        if not path.exists():
            raise MissingUpstreamError(stage.name, name, cfg.run, str(path))
        manifests[name] = read_manifest(path, name)
        hashes[name] = file_hash(path)
    for name in stage.optional:
        path = _stage_dir(cfg, name) / MANIFEST
        if name not in manifests and path.exists():
            manifests[name] = read_manifest(path, name)
            hashes[name] = file_hash(path)
    return manifests, hashes


def resolve_stage(cfg: DictConfig) -> Stage:
    _import_plugins(cfg)
    stages = registry()
    name = cfg.get("stage")
    if name is None:
        raise UnknownStageError(None, list(stages) + ["all"])
    if name not in stages:
        raise UnknownStageError(str(name), list(stages) + ["all"])
    return stages[name]()


def check_config(cfg: DictConfig, stages: list[Stage]) -> None:
    """Every problem at once: the schema's (types, ranges, unknown keys), then each stage's own semantic checks.

    A stage whose config keys already have a schema problem is not asked: its checks assume well-typed values.
    """
    problems = check_schema(cfg)
    for stage in stages:
        keys = stage.config_keys or ()
        if any(p.split("=")[0].split(":")[0].split(".")[0] in keys for p in problems):
            continue
        problems += stage.validate_config(cfg)
    if problems:
        raise ConfigError(list(dict.fromkeys(problems)))


def is_complete(cfg: DictConfig, stage: Stage) -> bool:
    """True when the stage's manifest matches the current config and upstream outputs."""
    import json

    path = _stage_dir(cfg, stage.name) / MANIFEST
    if not path.exists():
        return False
    try:
        manifest = json.loads(path.read_text())
        _, hashes = _upstream(cfg, stage)
    except (ValueError, PipelineError):
        return False
    config_hash = content_hash(stage_config(cfg, stage.config_keys, stage.config_ignored(cfg)), length=64)
    return manifest.get("config_hash") == config_hash and manifest.get("upstream") == hashes


def is_main_process() -> bool:
    """False in the non-zero ranks of a multi-process launch (``accelerate launch``, torchrun)."""
    return int(os.environ.get("RANK") or "0") == 0


def execute(cfg: DictConfig, stage: Stage) -> dict:
    """Run one stage (config already checked); returns its manifest.

    Under a multi-process launch every rank runs the stage (training shards its batches over
    them), but only the main process clears the folder and writes the manifest.
    """
    main = is_main_process()
    if main:  # before the upstream manifests are read: a running upstream stage has none, and is the cause
        _refuse_if_related_running(cfg, stage)
    upstream, hashes = _upstream(cfg, stage)
    stage_dir = _stage_dir(cfg, stage.name)
    if not main:  # the main process holds the folder's lock for every rank
        return _execute(cfg, stage, stage_dir, upstream, hashes)
    check_folder(stage_dir, "the stage folder")  # before any work: a folder we cannot write is exit 2
    with stage_lock(stage_dir, stage.name, cfg.run):
        # Again under our own lock: of two related stages started at once, each sees the other.
        _refuse_if_related_running(cfg, stage)
        return _execute(cfg, stage, stage_dir, upstream, hashes)


def _refuse_if_related_running(cfg: DictConfig, stage: Stage) -> None:
    """The run-level lock: a stage does not start while a stage it reads, or one that reads it, runs in the run.

    Each running stage holds its own folder's lock (:mod:`pipeline.lock`); this asks the folders of the stages
    related to this one (:func:`pipeline.stages.related`, from each stage's reads), so unrelated stages of one
    run (benchmark and solve) still run side by side.
    """
    upstream, downstream = related(stage.name, cfg)
    for name, is_upstream in [*((n, True) for n in upstream), *((n, False) for n in downstream)]:
        pid = running(_stage_dir(cfg, name))
        if pid is not None:
            raise RelatedStageRunning(stage.name, name, is_upstream, cfg.run, pid)


def _execute(cfg: DictConfig, stage: Stage, stage_dir: Path, upstream: dict, hashes: dict) -> dict:
    main = is_main_process()
    if main and cfg.force:
        clear_folder(stage_dir)  # under the lock: never a folder another run is working in
    stage_dir.mkdir(parents=True, exist_ok=True)
    # The manifest marks a finished stage: remove it first so a crash never leaves a stale one.
    if main:
        (stage_dir / MANIFEST).unlink(missing_ok=True)
    ctx = StageContext(cfg, stage, stage_dir.parent, stage_dir, upstream, hashes)
    started = datetime.now(UTC)
    t0 = time.monotonic()
    log.info("stage %s: run '%s' -> %s", stage.name, cfg.run, stage_dir)
    try:
        summary = stage.run(ctx) or {}
    except StageFailed:
        # The stage ran and could not do its job: what it dropped, and why, is what the user reads next.
        _write_rejected(ctx)
        raise
    except KeyboardInterrupt:
        # Ctrl-C or SIGTERM (a generator's own KeyboardInterrupt was told apart where it was called, in make_draft;
        # a test stage raises one to stand for Ctrl-C). The pool's workers die with this process: not waited for.
        ctx.close(wait=False)
        raise
    except SystemExit as exc:
        # A plugin stage's (or a kind's) own sys.exit: exit 0 without a manifest would read as done.
        raise ForeignExit(f"stage '{stage.name}' {signals.exit_words(exc)} before it finished (no manifest)") from None
    finally:
        ctx.close()
    counts = _finish_contract(ctx, summary)
    seconds = time.monotonic() - t0
    config = stage_config(cfg, stage.config_keys, stage.config_ignored(cfg))
    manifest = {
        "stage": stage.name,
        "run": cfg.run,
        "status": "complete",
        "config": config,
        "config_hash": content_hash(config, length=64),
        "upstream": hashes,
        "outputs": {o.name: o.file for o in stage.outputs if (stage_dir / o.file).exists()},
        "counts": counts,
        "summary": summary,
        "timings": {
            "started": started.isoformat(timespec="seconds"),
            "finished": datetime.now(UTC).isoformat(timespec="seconds"),
            "seconds": round(seconds, 3),
        },
        "versions": package_versions(),
    }
    if main:
        atomic_write_json(stage_dir / MANIFEST, manifest)
    c = {k: v for k, v in manifest["counts"].items() if isinstance(v, int) and v}
    detail = f" ({', '.join(f'{v} {k.replace(chr(95), chr(32))}' for k, v in c.items())})" if c else ""
    log.info("stage %s: done in %.1fs%s", stage.name, seconds, detail)
    return manifest


def _write_rejected(ctx: StageContext) -> None:
    if is_main_process():
        atomic_write_jsonl(ctx.dir / REJECTED_FILE, (r.to_json() for r in ctx.rejections))


def _finish_contract(ctx: StageContext, summary: dict) -> dict:
    """What the runner does for every stage once it returns: rejected.jsonl, the cache, the counts.

    Counts are the same for every stage: items computed and reused (and transient, not cached),
    records kept in the first declared output, rejections by reason.
    """
    stage = ctx.stage
    missing = [o.name for o in stage.outputs if not o.optional and not (ctx.dir / o.file).exists()]
    if missing:
        raise PipelineError(
            f"stage '{stage.name}' finished without writing its declared output(s) "
            f"{', '.join(missing)} (a bug in the stage)"
        )
    if ctx._cache is not None:
        ctx.cache.compact()
    else:  # nothing of this run is cached: an earlier run's entries are stale
        (ctx.dir / CACHE_FILE).unlink(missing_ok=True)
    _write_rejected(ctx)
    primary = stage.outputs[0] if stage.outputs else None
    if primary is None:
        kept = 0
    elif primary.format == "jsonl":
        kept = ctx.written.get(primary.name, 0)
    else:
        kept = int((ctx.dir / primary.file).exists())
    by_reason = Counter(str(r.reason) for r in ctx.rejections)
    return {
        "computed": ctx.tally["computed"],
        "reused": ctx.tally["reused"],
        "transient": ctx.tally["transient"],
        "kept": kept,
        "rejected": len(ctx.rejections),
        "rejected_by_reason": dict(sorted(by_reason.items())),
    }


def _log_cost(cfg: DictConfig, names: list[str]) -> None:
    """What the chain's LLM and model rows may generate at most, before the first stage starts."""
    from pipeline.cost import estimate, format_estimate
    from pipeline.training_budget import lines

    rows = [r for r in estimate(cfg) if r.stage in names]
    if rows:
        log.info("at most (stages already complete cost nothing):\n%s", format_estimate(rows))
    training = lines(cfg, names)
    if training:
        log.info("%s", "\n".join(training))


def planned(cfg: DictConfig) -> list[Stage]:
    """The stages :func:`run` runs for ``cfg`` (one, or ``stage=all``'s chain), its config checked for them:
    every problem at once (ConfigError). What a sweep checks of each job before the first runs."""
    if cfg.get("stage") == "all":
        _import_plugins(cfg)
        stages = [registry()[name]() for name in chain(cfg)]
    else:
        stages = [resolve_stage(cfg)]
    check_config(cfg, stages)
    return stages


def run(cfg: DictConfig) -> list[dict]:
    """Entry point of ``python -m pipeline``: one stage, or ``stage=all`` for the chain (:func:`chain`)."""
    stages = planned(cfg)
    if cfg.get("stage") == "all":
        _log_cost(cfg, [stage.name for stage in stages])
        manifests, timings = [], []
        for stage in stages:
            if not cfg.force and is_complete(cfg, stage):
                log.info("stage %s: complete, skipped", stage.name)
                timings.append((stage.name, "skipped"))
                continue
            m = execute(cfg, stage)
            manifests.append(m)
            timings.append((stage.name, f"{m['timings']['seconds']:.1f}s"))
        log.info("timings: %s", ", ".join(f"{n} {t}" for n, t in timings) or "no stages registered")
        last = stages[-1].outputs[:1] if stages else ()  # the chain's end product (report: report.md)
        for out in last:
            if RunReader.of(cfg).path(out).exists():
                log.info("%s: %s", out.name, RunReader.of(cfg).path(out))
        return manifests
    return [execute(cfg, stages[0])]
