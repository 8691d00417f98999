"""Fake backends that count their calls, for the cache and record tests."""

from __future__ import annotations

from pipeline.llm import Generation
from pipeline.llm.base import Backend


class CountingBackend(Backend):
    """Answers "<last user message> #<seed>"; remembers every row it was asked for."""

    backend = "fake"

    def __init__(self, model="fake-model", fail_on=None):
        super().__init__(model)
        self.calls: list[tuple[str, int]] = []
        self.fail_on = fail_on

    def _generate(self, chats, params, seeds):
        out = []
        for chat, seed in zip(chats, seeds, strict=False):
            last = chat[-1]["content"]
            self.calls.append((last, seed))
            if self.fail_on and self.fail_on in last:
                out.append(Generation.failed("scripted failure"))
            else:
                out.append(Generation(f"{last} #{seed}", len(last.split()), 2, "stop"))
        return out


class ForeignLLM:
    """An LLM that only has the protocol (no generate_seeded, no usage)."""

    backend = "foreign"
    model = "foreign-model"

    def __init__(self):
        self.calls: list[tuple[str, int]] = []

    def generate(self, batch, params):
        out = []
        seen: dict[str, int] = {}
        for chat in batch:
            last = chat[-1]["content"]
            k = seen.get(last, 0)
            seen[last] = k + 1
            self.calls.append((last, params.seed + k))
            out.append(Generation(f"{last} #{params.seed + k}", 1, 1, "stop"))
        return out


def chat(text: str, system: str | None = None) -> list[dict]:
    msgs = [{"role": "system", "content": system}] if system else []
    return msgs + [{"role": "user", "content": text}]
