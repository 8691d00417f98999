"""The kinds' own config groups in a run: which are used (hashed, handed to the kind) and which are not.

Apart from the kind registry because it reads the run's family folders (:mod:`pipeline.families`), which
ask the registry what a folder of their kind must hold: one direction each, no import cycle.
"""

from __future__ import annotations

from omegaconf import OmegaConf

from pipeline.errors import ConfigError, PipelineError
from pipeline.families import load_family
from pipeline.kinds import kind_groups, kinds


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
    """The own config groups of the run's kinds, as plain dicts (``settings[group]`` of the kinds' methods)."""
    unused = unused_groups(cfg)
    return {g: OmegaConf.to_container(cfg[g], resolve=True) for g in kind_groups() if g not in unused}
