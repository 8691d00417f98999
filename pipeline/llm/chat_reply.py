"""A chat completions reply as a Generation: a whole JSON body, or a stream of server-sent events.

With ``"stream": true`` an OpenAI-compatible server sends the answer as
server-sent events (``data: {...}`` lines, a blank line after each event,
``data: [DONE]`` at the end): each event's ``choices[0].delta.content`` is the
next piece of text, the last choice names its ``finish_reason``, and with
``stream_options: {include_usage: true}`` a final event with no choices carries
the token ``usage``. Both forms give the same Generation for the same answer.

A malformed reply is an error Generation, never an exception. A stream that
ends before its answer is finished raises :class:`StreamCut` and an ``error``
event raises :class:`StreamError`: the caller decides whether another try helps.
"""

from __future__ import annotations

import json
from collections.abc import Iterable

from pipeline.llm.types import Generation, apply_stop


class StreamCut(Exception):
    """The event stream ended before the answer's finish_reason or [DONE]."""


class StreamError(Exception):
    """The server sent an ``error`` event mid-stream; ``status`` is its code when it gave one."""

    def __init__(self, message: str, status: int | None):
        super().__init__(message)
        self.status = status


def snippet(raw: bytes | str, n: int = 200) -> str:
    text = raw.decode("utf-8", "replace") if isinstance(raw, bytes) else raw
    return " ".join(text.split())[:n]


def _int(value) -> int:
    try:
        return max(0, int(value or 0))
    except (TypeError, ValueError):
        return 0


def _finished(content: str, finish_reason, usage, stop: tuple[str, ...]) -> Generation:
    usage = usage if isinstance(usage, dict) else {}
    text, stopped = apply_stop(content, stop)  # servers that ignore "stop" are cut here
    reason = "length" if finish_reason == "length" and not stopped else "stop"
    return Generation(text, _int(usage.get("prompt_tokens")), _int(usage.get("completion_tokens")), reason)


def parse_reply(raw: bytes, stop: tuple[str, ...]) -> Generation:
    """A whole (not streamed) chat completion reply as a Generation."""
    try:
        obj = json.loads(raw)
    except ValueError:
        return Generation.failed(f"malformed reply (not JSON): {snippet(raw)!r}")
    choices = obj.get("choices") if isinstance(obj, dict) else None
    if not isinstance(choices, list) or not choices or not isinstance(choices[0], dict):
        return Generation.failed(f"malformed reply (no choices): {snippet(raw)!r}")
    message = choices[0].get("message")
    content = message.get("content") if isinstance(message, dict) else None
    if not isinstance(message, dict) or not isinstance(content, (str, type(None))):
        return Generation.failed(f"malformed reply (no message content): {snippet(raw)!r}")
    return _finished(content or "", choices[0].get("finish_reason"), obj.get("usage"), stop)


def events(lines: Iterable[bytes]) -> Iterable[str]:
    """The data of each server-sent event (its ``data:`` lines joined); comments and other fields are skipped."""
    data: list[str] = []
    for raw in lines:
        line = raw.decode("utf-8", "replace").rstrip("\r\n")
        if not line:  # a blank line ends an event
            if data:
                yield "\n".join(data)
            data = []
        elif line.startswith("data:"):
            value = line[5:]
            data.append(value[1:] if value.startswith(" ") else value)
    if data:  # the last event, when the stream ended without its blank line
        yield "\n".join(data)


def _error_event(error) -> StreamError:
    message = error.get("message") if isinstance(error, dict) else error
    code = error.get("code") if isinstance(error, dict) else None
    status = code if isinstance(code, int) else None
    return StreamError(f"error event: {snippet(str(message), 100)}", status)


def parse_stream(lines: Iterable[bytes], stop: tuple[str, ...]) -> Generation:
    """A streamed chat completion (the lines of its body) as a Generation."""
    pieces: list[str] = []
    finish_reason, usage, done = None, None, False
    for data in events(lines):
        if data.strip() == "[DONE]":
            done = True
            break
        try:
            obj = json.loads(data)
        except ValueError:
            return Generation.failed(f"malformed reply (an event that is not JSON): {snippet(data)!r}")
        if not isinstance(obj, dict):
            return Generation.failed(f"malformed reply (an event that is not an object): {snippet(data)!r}")
        if "error" in obj:
            raise _error_event(obj["error"])
        if isinstance(obj.get("usage"), dict):
            usage = obj["usage"]
        choices = obj.get("choices")
        if not isinstance(choices, list):
            return Generation.failed(f"malformed reply (an event without choices): {snippet(data)!r}")
        if not choices:
            continue  # the usage event
        choice = choices[0] if isinstance(choices[0], dict) else {}
        delta = choice.get("delta")
        content = delta.get("content") if isinstance(delta, dict) else None
        if not isinstance(delta, dict) or not isinstance(content, (str, type(None))):
            return Generation.failed(f"malformed reply (an event without delta content): {snippet(data)!r}")
        pieces.append(content or "")
        if choice.get("finish_reason") is not None:
            finish_reason = choice["finish_reason"]
    if not done and finish_reason is None:
        raise StreamCut(f"the stream ended after {len(pieces)} events, before the answer was finished")
    return _finished("".join(pieces), finish_reason, usage, stop)
