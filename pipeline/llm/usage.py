"""Usage accounting shared by a backend and the layers wrapped around it.

Whoever finally answers a request counts it: the backend counts what it
generated (and its tokens), the cache counts its hits. So ``requests`` is every
answer handed out and the token counts are what generation actually cost.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field, fields


@dataclass
class Usage:
    requests: int = 0  # answers handed out (generated + cache hits)
    cache_hits: int = 0  # answers served from the disk cache (no generation)
    generated: int = 0  # answers the backend produced (replayed answers count here too)
    errors: int = 0  # generations with finish_reason "error"
    retries: int = 0  # HTTP retries (openai backend)
    prompt_tokens: int = 0  # of generated answers only
    completion_tokens: int = 0  # of generated answers only
    seconds: float = 0.0  # wall time spent in the backend
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False, compare=False)

    def add(self, **counts: float) -> None:
        with self._lock:  # the openai backend counts retries from its worker threads
            for name, value in counts.items():
                setattr(self, name, getattr(self, name) + value)

    def count_generated(self, gens, seconds: float = 0.0) -> None:
        self.add(
            requests=len(gens),
            generated=len(gens),
            errors=sum(g.finish_reason == "error" for g in gens),
            prompt_tokens=sum(g.prompt_tokens for g in gens),
            completion_tokens=sum(g.completion_tokens for g in gens),
            seconds=seconds,
        )

    def to_dict(self) -> dict:
        with self._lock:
            out = {f.name: getattr(self, f.name) for f in fields(self) if not f.name.startswith("_")}
        out["seconds"] = round(out["seconds"], 3)
        return out
