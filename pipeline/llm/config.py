"""The llm config: defaults from conf/llm/<backend>.yaml, the caller's keys over them, checked by the schema.

All defaults live in the YAML files, not here: ``make_llm({"backend":
"openai", "model": "m"})`` means conf/llm/openai.yaml with those two keys
changed, exactly what ``llm=openai llm.model=m`` gives under Hydra. What each
key accepts is the schema's (pipeline/schema/llm.py): a key that no backend
knows is a typo and an error; a key that only another backend knows (left
over from switching ``llm.backend``) is ignored.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from pathlib import Path

import yaml
from omegaconf import DictConfig, OmegaConf

from pipeline import schema
from pipeline.errors import ConfigError
from pipeline.llm.types import SamplingParams
from pipeline.models.context import budget_problems
from pipeline.schema.check import check, field_names
from pipeline.schema.llm import Sampling

CONF_DIR = Path(__file__).resolve().parents[2] / "conf" / "llm"


def _plain(cfg) -> dict:
    if isinstance(cfg, DictConfig) and "backend" not in cfg and "llm" in cfg:
        cfg = cfg.llm  # before resolving: the run config's hydra keys resolve only inside a Hydra run
    if isinstance(cfg, DictConfig):
        cfg = OmegaConf.to_container(cfg, resolve=True)
    if not isinstance(cfg, Mapping):
        raise ConfigError([f"llm: expected a mapping, got {type(cfg).__name__}"])
    cfg = copy.deepcopy(dict(cfg))
    if "backend" not in cfg and isinstance(cfg.get("llm"), Mapping):  # the whole run config was passed
        cfg = dict(cfg["llm"])
    return cfg


def defaults(backend: str) -> dict:
    path = CONF_DIR / f"{backend}.yaml"
    if not path.is_file():  # installed without the conf/ folder: the caller's config must be complete
        return {}
    return yaml.safe_load(path.read_text(encoding="utf-8")) or {}


def _merged(cfg: dict) -> dict:
    """The backend's YAML with the caller's keys over it (``sampling`` key by key)."""
    backend = cfg.get("backend")
    base = defaults(backend) if isinstance(backend, str) and backend in schema.llm.BACKENDS else {}
    merged = {**base, **cfg}
    if isinstance(base.get("sampling"), Mapping) and isinstance(cfg.get("sampling"), Mapping):
        merged["sampling"] = {**base["sampling"], **cfg["sampling"]}
    return merged


def _checked(cfg) -> tuple[dict, list[str]]:
    merged = _merged(_plain(cfg))
    found = check(merged, schema.groups()["llm"], "llm", needed=True)
    return merged, found or context_problems(merged)


def context_problems(cfg: dict) -> list[str]:
    """A local model (transformers, vllm) must hold the generation budget (and vLLM's max_model_len) in its context."""
    if cfg.get("backend") not in ("transformers", "vllm"):
        return []  # a server or recorded answers: no folder of ours to read the context from
    return budget_problems(
        cfg.get("model"),
        "llm.model",
        int(cfg["sampling"]["max_new_tokens"]),
        "llm.sampling.max_new_tokens",
        cfg.get("max_model_len"),
        "llm.max_model_len",
    )


def problems(cfg) -> list[str]:
    """Every problem with an llm config that is about to be used (a stage's validate_config asks before any work)."""
    return _checked(cfg)[1]


def resolve(cfg) -> dict:
    """The complete, checked llm config as a plain dict (this backend's keys only); ``ConfigError`` otherwise."""
    merged, found = _checked(cfg)
    if found:
        raise ConfigError(found)
    own = field_names(schema.llm.BACKENDS[merged["backend"]])
    return {k: v for k, v in merged.items() if k in own}


def sampling_params(cfg) -> SamplingParams:
    """SamplingParams from an llm config (its ``sampling`` key), a whole run config, or a bare sampling mapping."""
    if isinstance(cfg, SamplingParams):
        return cfg
    d = _plain(cfg)
    if "backend" in d:
        s = resolve(d)["sampling"]
    else:
        s = {**(defaults("replay").get("sampling") or {}), **d}
        found = check(s, Sampling, "llm.sampling")
        if found:
            raise ConfigError(found)
    return SamplingParams(
        temperature=float(s["temperature"]),
        top_p=float(s["top_p"]),
        max_new_tokens=int(s["max_new_tokens"]),
        seed=int(s["seed"]),
        stop=tuple(s["stop"]),
        top_k=int(s["top_k"]),
        min_p=float(s["min_p"]),
    )
