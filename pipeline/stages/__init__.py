"""The stage registry.

A stage is a small class: a ``name``, the stages it ``requires``, the config
keys that change its results (``config_keys``, hashed into the manifest), an
optional ``validate_config`` returning every problem found, and ``run(ctx)``.
Stage modules register themselves with :func:`register`; ``STAGE_MODULES``
lists the built-in ones, imported when the registry is first read.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, ClassVar

from omegaconf import DictConfig

if TYPE_CHECKING:
    from pipeline.runner import StageContext

# Built-in stage modules, in the order of the chain (`stage=all` runs them in this order).
STAGE_MODULES: list[str] = [
    "pipeline.stages.gen_domains",
    "pipeline.stages.sample_problems",
    "pipeline.stages.solve",
    "pipeline.stages.make_cot",
    "pipeline.stages.sft",
    "pipeline.stages.dpo",
    "pipeline.stages.cpo",
    "pipeline.stages.evaluate",
    "pipeline.stages.report",
]

_REGISTRY: dict[str, type["Stage"]] = {}
_loaded = False


class Stage:
    name: ClassVar[str]
    requires: ClassVar[tuple[str, ...]] = ()
    # Top-level config keys whose values change this stage's results; None means all but the shared ones.
    config_keys: ClassVar[tuple[str, ...] | None] = None
    # Dotted keys inside config_keys that do not change this stage's results (not hashed).
    config_ignore: ClassVar[tuple[str, ...]] = ()
    records_file: ClassVar[str] = "records.jsonl"
    # None: the store is only a cache of finished work and the stage writes rejected.jsonl itself.
    rejected_file: ClassVar[str | None] = "rejected.jsonl"

    def validate_config(self, cfg: DictConfig) -> list[str]:
        """Every problem with the stage's part of the config (empty when fine)."""
        return []

    def config_ignored(self, cfg: DictConfig) -> tuple[str, ...]:
        """Dotted keys not hashed for this stage: ``config_ignore`` plus any the config makes irrelevant."""
        return self.config_ignore

    def upstream(self, cfg: DictConfig) -> tuple[str, ...]:
        """The stages whose outputs this run of the stage reads: ``requires`` plus any the config adds.

        Their manifests must exist, and their hashes go into this stage's manifest, so that
        ``stage=all`` reruns it when one of them changed (e.g. evaluate after sft was retrained).
        """
        return self.requires

    def run(self, ctx: "StageContext") -> dict | None:
        """Do the work; may return a summary dict that goes into the manifest."""
        raise NotImplementedError


def register(cls: type[Stage]) -> type[Stage]:
    if not getattr(cls, "name", None):
        raise TypeError(f"{cls.__name__} has no stage name")
    _REGISTRY[cls.name] = cls
    return cls


def _load_builtin() -> None:
    global _loaded
    if not _loaded:
        _loaded = True
        for module in STAGE_MODULES:
            importlib.import_module(module)


def registry() -> dict[str, type[Stage]]:
    _load_builtin()
    return dict(_REGISTRY)


def chain() -> list[str]:
    """The registered stages in chain order (built-in order first, then plugins in registration order)."""
    return list(registry())


def unregister(name: str) -> None:
    """Remove a stage (for tests that register their own)."""
    _REGISTRY.pop(name, None)
