"""Record mode: wrap any LLM and append every answer it hands out to a JSONL replay file.

Each line is ``{"key", "request", "answer", "finish_reason", "prompt_tokens",
"completion_tokens", "error", "backend"}`` (see ``pipeline/llm/replay.py``); a
later run with ``llm=replay llm.replay_file=<that file>`` gets the same answers
for the same requests. Failed generations are recorded too, so the replay run
sees exactly what the recorded run saw. A key already in the file with the same
answer is not written again, so rerunning in record mode does not grow it.
"""

from __future__ import annotations

import json
import threading
from pathlib import Path

from pipeline.io import read_jsonl
from pipeline.llm.base import Layer, generate_rows, inner_template_kwargs, inner_usage
from pipeline.llm.types import request, request_key


class RecordingLLM(Layer):
    def __init__(self, inner, path: str | Path):
        self.inner = inner
        self.backend, self.model = inner.backend, inner.model
        self.usage = inner_usage(inner)
        self.chat_template_kwargs = inner_template_kwargs(inner)
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        # repair: a line cut short by an interrupted run is dropped, not fatal.
        self._known = {r.get("key"): r.get("answer") for r in read_jsonl(self.path, repair=True) if isinstance(r, dict)}
        self._lock = threading.Lock()

    def generate_seeded(self, chats, params, seeds):
        gens = generate_rows(self.inner, chats, params, seeds, self.usage)
        lines = []
        for chat, seed, gen in zip(chats, seeds, gens, strict=False):
            req = request(self.model, chat, params, seed, self.chat_template_kwargs)
            key = request_key(req)
            if key in self._known and self._known[key] == gen.text:
                continue
            self._known[key] = gen.text
            line = {
                "key": key,
                "request": req,
                "answer": gen.text,
                "finish_reason": gen.finish_reason,
                "prompt_tokens": gen.prompt_tokens,
                "completion_tokens": gen.completion_tokens,
                "backend": self.backend,
            }
            if gen.error is not None:
                line["error"] = gen.error
            lines.append(json.dumps(line, ensure_ascii=False) + "\n")
        if lines:
            with self._lock, open(self.path, "a", encoding="utf-8") as f:
                f.write("".join(lines))  # one write per batch: lines of concurrent batches do not interleave
                f.flush()
        return gens
