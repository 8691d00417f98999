"""Checks of the shared config keys. Every problem is collected, then reported at once."""

from __future__ import annotations

import re

from omegaconf import DictConfig, ListConfig, OmegaConf

from pipeline.families import resolve_family

_RUN_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]*$")

# Keys that never change what a stage computes: excluded from its config hash.
SHARED_KEYS = ("stage", "run", "outputs_dir", "force", "workers", "plugins", "stages")


def check_shared(cfg: DictConfig) -> list[str]:
    problems: list[str] = []
    run = cfg.get("run")
    if not isinstance(run, str) or not _RUN_NAME.match(run):
        problems.append(f"run={run!r}: expected a name of letters, digits, '.', '_' or '-'")
    if not isinstance(cfg.get("outputs_dir"), str) or not cfg.outputs_dir:
        problems.append(f"outputs_dir={cfg.get('outputs_dir')!r}: expected a folder path")
    if not isinstance(cfg.get("force"), bool):
        problems.append(f"force={cfg.get('force')!r}: expected true or false")
    workers = cfg.get("workers")
    if not isinstance(workers, int) or isinstance(workers, bool) or workers < 1:
        problems.append(f"workers={workers!r}: expected a whole number >= 1")
    families = cfg.get("families")
    if not isinstance(families, (list, ListConfig)) or not families:
        problems.append(f"families={families!r}: expected a non-empty list such as [blocksworld]")
    else:
        for i, fam in enumerate(families):
            if not isinstance(fam, str):
                problems.append(f"families[{i}]={fam!r}: expected a family name or path")
                continue
            try:
                resolve_family(fam)
            except FileNotFoundError as exc:
                problems.append(f"families[{i}]: {exc}")
    planner = cfg.get("planner")
    if planner is not None:
        from pipeline.planners import MODES

        if planner.get("mode") not in MODES:
            problems.append(f"planner.mode={planner.get('mode')!r}: expected one of {', '.join(MODES)}")
        timeout = planner.get("timeout")
        if not isinstance(timeout, (int, float)) or isinstance(timeout, bool) or timeout <= 0:
            problems.append(f"planner.timeout={timeout!r}: expected seconds > 0")
        memory = planner.get("memory_mb")
        if not isinstance(memory, int) or isinstance(memory, bool) or memory < 64:
            problems.append(f"planner.memory_mb={memory!r}: expected a whole number of MB >= 64")
    return problems


def stage_config(cfg: DictConfig, keys: tuple[str, ...] | None, ignore: tuple[str, ...] = ()) -> dict:
    """The resolved part of the config that determines a stage's results (hashed into its manifest).

    ``ignore`` lists dotted keys inside those (``train.dpo``) that do not change this stage's
    results, so that, say, a DPO setting does not make a finished sft stage look out of date.
    """
    full = OmegaConf.to_container(cfg, resolve=True)
    assert isinstance(full, dict)
    full.pop("hydra", None)
    if keys is None:
        out = {k: v for k, v in full.items() if k not in SHARED_KEYS}
    else:
        out = {k: full[k] for k in keys if k in full}
    for dotted in ignore:
        *parents, last = dotted.split(".")
        node = out
        for part in parents:
            node = node.get(part) if isinstance(node, dict) else None
        if isinstance(node, dict):
            node.pop(last, None)
    return out
