"""The run name of one job of a Hydra sweep (``python -m pipeline -m ...``), so that no two jobs share a stage folder.

A stage writes ``<outputs_dir>/<run>/<stage>/``. Every job of a sweep composes the same ``run`` (``default`` unless
given), so without this the second job of ``-m sample.n=4,8`` would rewrite the first job's folder. Each job's run
is therefore the given run plus the job's own overrides that change results, e.g.
``default__cot.style-llm__train-qwen3_4b``: derived from the overrides, not from Hydra's job number, so rerunning
the same sweep (or a reordered or extended one) reaches the same folders and resumes them.

Overrides of keys that are not hashed (``stage``, ``force``, ``workers``, ``executor``, ``eval.batch_size``: the
schema's speed and control keys) are left out of the name: they do not change what a stage writes, so a rerun
with ``stage=report`` or ``workers=8`` reaches the same runs, and jobs that differ only in them share a run
(the stage lock refuses two of them in one stage folder at once).

Before the first job runs, :class:`CheckJobs` (a Hydra callback, conf/config.yaml) composes every job's config and
checks it as a single run would (:func:`pipeline.runner.planned`): a bad value in the fourth job is exit 2 naming
that job and the key, not a failure hours later after three jobs ran.
"""

from __future__ import annotations

import hashlib
import logging
import re
import sys
from collections.abc import Iterable, Mapping
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig

from pipeline import schema

log = logging.getLogger("pipeline")

SEPARATOR = "__"  # between the run and each override: never produced inside a readable part (see _readable)
MAX_LEN = 120  # a folder name well under the 255 bytes file systems allow, with room for the stage's own names
_KEY = re.compile(r"[A-Za-z0-9_.]+")
_VALUE = re.compile(r"[A-Za-z0-9._-]+")
_UNSAFE = re.compile(r"[^A-Za-z0-9._-]+")


def override_key(override: str) -> str:
    """The config key an override sets: ``+a.b=1``, ``~a``, ``a@pkg=x`` -> ``a.b``, ``a``, ``a``."""
    return override.lstrip("+~").split("=", 1)[0].split("@", 1)[0]


def _leaves(node: Any, prefix: str) -> list[str]:
    if isinstance(node, Mapping) and node:
        return [leaf for k, v in node.items() for leaf in _leaves(v, f"{prefix}.{k}")]
    return [prefix]


def changes_results(key: str, config: Mapping[str, Any], unhashed: set[str]) -> bool:
    """False when ``key`` (dotted) is a speed or control key, lies under one, or is a group all of whose keys are."""
    parts = key.split(".")
    if any(".".join(parts[: i + 1]) in unhashed for i in range(len(parts))):
        return False
    node: Any = config
    for part in parts:
        if not isinstance(node, Mapping) or part not in node:
            return True  # a key added (+k=v) or deleted (~k): count it, the name must not hide it
        node = node[part]
    return not all(leaf in unhashed for leaf in _leaves(node, key))


def _readable(override: str) -> str | None:
    """``cot.style=llm`` -> ``cot.style-llm``; None when the override does not map to a folder name one to one."""
    key, sep, value = override.partition("=")
    if not sep or not _KEY.fullmatch(key) or not _VALUE.fullmatch(value) or SEPARATOR in key + value:
        return None
    return f"{key}-{value}"


def job_run(run: str, overrides: Iterable[str], config: Mapping[str, Any]) -> str:
    """The run folder name of a sweep job: ``run`` plus its result-changing overrides, sorted by key.

    ``config``: the job's plain config (what :func:`pipeline.config.plain` returns), to tell hashed keys apart.
    An override that does not map one to one to a folder name (``model.path=/ckpt/a``, ``families=[x,y]``, ``+k=v``)
    is written with its unsafe characters replaced, and the name ends with a short hash of the exact overrides,
    so two different jobs never get the same name; so does a name cut to ``MAX_LEN`` characters.
    """
    unhashed = set(schema.unhashed_keys(config))
    kept = sorted((o for o in overrides if changes_results(override_key(o), config, unhashed)), key=override_key)
    if not kept:
        return run
    parts, exact = [], True
    for override in kept:
        readable = _readable(override)
        if readable is None:
            exact = False
            key, _, value = override.partition("=")
            key, value = (_UNSAFE.sub("_", part).strip("_").replace(SEPARATOR, "_") for part in (key, value))
            readable = f"{key or 'x'}-{value}" if value else key or "x"
        parts.append(readable)
    name = SEPARATOR.join([run, *parts])
    if exact and len(name) <= MAX_LEN:
        return name
    digest = hashlib.sha256("\n".join(kept).encode()).hexdigest()[:8]
    return f"{name[: MAX_LEN - len(digest) - 1].rstrip('_.-')}-{digest}"


def name_job(cfg: DictConfig) -> str | None:
    """In a job of a Hydra sweep, set ``cfg.run`` to the job's own run (:func:`job_run`) and return it; else None.

    Called by ``python -m pipeline`` before the runner, in the process that runs the job (on a Slurm node
    under hydra-submitit-launcher), where Hydra's config names the job's overrides.
    """
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    from pipeline.config import plain

    if not HydraConfig.initialized() or HydraConfig.get().mode != RunMode.MULTIRUN:
        return None
    hydra_cfg = HydraConfig.get()
    values, _ = plain(cfg)
    name = job_run(str(cfg.run), list(hydra_cfg.overrides.task), values)
    cfg.run = name
    log.info(
        "sweep job %s: run '%s' (%s)", hydra_cfg.job.num, name, " ".join(hydra_cfg.overrides.task) or "no overrides"
    )
    return name


def job_overrides(sweep: DictConfig) -> list[list[str]] | None:
    """Each job's overrides of a sweep (its config as Hydra composed it for ``-m``), in job order, as Hydra's
    basic sweeper makes them; None for another sweeper (it picks its jobs as it goes: nothing to check ahead)."""
    from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
    from hydra.core.override_parser.overrides_parser import OverridesParser

    if not str(sweep.hydra.sweeper.get("_target_", "")).endswith(".BasicSweeper"):
        return None
    params = sweep.hydra.sweeper.get("params") or {}
    given = [f"{k}={v}" for k, v in params.items()] + list(sweep.hydra.overrides.task)
    batches = BasicSweeper.split_arguments(OverridesParser.create().parse_overrides(given), None)
    return [job for batch in batches for job in batch]


def job_problems(config_name: str, jobs: list[list[str]]) -> list[str]:
    """Every problem of every job's config, each line naming the job (number and overrides) and the key."""
    from hydra import compose

    from pipeline import runner
    from pipeline.errors import ConfigError, PipelineError

    problems = []
    for num, overrides in enumerate(jobs):
        where = f"sweep job {num} ({' '.join(overrides) or 'no overrides'})"
        try:
            runner.planned(compose(config_name, overrides=overrides))
        except ConfigError as exc:
            problems += [f"{where}: {p}" for p in exc.problems]
        except PipelineError as exc:
            problems.append(f"{where}: {exc}")
    return problems


class CheckJobs(Callback):
    """Checks every job of a sweep before Hydra launches the first (here, or as a Slurm array)."""

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        jobs = job_overrides(config)
        if not jobs:
            return
        problems = job_problems(str(kwargs.get("config_name") or "config"), jobs)
        if problems:
            # Raised from a Hydra callback, an exception becomes Hydra's stripped traceback and exit 1: the
            # message is ours, and so is the exit (as for the run folder, pipeline/__main__.py).
            lines = "\n".join(f"  - {p}" for p in problems)
            print(f"error: the sweep has {len(problems)} problem(s), no job was run:\n{lines}", file=sys.stderr)
            raise SystemExit(2)
        log.info("sweep: the %d jobs' configs are checked", len(jobs))
