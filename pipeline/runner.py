"""Run a stage under the stage contract.

- outputs only under ``<outputs_dir>/<run>/<stage>/``;
- upstream stages must have finished (their ``manifest.json`` exists), else a
  clear error names the stage to run first;
- records go through a :class:`RecordStore` keyed by content hash, so a rerun
  skips done work, an interrupted run resumes, and ``force=true`` redoes it;
- ``manifest.json`` is written last and atomically: config, config hash,
  upstream manifest hashes, counts, timings, package versions. A stage folder
  without a manifest is an unfinished stage.
"""

from __future__ import annotations

import importlib
import logging
import os
import platform
import shutil
import time
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path
from typing import Any

from omegaconf import DictConfig

from pipeline.config import check_shared, stage_config
from pipeline.errors import ConfigError, MissingUpstreamError, PipelineError, UnknownStageError
from pipeline.io import atomic_write_json, content_hash, file_hash
from pipeline.stages import Stage, chain, registry
from pipeline.store import RecordStore

log = logging.getLogger("pipeline")

MANIFEST = "manifest.json"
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
    cfg: DictConfig
    stage: Stage
    run_dir: Path
    dir: Path
    upstream: dict[str, dict] = field(default_factory=dict)  # name -> manifest
    upstream_hashes: dict[str, str] = field(default_factory=dict)
    _store: RecordStore | None = None

    @property
    def force(self) -> bool:
        return bool(self.cfg.force)

    @property
    def store(self) -> RecordStore:
        if self._store is None:
            self._store = RecordStore(self.dir, self.stage.records_file, self.stage.rejected_file)
        return self._store

    def upstream_dir(self, name: str) -> Path:
        if name not in self.upstream:
            raise PipelineError(f"stage '{self.stage.name}' did not declare '{name}' in requires")
        return self.run_dir / name

    def key(self, *parts: Any) -> str:
        """Content hash of a record's inputs and parameters."""
        return content_hash(parts)

    def progress(self, items: Iterable, total: int | None = None, description: str = "") -> Iterator:
        """Iterate with a progress bar (rate and ETA) on the console."""
        from pipeline.progress import track

        yield from track(items, total=total, description=description or self.stage.name)


def _import_plugins(cfg: DictConfig) -> None:
    for module in cfg.get("plugins") or []:
        try:
            importlib.import_module(module)
        except ImportError as exc:
            raise ConfigError([f"plugins: cannot import '{module}': {exc}"]) from None


def _stage_dir(cfg: DictConfig, name: str) -> Path:
    return Path(cfg.outputs_dir) / cfg.run / name


def _upstream(cfg: DictConfig, stage: Stage) -> tuple[dict[str, dict], dict[str, str]]:
    import json

    manifests, hashes = {}, {}
    for name in stage.upstream(cfg):
        path = _stage_dir(cfg, name) / MANIFEST
        if not path.exists():
            raise MissingUpstreamError(stage.name, name, cfg.run, str(path))
        manifests[name] = json.loads(path.read_text())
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
    problems = check_shared(cfg)
    for stage in stages:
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
    upstream, hashes = _upstream(cfg, stage)
    stage_dir = _stage_dir(cfg, stage.name)
    main = is_main_process()
    if main and cfg.force and stage_dir.exists():
        shutil.rmtree(stage_dir)
    stage_dir.mkdir(parents=True, exist_ok=True)
    # The manifest marks a finished stage: remove it first so a crash never leaves a stale one.
    if main:
        (stage_dir / MANIFEST).unlink(missing_ok=True)
    ctx = StageContext(cfg, stage, stage_dir.parent, stage_dir, upstream, hashes)
    started = datetime.now(UTC)
    t0 = time.monotonic()
    log.info("stage %s: run '%s' -> %s", stage.name, cfg.run, stage_dir)
    summary = stage.run(ctx) or {}
    counts = summary.pop("counts", None) or {}
    if not counts and ctx._store is not None:  # a stage may finalize itself (to choose order and keys); else keep all
        counts = ctx.store.counts() if ctx.store.finalized else ctx.store.finalize()
    seconds = time.monotonic() - t0
    config = stage_config(cfg, stage.config_keys, stage.config_ignored(cfg))
    manifest = {
        "stage": stage.name,
        "run": cfg.run,
        "status": "complete",
        "config": config,
        "config_hash": content_hash(config, length=64),
        "upstream": hashes,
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
    c = manifest["counts"]
    detail = f" ({', '.join(f'{v} {k.replace(chr(95), chr(32))}' for k, v in c.items())})" if c else ""
    log.info("stage %s: done in %.1fs%s", stage.name, seconds, detail)
    return manifest


def run(cfg: DictConfig) -> list[dict]:
    """Entry point of ``python -m pipeline``: one stage, or ``stage=all`` for the chain."""
    if cfg.get("stage") == "all":
        _import_plugins(cfg)
        names = list(cfg.get("stages") or chain())
        unknown = [n for n in names if n not in registry()]
        if unknown:
            raise ConfigError([f"stages: unknown stage(s) {', '.join(unknown)}; registered: {', '.join(registry())}"])
        stages = [registry()[name]() for name in names]
        check_config(cfg, stages)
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
        report = _stage_dir(cfg, "report") / "report.md"
        if "report" in names and report.exists():
            log.info("report: %s", report)
        return manifests
    stage = resolve_stage(cfg)
    check_config(cfg, [stage])
    return [execute(cfg, stage)]
