"""The runner's cache of finished work: every item's outcome by its content key (see WorkCache)."""

from __future__ import annotations

import json
import os
from collections.abc import Iterable
from pathlib import Path

from pipeline.errors import InputFileError
from pipeline.io import atomic_write_lines, read_jsonl_spans, read_span
from pipeline.work import BAD_ENTRY, Outcome

REJECTED_FILE = "rejected.jsonl"


CACHE_FILE = "cache.jsonl"


class WorkCache:
    """The outcomes of a stage's items by content key: ``<stage>/cache.jsonl``, owned by the runner.

    Each outcome is appended and flushed as soon as it is known, so a killed stage
    keeps what it finished; a last line cut short is dropped on the next read.
    ``compact`` rewrites the file atomically with only the keys this run used,
    so a changed configuration leaves no stale entries behind.
    """

    def __init__(self, stage_dir: str | Path):
        self.path = Path(stage_dir) / CACHE_FILE
        self.path.parent.mkdir(parents=True, exist_ok=True)
        # key -> (line number, byte offset, byte length) of its line in the file, read again when asked for:
        # a stage's cache can hold every row it made (make_cot, solve's state traces: hundreds of MB), and
        # holding even the lines' text made a stage's memory grow with n (issue 33).
        self._entries: dict[str, tuple[int, int, int]] = {}
        lines = self._last = 0  # entries read; the last one's line number
        for lineno, offset, length, entry in read_jsonl_spans(self.path, repair=True):
            lines += 1
            self._last = lineno
            if not isinstance(entry, dict) or not isinstance(entry.get("key"), str):
                raise InputFileError(f"{self.path}:{lineno}: {BAD_ENTRY}")
            self._entries[entry["key"]] = (lineno, offset, length)
        # The file's keys in order, while it holds nothing else (a key written twice: compact rewrites it).
        self._on_disk = list(self._entries) if lines == len(self._entries) else None
        self.used: list[str] = []

    def __contains__(self, key: str) -> bool:
        return key in self._entries

    def _line(self, key: str) -> bytes:
        _, offset, length = self._entries[key]
        return read_span(self.path, offset, length)

    def get(self, key: str):
        if key not in self._entries:
            return None
        lineno = self._entries[key][0]
        return Outcome.from_json(json.loads(self._line(key)), f"{self.path}:{lineno}")

    def put(self, key: str, outcome) -> None:
        line = json.dumps({"key": key, **outcome.to_json()}, default=str).encode("utf-8")
        with open(self.path, "ab") as f:
            offset = f.seek(0, os.SEEK_END)
            f.write(line + b"\n")
            f.flush()
        self._last += 1
        self._entries[key] = (self._last, offset, len(line))
        self._on_disk = None  # appended: compact rewrites the file

    def use(self, keys: Iterable[str]) -> None:
        self.used.extend(keys)

    def compact(self) -> None:
        keep = dict.fromkeys(k for k in self.used if k in self._entries)
        if self._on_disk is not None and list(keep) == self._on_disk:
            return  # an unchanged rerun: the file holds these entries in this order already
        with open(self.path, "rb") as f:

            def lines():
                for k in keep:
                    _, offset, length = self._entries[k]
                    f.seek(offset)
                    yield f.read(length).decode("utf-8") + "\n"

            atomic_write_lines(self.path, lines())
        # Where each kept line lies now: one after another, as written.
        entries, offset = {}, 0
        for lineno, k in enumerate(keep, 1):
            length = self._entries[k][2]
            entries[k] = (lineno, offset, length)
            offset += length + 1
        self._entries, self._last, self._on_disk = entries, len(entries), list(entries)
