"""The shapes every backend shares: sampling parameters, one generation, the LLM protocol, request keys.

A *request* is the backend-independent description of one chat to answer:
model name, messages and sampling parameters (with the row's seed). Its hash
keys the replay files and, with the backend's name added, the disk cache, so a
request means the same thing whichever layer looks at it.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from typing import Protocol, runtime_checkable

from pipeline.errors import LLMError
from pipeline.io import content_hash

ROLES = ("system", "user", "assistant")
FINISH_REASONS = ("stop", "length", "error")


@dataclass(frozen=True)
class SamplingParams:
    """How to sample. Defaults are type defaults only: the real ones live in conf/llm/*.yaml."""

    temperature: float = 0.0  # 0 means greedy
    top_p: float = 1.0
    max_new_tokens: int = 512
    seed: int = 0
    stop: tuple[str, ...] = ()  # text stops *before* the first of these; finish_reason "stop"
    top_k: int = 0  # sample among the k most likely tokens; 0: no such cut
    min_p: float = 0.0  # drop tokens less likely than min_p x the most likely one; 0: no such cut


# Sampling keys left out of a request at these values, so that requests (and the replay files and caches keyed on
# them) written before the keys existed keep their keys: a request states only the cuts it makes.
_NEUTRAL = {"top_k": 0, "min_p": 0.0}


@dataclass
class Generation:
    text: str
    prompt_tokens: int
    completion_tokens: int
    finish_reason: str  # "stop" | "length" | "error"
    error: str | None = None  # why this one request failed (finish_reason "error"); a batch never raises for it

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def failed(cls, message: str, prompt_tokens: int = 0) -> Generation:
        return cls(text="", prompt_tokens=prompt_tokens, completion_tokens=0, finish_reason="error", error=message)


@runtime_checkable
class LLM(Protocol):
    backend: str
    model: str

    def generate(self, batch: list[list[dict]], params: SamplingParams) -> list[Generation]: ...


def normalize_chat(chat: object, index: int = 0) -> list[dict]:
    """A chat as a list of {"role", "content"} with known roles and string contents (extra keys dropped)."""
    if not isinstance(chat, (list, tuple)) or not chat:
        raise LLMError(f"batch[{index}]: expected a non-empty list of messages, got {type(chat).__name__}")
    out = []
    for j, msg in enumerate(chat):
        role = msg.get("role") if isinstance(msg, dict) else None
        content = msg.get("content") if isinstance(msg, dict) else None
        if role not in ROLES or not isinstance(content, str):
            raise LLMError(
                f"batch[{index}][{j}]: expected {{'role': one of {'/'.join(ROLES)}, 'content': str}}, got {msg!r:.120}"
            )
        out.append({"role": role, "content": content})
    return out


def row_seeds(chats: list[list[dict]], params: SamplingParams) -> list[int]:
    """The seed of each row: ``seed + k`` for the k-th copy of an identical chat in the batch.

    Asking for the same chat n times in one batch means "n samples"; without
    this, per-request seeds (vLLM, servers) would give n identical answers and
    the cache would collapse them into one key.
    """
    seen: dict[str, int] = {}
    seeds = []
    for chat in chats:
        h = content_hash(chat, 32)
        k = seen.get(h, 0)
        seen[h] = k + 1
        seeds.append(params.seed + k)
    return seeds


def request(
    model: str, chat: list[dict], params: SamplingParams, seed: int, chat_template_kwargs: dict | None = None
) -> dict:
    """The backend-independent description of one row (what replay files store and key on).

    ``chat_template_kwargs`` (e.g. Qwen3's ``enable_thinking``) change the prompt the model sees, so they are part
    of the request when there are any.
    """
    sampling = asdict(replace(params, seed=seed))
    sampling["stop"] = list(params.stop)
    for key, neutral in _NEUTRAL.items():
        if sampling[key] == neutral:
            del sampling[key]
    out = {"model": model, "messages": chat, "sampling": sampling}
    if chat_template_kwargs:
        out["chat_template_kwargs"] = dict(sorted(chat_template_kwargs.items()))
    return out


def request_key(req: dict) -> str:
    """Key of a request in replay/record files: independent of the backend that answered it."""
    return content_hash(req, 32)


def apply_stop(text: str, stop: tuple[str, ...]) -> tuple[str, bool]:
    """Cut ``text`` before the earliest stop string (OpenAI's and vLLM's convention); say whether one was found."""
    cut = min((i for i in (text.find(s) for s in stop if s) if i >= 0), default=-1)
    return (text[:cut], True) if cut >= 0 else (text, False)
