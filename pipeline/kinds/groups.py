"""The kinds' own config groups in a run: which are used (hashed, handed to the kind) and which are not.

Apart from the kind registry because it reads the run's family folders (:mod:`pipeline.families`), which
ask the registry what a folder of their kind must hold: one direction each, no import cycle.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from omegaconf import OmegaConf

from pipeline.errors import ConfigError, PipelineError
from pipeline.families import load_family
from pipeline.kinds import kind_groups, kinds
from pipeline.schema.build import build
from pipeline.schema.check import check

CONF_DIR = Path(__file__).resolve().parents[2] / "conf"


def unused_groups(cfg) -> tuple[str, ...]:
    """The config groups of kinds no family of the run has: not hashed (a grid setting does not make a PDDL run stale).

    A family that cannot be read counts as PDDL here; the stages' checks report it.
    """
    used = set()
    for ref in cfg.get("families") or ():
        try:
            used.add(load_family(str(ref), require_domain=False).kind)
        except (PipelineError, ConfigError, FileNotFoundError):
            continue
    own = {k.config_group for name, k in kinds().items() if name in used and k.config_group}
    return tuple(g for g in kind_groups() if g not in own)


def kind_settings(cfg) -> dict[str, dict]:
    """The own config groups of the run's kinds, as plain dicts: what an item's key holds (hashed as composed)."""
    unused = unused_groups(cfg)
    return {g: OmegaConf.to_container(cfg[g], resolve=True) for g in kind_groups() if g not in unused}


def kind_configs(cfg, typed) -> dict[str, Any]:
    """The own config groups of the run's kinds, typed (``typed``: the run's :func:`pipeline.config.typed_config`):
    what the kinds' methods read as ``settings[group]`` (``settings["grid"].rules.max_steps`` is an int)."""
    unused = unused_groups(cfg)
    return {g: getattr(typed, g) for g in kind_groups() if g not in unused}


def _schemas() -> dict[str, type]:
    """Each kind's own config group and its schema (the kinds that have both)."""
    return {k.config_group: k.config_schema for k in kinds().values() if k.config_group and k.config_schema}


def _built(values: dict, schema: type, group: str, path: str) -> tuple[list[str], Any]:
    """(the problems of ``values`` against ``schema``, each named from ``path``; the typed object when there are
    none)."""
    problems = check(values, schema, path, needed=True)
    return problems, None if problems else build(values, schema, group)


def with_settings(cfg, settings: dict, where: str) -> tuple[dict[str, dict], dict[str, Any]]:
    """The run's kind groups with ``settings`` (a partial group per key, ``{"grid": {"subgoals": "model"}}``) merged
    on: (plain, for keys; typed, for the kinds). A group no kind of the run has, or a value its schema refuses, is a
    :class:`ConfigError` naming ``where`` (the config path of ``settings``)."""
    plain, schemas = kind_settings(cfg), _schemas()
    problems, typed = [], {}
    for group, over in settings.items():
        if group not in plain or group not in schemas:
            used = ", ".join(sorted(plain)) or "none"
            problems.append(f"{where}.{group}: not a config group of this run's task kinds (theirs: {used})")
            continue
        if not isinstance(over, dict):
            problems.append(f"{where}.{group}={over!r}: expected a mapping of {group} keys")
            continue
        values = OmegaConf.to_container(OmegaConf.merge(plain[group], over), resolve=True)
        found, built = _built(values, schemas[group], group, f"{where}.{group}")
        if found:
            problems += found
            continue
        plain[group], typed[group] = values, built
    if problems:
        raise ConfigError(problems)
    return {g: plain[g] for g in settings}, typed


def _composed(group: str, experiment: str):
    """The group of ``experiment=NAME`` as Hydra composes the run's config (an experiment may build on another)."""
    from hydra import compose, initialize_config_dir

    if not (CONF_DIR / "experiment" / f"{experiment}.yaml").is_file():
        raise ConfigError([f"experiment={experiment}: no {CONF_DIR / 'experiment' / experiment}.yaml"])
    with initialize_config_dir(str(CONF_DIR), version_base="1.3"):
        cfg = compose("config", overrides=[f"experiment={experiment}"])
    return OmegaConf.create(OmegaConf.to_container(cfg[group], resolve=True))


def group_config(group: str, overrides: dict[str, Any] | None = None, experiment: str | None = None) -> Any:
    """A kind's group as ``conf/<group>/default.yaml`` sets it (``experiment``: as that experiment composes it, its
    defaults list included), with ``overrides`` (dotted keys), typed: what code outside a run (tests, benchmarks)
    hands the kind, so the YAML stays the one home of the defaults. A bad override is a :class:`ConfigError`
    naming its key."""
    schema = _schemas().get(group)
    if schema is None:
        raise ConfigError([f"no task kind has the config group {group!r} with a schema"])
    default = CONF_DIR / group / "default.yaml"
    node = OmegaConf.load(default) if default.is_file() else OmegaConf.create({})
    if experiment is not None:
        node = _composed(group, experiment)
    for dotted, value in (overrides or {}).items():
        OmegaConf.update(node, dotted, value, merge=False)
    problems, built = _built(OmegaConf.to_container(node, resolve=True), schema, group, group)
    if problems:
        raise ConfigError(problems)
    return built
