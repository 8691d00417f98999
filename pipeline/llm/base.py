"""The base every backend and wrapper layer shares.

``generate(batch, params)`` checks the chats and gives every row its seed
(see ``row_seeds``); the layers then talk to each other through
``generate_seeded(chats, params, seeds)``, so a cache answering only the
misses of a batch still asks the backend for the same rows with the same seeds.
"""

from __future__ import annotations

import time
from dataclasses import replace

from pipeline.llm.types import Generation, SamplingParams, normalize_chat, row_seeds
from pipeline.llm.usage import Usage


class Layer:
    backend: str
    model: str
    usage: Usage
    # Extra keyword arguments of the tokenizer's apply_chat_template (Qwen3's enable_thinking): the backend applies
    # them, every layer puts them in the requests it keys on. Never mutated: a shared empty default is safe.
    chat_template_kwargs: dict = {}  # noqa: RUF012

    def generate(self, batch: list[list[dict]], params: SamplingParams) -> list[Generation]:
        chats = [normalize_chat(chat, i) for i, chat in enumerate(batch)]
        if not chats:
            return []
        return self.generate_seeded(chats, params, row_seeds(chats, params))

    def generate_seeded(self, chats: list[list[dict]], params: SamplingParams, seeds: list[int]) -> list[Generation]:
        raise NotImplementedError


class Backend(Layer):
    """A layer that produces answers itself: subclasses implement ``_generate``; usage is counted here."""

    def __init__(self, model: str, usage: Usage | None = None, chat_template_kwargs: dict | None = None):
        self.model = model
        self.usage = usage if usage is not None else Usage()
        self.chat_template_kwargs = dict(chat_template_kwargs or {})

    def generate_seeded(self, chats, params, seeds):
        start = time.monotonic()
        gens = self._generate(chats, params, seeds)
        assert len(gens) == len(chats), f"{self.backend} backend returned {len(gens)} answers for {len(chats)} chats"
        self.usage.count_generated(gens, time.monotonic() - start)
        return gens

    def _generate(self, chats: list[list[dict]], params: SamplingParams, seeds: list[int]) -> list[Generation]:
        raise NotImplementedError


def generate_rows(
    inner, chats: list[list[dict]], params: SamplingParams, seeds: list[int], usage: Usage | None = None
) -> list[Generation]:
    """Ask any LLM for these rows with these seeds.

    Our own layers take the seeds directly. A foreign object that only has
    ``generate`` is asked once per distinct seed: identical chats never share a
    seed, so inside one such call every row gets exactly that seed back.
    """
    if hasattr(inner, "generate_seeded"):
        return inner.generate_seeded(chats, params, seeds)
    start = time.monotonic()
    out: list[Generation | None] = [None] * len(chats)
    for seed in dict.fromkeys(seeds):
        idx = [i for i, s in enumerate(seeds) if s == seed]
        for i, g in zip(idx, inner.generate([chats[i] for i in idx], replace(params, seed=seed)), strict=False):
            out[i] = g
    if usage is not None:
        usage.count_generated(out, time.monotonic() - start)
    return out  # type: ignore[return-value]


def inner_template_kwargs(inner) -> dict:
    """The chat template arguments of the layer below (none for a foreign LLM)."""
    return dict(getattr(inner, "chat_template_kwargs", None) or {})


def inner_usage(inner) -> Usage:
    """The usage a wrapper shares with our own layers; a fresh one for a foreign LLM (see generate_rows)."""
    return inner.usage if hasattr(inner, "generate_seeded") else Usage()
