"""Records of a stage, keyed by a content hash of their inputs and parameters.

A stage asks ``store.has(key)`` before doing work and ``add``/``reject`` after.
Each record is appended and flushed at once, so an interrupted stage keeps what
it finished; on the next run the store reads the keys back (dropping a last
line cut short) and the stage skips them. ``finalize`` rewrites both files
atomically with only the keys of the current run, in a stable order, so a
changed configuration never leaves stale records behind.
"""

from __future__ import annotations

import json
from collections import Counter
from collections.abc import Iterable
from pathlib import Path

from pipeline.io import atomic_write_jsonl, read_jsonl

REJECTED_FILE = "rejected.jsonl"


class RecordStore:
    def __init__(
        self, stage_dir: str | Path, records_file: str = "records.jsonl", rejected_file: str | None = REJECTED_FILE
    ):
        """``rejected_file=None``: the stage writes its own rejected.jsonl (the store only caches work)."""
        self.dir = Path(stage_dir)
        self.dir.mkdir(parents=True, exist_ok=True)
        self.records_path = self.dir / records_file
        self.rejected_path = self.dir / rejected_file if rejected_file else None
        self._records: dict[str, dict] = {r["key"]: r for r in read_jsonl(self.records_path, repair=True)}
        self._rejected: dict[str, dict] = (
            {r["key"]: r for r in read_jsonl(self.rejected_path, repair=True)} if self.rejected_path else {}
        )
        self.reused: set[str] = set()
        self.computed: Counter = Counter()
        self.finalized = False

    # ---- queries ------------------------------------------------------------------------
    def has(self, key: str) -> bool:
        """True when the key was finished (kept or rejected) by this or an earlier run."""
        done = key in self._records or key in self._rejected
        if done:
            self.reused.add(key)
        return done

    def get(self, key: str) -> dict | None:
        return self._records.get(key)

    def rejection(self, key: str) -> dict | None:
        return self._rejected.get(key)

    @property
    def records(self) -> list[dict]:
        return list(self._records.values())

    @property
    def rejected(self) -> list[dict]:
        return list(self._rejected.values())

    # ---- writes -------------------------------------------------------------------------
    def _append(self, path: Path, record: dict) -> None:
        with open(path, "a", encoding="utf-8") as f:
            f.write(json.dumps(record, default=str) + "\n")
            f.flush()

    def add(self, key: str, record: dict) -> dict:
        record = {"key": key, **{k: v for k, v in record.items() if k != "key"}}
        self._rejected.pop(key, None)
        self._records[key] = record
        self._append(self.records_path, record)
        self.computed["kept"] += 1
        return record

    def reject(self, key: str, reason: str, **info) -> dict:
        if self.rejected_path is None:
            raise ValueError("this store keeps no rejected records")
        record = {"key": key, "reason": reason, **info}
        self._records.pop(key, None)
        self._rejected[key] = record
        self._append(self.rejected_path, record)
        self.computed["rejected"] += 1
        return record

    def finalize(self, keys: Iterable[str] | None = None) -> dict[str, int]:
        """Rewrite both files atomically, keeping ``keys`` (in that order) or everything."""
        if keys is not None:
            order = list(dict.fromkeys(keys))
            self._records = {k: self._records[k] for k in order if k in self._records}
            self._rejected = {k: self._rejected[k] for k in order if k in self._rejected}
        atomic_write_jsonl(self.records_path, self._records.values())
        if self.rejected_path is not None:
            atomic_write_jsonl(self.rejected_path, self._rejected.values())
        self.finalized = True
        return self.counts()

    def counts(self) -> dict[str, int]:
        return {
            "records": len(self._records),
            "rejected": len(self._rejected),
            "computed": sum(self.computed.values()),
            "reused": len(self.reused & (set(self._records) | set(self._rejected))),
        }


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
