"""The runner's cache of finished work: every item's outcome by its content key (see WorkCache)."""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path

from pipeline.errors import InputFileError
from pipeline.io import atomic_write_lines, read_jsonl_lines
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
        # key -> its line as JSON text, parsed again when asked for: a parsed entry takes several times its
        # text's memory, and a stage's cache can hold every row it made (make_cot: hundreds of MB).
        self._entries: dict[str, str] = {}
        self._where: dict[str, str] = {}  # key -> FILE:LINE it was read from, for errors in its outcome
        lines = 0
        for lineno, line, entry in read_jsonl_lines(self.path, repair=True):
            lines += 1
            where = f"{self.path}:{lineno}"
            if not isinstance(entry, dict) or not isinstance(entry.get("key"), str):
                raise InputFileError(f"{where}: {BAD_ENTRY}")
            self._entries[entry["key"]] = line
            self._where[entry["key"]] = where
        # The file's keys in order, while it holds nothing else (a key written twice: compact rewrites it).
        self._on_disk = list(self._entries) if lines == len(self._entries) else None
        self.used: list[str] = []

    def get(self, key: str):
        line = self._entries.get(key)
        if line is None:
            return None
        return Outcome.from_json(json.loads(line), self._where.get(key, f"{self.path} (key {key})"))

    def put(self, key: str, outcome) -> None:
        line = json.dumps({"key": key, **outcome.to_json()}, default=str)
        self._entries[key] = line
        self._on_disk = None  # appended: compact rewrites the file
        with open(self.path, "a", encoding="utf-8") as f:
            f.write(line + "\n")
            f.flush()

    def use(self, keys: Iterable[str]) -> None:
        self.used.extend(keys)

    def compact(self) -> None:
        keep = dict.fromkeys(k for k in self.used if k in self._entries)
        if self._on_disk is not None and list(keep) == self._on_disk:
            return  # an unchanged rerun: the file holds these entries in this order already
        atomic_write_lines(self.path, (self._entries[k] + "\n" for k in keep))
