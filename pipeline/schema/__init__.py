"""The config schema: one dataclass per config group, registered with Hydra's ConfigStore.

The schemas say what each key accepts (its type, an Enum of choices, bounds,
and small declarative rules: :mod:`pipeline.schema.fields`) and which keys only
change speed (not hashed). They have no defaults: those live in ``conf/``.

The ConfigStore is the registry: the built-in groups are stored under
``schema/<group>`` (the llm group's backends under ``schema/llm/<backend>``),
the shared top-level keys as ``schema``. A plugin registers the schema of its
own top-level group the same way, ``register("count", CountSchema)``, and its
keys are then checked like the built-in ones (a task kind registers its group's
schema when the kind registry imports it, and may add keys of its own to a shared
group with :func:`register_keys`: its report settings); a plugin stage that registers
none may still have its group, when it lists it in ``config_keys`` (its own
``validate_config`` checks it then); likewise a training stage's block ``train.<stage>``.

The composed config is not merged onto these schemas (Hydra's structured-config
way): that stops at the first problem and converts values. Instead
:func:`check_run` walks the plain config once and reports every problem.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Mapping
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import OmegaConf

from pipeline.schema import cot, executor, gen_domains, llm, planner, report, root, sample, solve, train
from pipeline.schema import eval as eval_
from pipeline.schema.build import as_node, build
from pipeline.schema.check import Variants, Walker, unhashed

GROUP = "schema"
TAG = "backend"  # the key that picks one of a group's variants (the llm group's only, today)


def register(name: str, schema: type) -> None:
    """Register the schema of the top-level config group ``name`` (a plugin's, or a built-in one)."""
    ConfigStore.instance().store(group=GROUP, name=name, node=schema)


def register_keys(name: str, keys: type) -> None:
    """Add the fields of the dataclass ``keys`` to the registered schema of group ``name``: a task kind's own keys
    in a shared group (its report section's settings in ``report``). The group's schema becomes a dataclass with
    both sets of fields; registering keys it has already changes nothing."""
    base = OmegaConf.get_type(ConfigStore.instance().repo[GROUP][f"{name}.yaml"].node)
    if {f.name for f in dataclasses.fields(keys)} <= {f.name for f in dataclasses.fields(base)}:
        return
    merged = type(base.__name__, (keys, base), {"__module__": base.__module__, "__doc__": base.__doc__})
    register(name, dataclasses.dataclass(merged))


def register_variants(name: str, options: Mapping[str, type]) -> None:
    """Register a group whose schema is picked by its ``backend`` key: one schema per value."""
    for option, schema in options.items():
        ConfigStore.instance().store(group=f"{GROUP}/{name}", name=option, node=schema)


def groups() -> dict[str, type | Variants]:
    """Every registered group's schema, by top-level key."""
    out: dict[str, type | Variants] = {}
    for entry, node in ConfigStore.instance().repo.get(GROUP, {}).items():
        if isinstance(node, dict):  # a folder of variants
            options = {name.removesuffix(".yaml"): OmegaConf.get_type(n.node) for name, n in node.items()}
            out[entry] = Variants(TAG, options)
        else:
            out[entry.removesuffix(".yaml")] = OmegaConf.get_type(node.node)
    return out


def root_schema() -> type:
    return OmegaConf.get_type(ConfigStore.instance().repo[f"{GROUP}.yaml"].node)


def check_run(
    config: Mapping[str, Any], stage_keys: Mapping[str, Iterable[str]] | None = None, unresolved: Iterable[str] = ()
) -> list[str]:
    """Every problem of a whole run config (plain, resolved); ``unresolved``: top-level keys left out
    because they did not resolve (reported already).

    ``stage_keys``: each registered stage's ``config_keys``. A top-level group that has no schema
    is allowed when a stage hashes it (a plugin stage's own group: its validate_config checks it);
    so is ``<group>.<stage>`` when the stage hashes a group whose schema has ``STAGE_BLOCKS``.
    """
    schemas = groups()
    hashed_by: dict[str, set[str]] = {}
    for stage, keys in (stage_keys or {}).items():
        for key in keys:
            hashed_by.setdefault(key, set()).add(stage)
    extra = {"": [k for k in hashed_by if k not in schemas]}
    extra |= {g: sorted(hashed_by.get(g, ())) for g, s in schemas.items() if getattr(s, "STAGE_BLOCKS", False)}
    skip = set(unresolved)
    w = Walker(extra=extra)
    w.fields(config, root_schema(), "", also=schemas, quiet=["hydra", *skip])
    for name, schema in schemas.items():
        if name in skip:
            continue
        if name not in config:
            w.problems.append(f"{name}: missing (the {name} group of conf/config.yaml)")
        else:
            w.node(config[name], schema, {}, name)
    return w.problems


def build_run(config: Mapping[str, Any], blocks: Mapping[str, type] | None = None) -> Any:
    """The typed run config of a plain config that :func:`check_run` passed: a :class:`~pipeline.schema.root.Root`
    whose groups are attributes of their schemas' types (``cfg.solve.ff``); a top-level key without a schema
    (a plugin stage's own group) is a read-only config node of its values. ``blocks``: schemas of extra keys
    by dotted path (``{"train.dpo": Dpo}``: a training method's own block)."""
    schemas = groups()
    root_keys = {f.name for f in dataclasses.fields(root_schema())}
    out = build({k: v for k, v in config.items() if k in root_keys}, root_schema(), "", blocks)
    for key, value in config.items():
        if key in root_keys or key == "hydra":
            continue
        setattr(out, key, build(value, schemas[key], key, blocks) if key in schemas else as_node(value))
    return out


def unhashed_keys(config: Mapping[str, Any]) -> list[str]:
    """Dotted paths of the keys in ``config`` that are marked speed or control (not hashed)."""
    out = [f.name for f in dataclasses.fields(root_schema()) if f.metadata.get("speed") or f.metadata.get("control")]
    for name, schema in groups().items():
        if name in config:
            out += [f"{name}.{p}" for p in unhashed(config[name], schema)]
    return out


ConfigStore.instance().store(name=GROUP, node=root.Root)
for _name, _schema in {
    "model": root.Model,
    "planner": planner.Planner,
    "gen_domains": gen_domains.GenDomains,
    "sample": sample.Sample,
    "solve": solve.Solve,
    "cot": cot.Cot,
    "train": train.Train,
    "eval": eval_.Eval,
    "report": report.Report,
    "executor": executor.Executor,
}.items():
    register(_name, _schema)
register_variants("llm", llm.BACKENDS)
