"""The LLM layer: one protocol for batched chat generation, several backends, a disk cache, usage accounting.

    llm = make_llm(cfg.llm)                     # conf/llm/{replay,transformers,openai,vllm}.yaml
    gens = llm.generate([chat1, chat2], sampling_params(cfg.llm))
    gens[0].text, gens[0].completion_tokens, llm.usage.to_dict()

Modules: ``types`` (SamplingParams, Generation, LLM, request keys), ``usage``,
``base`` (what layers share), ``config`` (defaults and checks), ``factory``
(make_llm), one module per backend (``transformers_backend``,
``vllm_backend``, ``openai_backend``, ``replay``), ``cache`` and ``record``.
"""

from pipeline.errors import LLMError
from pipeline.llm.cache import CachedLLM
from pipeline.llm.config import sampling_params
from pipeline.llm.factory import make_llm
from pipeline.llm.record import RecordingLLM
from pipeline.llm.types import LLM, Generation, SamplingParams, request, request_key
from pipeline.llm.usage import Usage

__all__ = [
    "LLM",
    "CachedLLM",
    "Generation",
    "LLMError",
    "RecordingLLM",
    "SamplingParams",
    "Usage",
    "make_llm",
    "request",
    "request_key",
    "sampling_params",
]
