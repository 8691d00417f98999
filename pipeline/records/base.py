"""The record base class and its JSON adapter."""

from __future__ import annotations

import dataclasses
import types
from collections.abc import Callable
from enum import Enum
from functools import cache
from typing import Any, ClassVar, Self, TypeVar, Union, get_args, get_origin, get_type_hints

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
        hints = _hints(cls)
        wrong = [f"{k}={_short(v)}: expected {_words(hints[k])}" for k, v in data.items() if not _test(hints[k])(v)]
        if wrong:  # caught here, not as a TypeError deep in the stage that reads the field (plan: 5 in make_cot)
            raise RecordValueError(f"{where or cls.__name__}: a {cls.__name__} record: {'; '.join(wrong)}")
        try:
            return cls(**data)
        except (TypeError, ValueError) as exc:  # a field's value a record refuses (say, an unknown reason)
            raise RecordValueError(f"{where or cls.__name__}: a {cls.__name__} record: {exc}") from None

    def replace(self, **changes) -> Self:
        """A copy with some fields changed (records are treated as values: never mutate a stored one)."""
        return dataclasses.replace(self, **changes)


@cache
def _hints(cls: type) -> dict[str, Any]:
    return {f.name: get_type_hints(cls)[f.name] for f in dataclasses.fields(cls)}


# The JSON types that hold a scalar field's values (a bool is no int here: True is not a length).
_EXACT = {str: {str}, int: {int}, float: {int, float}}


@cache
def _test(hint: Any) -> Callable[[Any], bool]:
    """A test of whether a JSON value is of a field's annotated type, elements of lists and values of mappings
    too; made once per annotation. Not the config walker (:mod:`pipeline.schema.check`): that one words a
    message per element and took 60 ms a Solution record, where reading one takes microseconds."""
    origin = get_origin(hint)
    if hint is Any:
        return lambda v: True
    if origin in (Union, types.UnionType):
        tests = [_test(arg) for arg in get_args(hint)]
        return lambda v: any(t(v) for t in tests)
    if hint is type(None):
        return lambda v: v is None
    if origin is list or origin is tuple:
        args = {a for a in get_args(hint) if a is not Ellipsis}
        elem = args.pop() if len(args) == 1 else Any
        if elem in _EXACT:  # the common list[str]: one pass in C over the elements' types
            allowed = _EXACT[elem]
            return lambda v: isinstance(v, list) and set(map(type, v)) <= allowed
        each = _test(elem)
        return lambda v: isinstance(v, list) and all(map(each, v))
    if origin is dict:
        each = _test((get_args(hint) or (str, Any))[1])
        return lambda v: isinstance(v, dict) and all(map(each, v.values()))
    if hint is bool:
        return lambda v: v is True or v is False
    if hint in _EXACT:
        allowed = _EXACT[hint]
        return lambda v: type(v) in allowed
    if isinstance(hint, type) and issubclass(hint, Enum):  # its own constructor names a bad value
        return lambda v: isinstance(v, str | hint)
    if isinstance(hint, type) and issubclass(hint, Record):
        return lambda v: isinstance(v, dict | hint)
    return lambda v: True  # a type JSON cannot hold as such: left to the record's own __post_init__


def _words(hint: Any) -> str:
    if isinstance(hint, type) and not get_args(hint):
        return hint.__name__
    return str(hint).replace("typing.", "").replace("pipeline.records.rejection.", "")


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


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
