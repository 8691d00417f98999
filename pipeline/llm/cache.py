"""A disk cache in front of any LLM: a rerun of the same requests costs no generation.

One small JSON file per request, ``<cache_dir>/<key[:2]>/<key>.json``, written
atomically (temp file + rename), so concurrent or interrupted runs never leave
half an entry. The key hashes the backend name and the request (model,
messages, sampling parameters with the row's seed). Failed generations are not
cached: they are transient and a rerun should try again.
"""

from __future__ import annotations

import json
from pathlib import Path

from pipeline.io import atomic_write_json, content_hash
from pipeline.llm.base import Layer, generate_rows, inner_template_kwargs, inner_usage
from pipeline.llm.types import Generation, SamplingParams, request


def cache_key(backend: str, req: dict) -> str:
    return content_hash({"backend": backend, "request": req}, 32)


class CachedLLM(Layer):
    def __init__(self, inner, cache_dir: str | Path):
        self.inner = inner
        self.backend, self.model = inner.backend, inner.model
        self.usage = inner_usage(inner)
        self.chat_template_kwargs = inner_template_kwargs(inner)
        self.dir = Path(cache_dir)
        self.dir.mkdir(parents=True, exist_ok=True)

    def _path(self, key: str) -> Path:
        return self.dir / key[:2] / f"{key}.json"

    def _load(self, key: str) -> Generation | None:
        try:
            entry = json.loads(self._path(key).read_text(encoding="utf-8"))
            return Generation(**entry["generation"])
        except (OSError, ValueError, KeyError, TypeError):
            return None  # absent or unreadable: a miss, rewritten below

    def generate_seeded(self, chats, params: SamplingParams, seeds):
        reqs = [
            request(self.model, chat, params, seed, self.chat_template_kwargs)
            for chat, seed in zip(chats, seeds, strict=False)
        ]
        keys = [cache_key(self.backend, r) for r in reqs]
        out = [self._load(k) for k in keys]
        misses = [i for i, g in enumerate(out) if g is None]
        if len(misses) < len(out):
            self.usage.add(requests=len(out) - len(misses), cache_hits=len(out) - len(misses))
        if misses:
            rows, row_seeds = [chats[i] for i in misses], [seeds[i] for i in misses]
            fresh = generate_rows(self.inner, rows, params, row_seeds, self.usage)
            for i, gen in zip(misses, fresh, strict=False):
                out[i] = gen
                if gen.finish_reason != "error":
                    atomic_write_json(
                        self._path(keys[i]),
                        {"key": keys[i], "backend": self.backend, "request": reqs[i], "generation": gen.to_dict()},
                    )
        return out
