"""The unit of a stage's work: an item with its content key, and the outcome of doing it.

A stage lists its items; a pure (picklable, module-level) function turns one
item's payload into an :class:`Outcome`; the runner does the rest (cache by
key, fan-out, progress, rejections, manifest). See :meth:`StageContext.map`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from pipeline.errors import InputFileError
from pipeline.records import Record, Rejection, record_type

# A cache line of the wrong shape is an error, not a silent recompute: only the runner writes
# this file, so such a line means a hand edit or another program's file, which a user should see.
BAD_ENTRY = (
    'expected a cache entry, a JSON object {"key": ..., "records": [...], "rejections": [...]}; '
    "delete the line, or rerun the stage with force=true"
)


@dataclass(frozen=True)
class Item:
    key: str  # content hash of everything that determines the outcome
    payload: Any  # what the work function gets (picklable)


@dataclass
class Outcome:
    """What one item gave: kept records, rejections, or a transient failure.

    A transient outcome (``transient`` set: a rate limit, a timeout of a server)
    is used for this run but never cached, so a rerun tries the item again.
    """

    records: list[Record] = field(default_factory=list)
    rejections: list[Rejection] = field(default_factory=list)
    transient: str | None = None
    reused: bool = False  # read back from the cache, not computed in this run

    @classmethod
    def keep(cls, *records: Record) -> Outcome:
        return cls(records=list(records))

    @classmethod
    def reject(cls, rejection: Rejection) -> Outcome:
        return cls(rejections=[rejection])

    def to_json(self) -> dict:
        return {
            "records": [{"type": r.type_name, **r.to_json()} for r in self.records],
            "rejections": [r.to_json() for r in self.rejections],
        }

    @classmethod
    def from_json(cls, data: dict, where: str = "") -> Outcome:
        """An outcome from its cache entry; an entry of the wrong shape is an error naming ``where``."""
        if not isinstance(data, dict) or not all(isinstance(data.get(k), list) for k in ("records", "rejections")):
            raise InputFileError(f"{where}: {BAD_ENTRY}")
        records = []
        for r in data["records"]:
            if not isinstance(r, dict) or not isinstance(r.get("type"), str):
                raise InputFileError(f'{where}: expected each of "records" to be an object with its "type"')
            r = dict(r)
            try:
                kind = record_type(r.pop("type"))
            except InputFileError as exc:
                raise InputFileError(f"{where}: {exc}") from None
            records.append(kind.from_json(r, where))
        return cls(records=records, rejections=[Rejection.from_json(r, where) for r in data["rejections"]], reused=True)
