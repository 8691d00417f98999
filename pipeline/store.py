"""The runner's cache of finished work: every item's outcome by its content key (see WorkCache)."""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path

from pipeline.io import atomic_write_jsonl, read_jsonl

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
        from pipeline.work import Outcome

        self.path = Path(stage_dir) / CACHE_FILE
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._entries: dict[str, dict] = {}
        for i, entry in enumerate(read_jsonl(self.path, repair=True), 1):
            self._entries[entry["key"]] = entry
        self._outcome = Outcome
        self.used: list[str] = []

    def get(self, key: str):
        entry = self._entries.get(key)
        return None if entry is None else self._outcome.from_json(entry, f"{self.path} (key {key})")

    def put(self, key: str, outcome) -> None:
        entry = {"key": key, **outcome.to_json()}
        self._entries[key] = entry
        with open(self.path, "a", encoding="utf-8") as f:
            f.write(json.dumps(entry, default=str) + "\n")
            f.flush()

    def use(self, keys: Iterable[str]) -> None:
        self.used.extend(keys)

    def compact(self) -> None:
        keep = dict.fromkeys(k for k in self.used if k in self._entries)
        atomic_write_jsonl(self.path, (self._entries[k] for k in keep))
