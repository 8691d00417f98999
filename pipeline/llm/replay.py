"""Replay backend: answers come from a JSONL file, no model runs.

One file, one JSON object a line, every line with an ``"answer"`` string. A
line is one of three kinds, told apart by its keys:

1. Recorded (written by record mode, ``llm.record=FILE``)::

       {"key": "<request hash>", "request": {"model", "messages", "sampling"},
        "answer": "...", "finish_reason": "stop", "prompt_tokens": 12,
        "completion_tokens": 30, "error": null}

   Answers the request whose hash (``pipeline.llm.types.request_key``: model
   name, messages, sampling parameters with the row's seed) is ``key``. When a
   key appears twice the later line wins.

2. Matched (scripted by hand)::

       {"match": "<substring of the last user message>", "answer": "..."}

   Answers any request whose last user message contains the substring. Several
   lines with the same ``match`` are handed out in file order, one per request,
   and the last one repeats once they are used up: ``broken`` then ``fixed``
   scripts a first answer that fails and a repair that succeeds, however often
   the repair is asked. When several substrings match, the one first in the
   file wins; ``"match": ""`` matches everything.

3. Ordered (scripted by hand)::

       {"answer": "..."}

   Handed out in file order, one per request that no recorded or matched line
   answers; running out raises ``LLMError``.

A request is looked up in that order: recorded key, then matched, then ordered.
No answer at all raises ``LLMError`` naming the file and how to record one.
Scripted answers count tokens as whitespace-separated words (an estimate);
recorded lines carry the real counts.

With ``model: null`` the replay backend takes its model name from the file's
recorded requests (which must then name one model), so a replayed run reports
the model that was recorded; scripted-only files give the name ``replay``.
"""

from __future__ import annotations

import threading
from pathlib import Path

from pipeline.errors import LLMError
from pipeline.io import read_jsonl
from pipeline.llm.base import Backend
from pipeline.llm.types import FINISH_REASONS, Generation, apply_stop, request, request_key
from pipeline.llm.usage import Usage


def _words(text: str) -> int:
    return len(text.split())


def _last_user(chat: list[dict]) -> str:
    return next((m["content"] for m in reversed(chat) if m["role"] == "user"), "")


class ReplayBackend(Backend):
    backend = "replay"

    def __init__(
        self,
        replay_file: str | Path,
        model: str | None = None,
        usage: Usage | None = None,
        chat_template_kwargs: dict | None = None,
    ):
        self.file = Path(replay_file)
        if not self.file.is_file():
            raise LLMError(
                f"replay file {self.file} does not exist: record one with `llm=<backend> llm.record={self.file}` "
                "or write scripted answers (formats: pipeline/llm/replay.py)"
            )
        self.keyed: dict[str, dict] = {}
        self.matched: dict[str, list[dict]] = {}  # insertion order = file order of first appearance
        self.ordered: list[dict] = []
        models: set[str] = set()
        for lineno, line in enumerate(read_jsonl(self.file), 1):
            where = f"{self.file}: record {lineno}"
            if not isinstance(line, dict) or not isinstance(line.get("answer"), str):
                raise LLMError(f'{where}: expected an object with an "answer" string')
            if line.get("finish_reason", "stop") not in FINISH_REASONS:
                raise LLMError(f"{where}: finish_reason must be one of {', '.join(FINISH_REASONS)}")
            if "key" in line and "match" in line:
                raise LLMError(f'{where}: a line has a "key" or a "match", not both')
            if "key" in line:
                self.keyed[str(line["key"])] = line
                req_model = (line.get("request") or {}).get("model")
                if req_model is not None:
                    models.add(str(req_model))
            elif "match" in line:
                if not isinstance(line["match"], str):
                    raise LLMError(f'{where}: "match" must be a string')
                self.matched.setdefault(line["match"], []).append(line)
            else:
                self.ordered.append(line)
        if model is None:
            if len(models) > 1:
                names = ", ".join(sorted(models))
                raise LLMError(f"{self.file} holds answers of several models ({names}): set llm.model")
            model = models.pop() if models else "replay"
        # A recorded run's chat template arguments are part of its keys: replaying it needs the same ones.
        super().__init__(model, usage, chat_template_kwargs)
        self._match_used = {m: 0 for m in self.matched}
        self._ordered_used = 0
        self._lock = threading.Lock()

    def _answer(self, chat: list[dict], params, seed: int) -> Generation:
        req = request(self.model, chat, params, seed, self.chat_template_kwargs)
        key = request_key(req)
        line = self.keyed.get(key)
        if line is not None:
            return Generation(
                text=line["answer"],
                prompt_tokens=int(line.get("prompt_tokens", 0)),
                completion_tokens=int(line.get("completion_tokens", 0)),
                finish_reason=line.get("finish_reason", "stop"),
                error=line.get("error"),
            )
        last_user = _last_user(chat)
        with self._lock:
            line = self._next_matched(last_user) or self._next_ordered()
        if line is None:
            raise LLMError(
                f"no answer in {self.file} for request {key} (model {self.model!r}, last user message "
                f"{last_user[:60]!r}): record it with `llm=<backend> llm.record={self.file}` on a run with a real "
                "model, or add a scripted line (formats: pipeline/llm/replay.py)"
            )
        text, stopped = apply_stop(line["answer"], params.stop)
        return Generation(
            text=text,
            prompt_tokens=sum(_words(m["content"]) for m in chat),
            completion_tokens=_words(text),
            finish_reason="stop" if stopped else line.get("finish_reason", "stop"),
            error=line.get("error"),
        )

    def _next_matched(self, last_user: str) -> dict | None:
        for sub, lines in self.matched.items():
            if sub in last_user:
                used = self._match_used[sub]
                self._match_used[sub] = used + 1
                return lines[min(used, len(lines) - 1)]  # the last one repeats
        return None

    def _next_ordered(self) -> dict | None:
        if self._ordered_used >= len(self.ordered):
            if self.ordered:
                raise LLMError(
                    f"the {len(self.ordered)} ordered answers in {self.file} ran out at request "
                    f'{self._ordered_used + 1}: add more {{"answer": ...}} lines'
                )
            return None
        self._ordered_used += 1
        return self.ordered[self._ordered_used - 1]

    def _generate(self, chats, params, seeds):
        return [self._answer(chat, params, seed) for chat, seed in zip(chats, seeds, strict=False)]
