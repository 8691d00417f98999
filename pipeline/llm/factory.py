"""make_llm: from an llm config to a ready LLM, with its cache and recorder around it.

Layers, inside out: the backend, then the disk cache (``cache_dir``), then the
recorder (``record``). The recorder is outermost so that a recording holds
every answer the run was given, cache hits included, and replays it whole.
All layers share one ``Usage``, exposed as ``llm.usage``.
"""

from __future__ import annotations

from pipeline.llm.cache import CachedLLM
from pipeline.llm.config import resolve
from pipeline.llm.record import RecordingLLM


def make_backend(cfg: dict, trust_remote_code: bool = False):
    b = cfg["backend"]
    template = dict(cfg.get("chat_template_kwargs") or {})
    if b == "replay":
        from pipeline.llm.replay import ReplayBackend

        return ReplayBackend(cfg["replay_file"], model=cfg.get("model"), chat_template_kwargs=template)
    if b == "transformers":
        from pipeline.llm.transformers_backend import TransformersBackend

        return TransformersBackend(
            cfg["model"],
            cfg["device"],
            cfg["dtype"],
            cfg["batch_size"],
            chat_template_kwargs=template,
            trust_remote_code=trust_remote_code,
        )
    if b == "openai":
        from pipeline.llm.openai_backend import OpenAIBackend

        return OpenAIBackend(
            cfg["model"],
            cfg["base_url"],
            cfg.get("api_key_env"),
            cfg["concurrency"],
            cfg["timeout"],
            cfg["max_retries"],
            cfg["retry_backoff"],
            cfg["retry_backoff_max"],
            chat_template_kwargs=template,
            concurrency_per_server=cfg.get("concurrency_per_server"),
            read_timeout=cfg["read_timeout"],
            stream=cfg["stream"],
        )
    if b == "vllm":
        from pipeline.llm.vllm_backend import VLLMBackend

        return VLLMBackend(
            cfg["model"],
            cfg["dtype"],
            cfg["tensor_parallel_size"],
            cfg["gpu_memory_utilization"],
            cfg.get("max_model_len"),
            chat_template_kwargs=template,
            trust_remote_code=trust_remote_code,
        )
    raise AssertionError(b)  # resolve() admits only the backends above


def make_llm(cfg, trust_remote_code: bool = False):
    """An LLM for an llm config (DictConfig or dict shaped like conf/llm/*.yaml, or a run config with ``llm``).

    ``trust_remote_code``: the run's key of that name; a local model folder's own code runs only when it is true.
    """
    cfg = resolve(cfg)
    llm = make_backend(cfg, trust_remote_code)
    if cfg.get("cache_dir"):
        llm = CachedLLM(llm, cfg["cache_dir"])
    if cfg.get("record"):
        llm = RecordingLLM(llm, cfg["record"])
    return llm
