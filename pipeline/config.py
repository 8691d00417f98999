"""The run config: its check against the schema (every problem at once), and the part each stage hashes."""

from __future__ import annotations

import dataclasses
import os
import re
import tempfile
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from pipeline import schema
from pipeline.errors import ConfigError, OutputLocationError
from pipeline.families import family_problems
from pipeline.kinds import kinds

# conf/config.yaml's hydra.run.dir calls this resolver, so the run name and outputs_dir are checked
# before Hydra writes .hydra/ and pipeline.log (pipeline.__main__ turns its error into exit 2).
RUN_DIR_RESOLVER = "p2e_run_dir"


def plain(cfg: DictConfig) -> tuple[dict[str, Any], dict[str, str]]:
    """The config as plain resolved values, without Hydra's own node; and the problem of each top-level
    key whose interpolation failed (such a key is left out)."""
    out: dict[str, Any] = {}
    failed: dict[str, str] = {}
    for key in cfg:
        if key == "hydra":  # resolves only inside a Hydra run, and is no stage's input
            continue
        try:
            value = cfg[key]
            out[key] = OmegaConf.to_container(value, resolve=True) if OmegaConf.is_config(value) else value
        except OmegaConfBaseException as exc:
            failed[key] = f"{getattr(exc, 'full_key', None) or key}: {str(exc).splitlines()[0]}"
    return out, failed


def _stage_keys() -> dict[str, tuple[str, ...]]:
    """Each registered stage's hashed top-level keys (a plugin stage's own group among them)."""
    from pipeline.stages import registry

    return {name: tuple(cls.config_keys or ()) for name, cls in registry().items()}


def _stage_blocks() -> dict[str, type]:
    """The schemas of the registered stages' own blocks by dotted path (``train.grpo``: grpo's Method.block)."""
    from pipeline.stages import registry

    return {path: schema for cls in registry().values() for path, schema in cls.config_blocks.items()}


def _resolved(cfg: DictConfig) -> dict[str, Any]:
    """The config as plain resolved values; check_schema reports a key that does not resolve before any stage
    runs, so here one is only a bug."""
    values, failed = plain(cfg)
    if failed:
        raise ValueError(f"the config does not resolve: {'; '.join(failed.values())}")
    return values


def typed_config(cfg: DictConfig) -> Any:
    """The run's config as the schema's dataclasses (:func:`pipeline.schema.build_run`): what stages and kinds read
    (``ctx.cfg.solve.ff`` is a bool; a stage's own block is its dataclass). Only for a config that passed
    :func:`check_schema`; hashes are taken from the composed config, never from this."""
    kinds()  # the task kinds' groups and report keys are built as their schemas too
    return schema.build_run(_resolved(cfg), _stage_blocks())


def check_schema(cfg: DictConfig) -> list[str]:
    """Every problem of the config against the schema (pipeline.schema), each naming its dotted key.

    A top-level key without a schema is refused unless a registered stage lists it in
    ``config_keys`` (a plugin stage's own group, which its validate_config checks); a block
    ``train.<stage>`` likewise, when that stage hashes ``train`` (a training method's own settings).
    """
    kinds()  # the task kinds register their groups' schemas (the built-in ones when the registry is first read)
    values, failed = plain(cfg)
    problems = [*failed.values(), *schema.check_run(values, _stage_keys(), unresolved=failed)]
    if not any(p.startswith("families") for p in problems) and "families" in values:
        problems += family_problems(values["families"])  # a well-formed list: now whether each one exists
    return problems


def stage_config(cfg: DictConfig, keys: tuple[str, ...] | None, ignore: tuple[str, ...] = ()) -> dict:
    """The resolved part of the config that determines a stage's results (hashed into its manifest).

    ``keys``: the stage's top-level keys (None: all). Keys the schema marks as speed or
    control are dropped (``eval.batch_size`` does not rerun evaluate), and so are the
    dotted keys in ``ignore`` (``train.dpo``: a DPO setting does not make sft stale).
    """
    kinds()  # their schemas say which of their keys are not hashed
    full = _resolved(cfg)
    out = full if keys is None else {k: full[k] for k in keys if k in full}
    for dotted in (*schema.unhashed_keys(out), *ignore):
        *parents, last = dotted.split(".")
        node: Any = out
        for part in parents:
            node = node.get(part) if isinstance(node, dict) else None
        if isinstance(node, dict):
            node.pop(last, None)
    return out


def check_folder(path: Path, what: str) -> Path:
    """Create ``path`` (Hydra or the runner would next) and prove a file can be written in it."""
    try:
        path.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise OutputLocationError(f"{what} {path} is a file, not a folder") from None
    except OSError as exc:
        raise OutputLocationError(f"{what} {path} cannot be created: {exc.strerror or exc}") from None
    # Permission bits say nothing for root or on a read-only mount: only a real write tells.
    try:
        fd, probe = tempfile.mkstemp(dir=path, prefix=".write-test-")
    except OSError as exc:
        raise OutputLocationError(f"{what} {path} is not writable: {exc.strerror or exc}") from None
    os.close(fd)
    os.unlink(probe)
    return path


def run_name_problem(run: Any) -> str | None:
    """Why ``run`` is not a plain folder name (the schema's rule for it), or None."""
    meta = {f.name: f.metadata for f in dataclasses.fields(schema.root_schema())}["run"]
    if isinstance(run, str) and re.fullmatch(meta["pattern"], run):
        return None
    return f"run={run!r}: expected {meta['expect']} (a folder name under outputs_dir, no path)"


def run_dir(outputs_dir: Any, run: Any) -> str:
    """``<outputs_dir>/<run>``, created and writable; ConfigError/OutputLocationError otherwise."""
    problem = run_name_problem(run)
    if problem:
        raise ConfigError([problem])
    if not isinstance(outputs_dir, str) or not outputs_dir.strip():
        raise ConfigError([f"outputs_dir={outputs_dir!r}: expected a folder path"])
    check_folder(Path(outputs_dir), "outputs_dir")
    return str(check_folder(Path(outputs_dir) / run, "the run folder"))


OmegaConf.register_new_resolver(RUN_DIR_RESOLVER, run_dir, replace=True)
