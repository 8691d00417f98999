"""llm: one schema per backend (conf/llm/<backend>.yaml), chosen by the ``backend`` key.

A key that only another backend has is allowed (it is left over from switching
``llm=...``, and ignored); a key that no backend has is a typo. ``model`` and
``replay_file`` may be null in the YAML: they are needed only when an LLM is
built (``make_llm``), not in a run whose stages use none.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from pipeline.schema.fields import MAX_SECONDS, choices, rule

DType = choices("DType", ("auto", "float32", "float16", "bfloat16"))
DEVICE = {"pattern": r"auto|cpu|cuda(:\d+)?", "expect": "auto, cpu, cuda or cuda:N"}


@dataclass
class Sampling:
    temperature: float = field(metadata=rule(min=0, expect="a number >= 0 (0 is greedy)"))
    top_p: float = field(metadata=rule(gt=0, max=1))
    max_new_tokens: int = field(metadata=rule(min=1))
    seed: int
    # Answers are cut before the first of these.
    stop: list[str] = field(metadata=rule(each=lambda s: None if s else "expected a non-empty text"))
    top_k: int = field(metadata=rule(min=0, expect="a whole number >= 0 (0: no top-k cut)"))
    min_p: float = field(metadata=rule(min=0, max=1))


@dataclass
class LLM:
    """The keys every backend has."""

    backend: str
    # A copy of every answer (for llm=replay later) and a cache: neither changes an answer.
    record: str | None = field(metadata=rule(min_len=1, speed=True, expect="a JSONL path"))
    cache_dir: str | None = field(metadata=rule(min_len=1, speed=True, expect="a folder path"))
    # Extra arguments of the tokenizer's chat template (Qwen3's enable_thinking): they change the prompt, so hashed.
    chat_template_kwargs: dict[str, Any]
    sampling: Sampling


@dataclass
class Replay(LLM):
    model: str | None = field(metadata=rule(min_len=1, expect="a model name"))
    replay_file: str | None = field(metadata=rule(min_len=1, needed="the JSONL of answers", expect="a JSONL path"))


@dataclass
class Transformers(LLM):
    model: str | None = field(metadata=rule(min_len=1, needed="a model folder", expect="a model folder"))
    device: str = field(metadata=rule(**DEVICE, speed=True))
    dtype: DType
    batch_size: int = field(metadata=rule(min=1, speed=True))


def _base_url(value: Any) -> str | None:
    """A URL, or a non-empty list of distinct URLs (a pool of servers)."""
    urls = value if isinstance(value, list) else [value]
    if not urls or not all(isinstance(u, str) and u.strip() for u in urls):
        return "expected the server's URL, such as http://127.0.0.1:8000/v1, or a non-empty list of such URLs"
    if len(set(urls)) < len(urls):
        return "expected distinct URLs (a server listed twice)"
    return None


@dataclass
class OpenAI(LLM):
    model: str | None = field(metadata=rule(min_len=1, needed="the served model's name", expect="a name"))
    # One server's URL, or a list of them: one pool of servers of one model (pipeline/llm/openai_backend.py).
    base_url: Any = field(metadata=rule(check=_base_url))
    api_key_env: str | None = field(metadata=rule(min_len=1, speed=True, expect="the name of an environment variable"))
    concurrency: int = field(metadata=rule(min=1, speed=True))
    # A request that times out is transient: asked again on a rerun, never cached. timeout: the whole request's
    # deadline; read_timeout: the longest silence in it (with stream, between two pieces of the answer).
    timeout: float = field(metadata=rule(gt=0, max=MAX_SECONDS, speed=True, expect="seconds > 0, at most a week"))
    read_timeout: float = field(metadata=rule(gt=0, max=MAX_SECONDS, speed=True, expect="seconds > 0, at most a week"))
    # Ask for the answer as server-sent events (false: one JSON body, for a server that refuses "stream").
    stream: bool = field(metadata=rule(speed=True))
    max_retries: int = field(metadata=rule(min=0, speed=True))
    retry_backoff: float = field(metadata=rule(gt=0, speed=True))
    retry_backoff_max: float = field(metadata=rule(gt=0, speed=True))
    # The most requests in flight on one server of base_url (null: no bound but concurrency, the whole pool's).
    concurrency_per_server: int | None = field(metadata=rule(min=1, speed=True))


@dataclass
class VLLM(LLM):
    model: str | None = field(metadata=rule(min_len=1, needed="a model folder or hub id", expect="a model folder"))
    dtype: DType
    tensor_parallel_size: int = field(metadata=rule(min=1, speed=True))
    gpu_memory_utilization: float = field(metadata=rule(gt=0, max=1, speed=True))
    max_model_len: int | None = field(metadata=rule(min=1))  # a prompt longer than this is refused: it changes answers


BACKENDS: dict[str, type[LLM]] = {"replay": Replay, "transformers": Transformers, "openai": OpenAI, "vllm": VLLM}
