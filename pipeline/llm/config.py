"""The llm config: defaults from conf/llm/<backend>.yaml, the caller's keys over them, every problem at once.

All defaults live in the YAML files, not here: ``make_llm({"backend":
"openai", "model": "m"})`` means conf/llm/openai.yaml with those two keys
changed, exactly what ``llm=openai llm.model=m`` gives under Hydra. A key that
no backend knows is a typo and an error; a key that only another backend knows
(left over from switching ``llm.backend``) is ignored.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from pathlib import Path

import yaml
from omegaconf import DictConfig, OmegaConf

from pipeline.errors import ConfigError
from pipeline.llm.transformers_backend import DTYPES
from pipeline.llm.types import SamplingParams

CONF_DIR = Path(__file__).resolve().parents[2] / "conf" / "llm"
BACKENDS = ("replay", "transformers", "openai", "vllm")
SAMPLING_KEYS = ("temperature", "top_p", "max_new_tokens", "seed", "stop")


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


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_num(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def check_sampling(s: Mapping, problems: list[str], prefix: str = "llm.sampling") -> None:
    for key in s:
        if key not in SAMPLING_KEYS:
            problems.append(f"{prefix}.{key}: unknown key; known: {', '.join(SAMPLING_KEYS)}")
    for key in SAMPLING_KEYS:
        if key not in s:
            problems.append(f"{prefix}.{key}: missing")
    t, p, n, seed, stop = (s.get(k) for k in SAMPLING_KEYS)
    if "temperature" in s and not (_is_num(t) and t >= 0):
        problems.append(f"{prefix}.temperature={t!r}: expected a number >= 0 (0 is greedy)")
    if "top_p" in s and not (_is_num(p) and 0 < p <= 1):
        problems.append(f"{prefix}.top_p={p!r}: expected a number in (0, 1]")
    if "max_new_tokens" in s and not (_is_int(n) and n >= 1):
        problems.append(f"{prefix}.max_new_tokens={n!r}: expected a whole number >= 1")
    if "seed" in s and not _is_int(seed):
        problems.append(f"{prefix}.seed={seed!r}: expected a whole number")
    if "stop" in s and not (isinstance(stop, (list, tuple)) and all(isinstance(x, str) and x for x in stop)):
        problems.append(f"{prefix}.stop={stop!r}: expected a list of non-empty strings")


def _check(cfg: dict, problems: list[str]) -> None:
    b = cfg["backend"]

    def need_str(key: str, what: str) -> None:
        if not isinstance(cfg.get(key), str) or not cfg[key]:
            problems.append(f"llm.{key}={cfg.get(key)!r}: the {b} backend needs {what}")

    def opt_str(key: str, what: str) -> None:
        if cfg.get(key) is not None and (not isinstance(cfg[key], str) or not cfg[key]):
            problems.append(f"llm.{key}={cfg[key]!r}: expected {what} or null")

    def whole(key: str, low: int) -> None:
        if not (_is_int(cfg.get(key)) and cfg[key] >= low):
            problems.append(f"llm.{key}={cfg.get(key)!r}: expected a whole number >= {low}")

    def positive(key: str) -> None:
        if not (_is_num(cfg.get(key)) and cfg[key] > 0):
            problems.append(f"llm.{key}={cfg.get(key)!r}: expected a number > 0")

    opt_str("record", "a JSONL path")
    opt_str("cache_dir", "a folder path")
    if b == "replay":
        need_str("replay_file", "replay_file: the JSONL of answers")
        opt_str("model", "a model name")
    if b in ("transformers", "vllm", "openai"):
        what = {"transformers": "a model folder", "vllm": "a model folder or hub id"}.get(b, "the served model's name")
        need_str("model", f"model: {what}")
    if b in ("transformers", "vllm") and cfg.get("dtype") not in DTYPES:
        problems.append(f"llm.dtype={cfg.get('dtype')!r}: expected one of {', '.join(DTYPES)}")
    if b == "transformers":
        device = cfg.get("device")
        if not (isinstance(device, str) and (device in ("auto", "cpu", "cuda") or device.startswith("cuda:"))):
            problems.append(f"llm.device={device!r}: expected auto, cpu, cuda or cuda:N")
        whole("batch_size", 1)
    if b == "openai":
        need_str("base_url", "base_url: the server's URL, such as http://127.0.0.1:8000/v1")
        opt_str("api_key_env", "the name of an environment variable")
        whole("concurrency", 1)
        whole("max_retries", 0)
        positive("timeout")
        positive("retry_backoff")
        positive("retry_backoff_max")
    if b == "vllm":
        whole("tensor_parallel_size", 1)
        u = cfg.get("gpu_memory_utilization")
        if not (_is_num(u) and 0 < u <= 1):
            problems.append(f"llm.gpu_memory_utilization={u!r}: expected a number in (0, 1]")
        if cfg.get("max_model_len") is not None:
            whole("max_model_len", 1)


def resolve(cfg) -> dict:
    """The complete, checked llm config as a plain dict; ``ConfigError`` listing every problem otherwise."""
    cfg = _plain(cfg)
    backend = cfg.get("backend")
    if backend not in BACKENDS:
        raise ConfigError([f"llm.backend={backend!r}: expected one of {', '.join(BACKENDS)}"])
    merged = defaults(backend)
    known_elsewhere = {k for b in BACKENDS if b != backend for k in defaults(b)}
    have_yaml = bool(merged)  # without conf/ (an installed copy) the caller's keys are taken as they are
    problems: list[str] = []
    for key, value in cfg.items():
        if key == "sampling" and isinstance(value, Mapping):
            merged["sampling"] = {**(merged.get("sampling") or {}), **dict(value)}
        elif key in merged or not have_yaml:
            merged[key] = value
        elif key not in known_elsewhere:
            problems.append(f"llm.{key}: unknown key for backend {backend}; known: {', '.join(sorted(merged))}")
    if not isinstance(merged.get("sampling"), Mapping):
        problems.append(f"llm.sampling={merged.get('sampling')!r}: expected a mapping of {', '.join(SAMPLING_KEYS)}")
    else:
        check_sampling(merged["sampling"], problems)
    _check(merged, problems)
    if problems:
        raise ConfigError(problems)
    return merged


def sampling_params(cfg) -> SamplingParams:
    """SamplingParams from an llm config (its ``sampling`` key), a whole run config, or a bare sampling mapping."""
    if isinstance(cfg, SamplingParams):
        return cfg
    d = _plain(cfg)
    if "backend" in d:
        s = resolve(d)["sampling"]
    else:
        s = {**(defaults("replay").get("sampling") or {}), **d}
        problems: list[str] = []
        check_sampling(s, problems)
        if problems:
            raise ConfigError(problems)
    return SamplingParams(
        temperature=float(s["temperature"]),
        top_p=float(s["top_p"]),
        max_new_tokens=int(s["max_new_tokens"]),
        seed=int(s["seed"]),
        stop=tuple(s["stop"]),
    )
