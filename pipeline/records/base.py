"""The record base class and its JSON adapter."""

from __future__ import annotations

import dataclasses
from typing import Any, ClassVar, Self, TypeVar

from pipeline.errors import InputFileError, RecordValueError

R = TypeVar("R", bound="Record")

_TYPES: dict[str, type[Record]] = {}


@dataclasses.dataclass
class Record:
    """Base of every record. Subclasses are dataclasses; ``type_name`` names them in caches."""

    type_name: ClassVar[str] = "record"

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        name = cls.__dict__.get("type_name") or cls.__name__
        cls.type_name = name
        _TYPES[name] = cls

    def to_json(self) -> dict[str, Any]:
        """The record as one JSON object: its fields in declaration order, values copied."""
        return {f.name: _plain(getattr(self, f.name)) for f in dataclasses.fields(self)}

    @classmethod
    def from_json(cls, data: dict, where: str = "") -> Self:
        """The record from a JSON object; unknown or missing fields are an error naming ``where``."""
        if not isinstance(data, dict):
            raise InputFileError(f"{where or cls.__name__}: expected a JSON object ({cls.__name__})")
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(data) - names)
        if unknown:
            raise InputFileError(
                f"{where or cls.__name__}: unknown field(s) {', '.join(unknown)} "
                f"for a {cls.__name__} record (expected: {', '.join(sorted(names))})"
            )
        required = [
            f.name
            for f in dataclasses.fields(cls)
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        ]
        missing = [n for n in required if n not in data]
        if missing:
            raise InputFileError(
                f"{where or cls.__name__}: missing field(s) {', '.join(missing)} for a {cls.__name__} record"
            )
        try:
            return cls(**data)
        except (TypeError, ValueError) as exc:  # a field's value a record refuses (say, an unknown reason)
            raise RecordValueError(f"{where or cls.__name__}: a {cls.__name__} record: {exc}") from None

    def replace(self, **changes) -> Self:
        """A copy with some fields changed (records are treated as values: never mutate a stored one)."""
        return dataclasses.replace(self, **changes)


def _plain(value: Any) -> Any:
    if isinstance(value, Record):
        return value.to_json()
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if hasattr(value, "value") and type(value).__module__ != "builtins" and isinstance(value.value, str):
        return value.value  # enums
    return value


def record_type(name: str) -> type[Record]:
    try:
        return _TYPES[name]
    except KeyError:
        raise InputFileError(f"unknown record type {name!r}; known: {', '.join(sorted(_TYPES))}") from None


def from_json_line(cls: type[R], data: dict, path: str, lineno: int) -> R:
    return cls.from_json(data, f"{path}:{lineno}")
