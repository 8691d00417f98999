"""One walker checks a plain config (dicts, lists, scalars) against a schema and reports every problem.

Each problem is one line naming the key's dotted path: ``sample.n=0: expected a
whole number >= 1``, ``llm.modle: unknown key; known: ...``, ``cot.seed: missing``.
The walker does not convert or fill in anything: stages read the config exactly
as Hydra composed it, so the values they hash stay the YAML's own.

Why not OmegaConf's own structured-config merge? It stops at the first error and
converts values on the way (``10`` becomes ``10.0``, text becomes Enum members),
which would change what every stage hashes.
"""

from __future__ import annotations

import dataclasses
import operator
import re
import types
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from enum import Enum
from functools import cache
from typing import Any, Union, get_args, get_origin, get_type_hints

from pipeline.schema.fields import values

_BOUNDS = (("min", operator.ge), ("max", operator.le), ("gt", operator.gt), ("lt", operator.lt))
# Rules about the container itself; the others apply to each element or value of a list or mapping.
_CONTAINER_RULES = ("min_len", "check", "each", "expect", "needed", "speed", "control")


@dataclass(frozen=True)
class Variants:
    """A group whose keys depend on one of them: the llm group's on ``backend``."""

    tag: str
    options: dict[str, type]

    def pick(self, value: Any) -> type | None:
        tag = value.get(self.tag) if isinstance(value, Mapping) else None
        return self.options.get(tag) if isinstance(tag, str) else None


def check(value: Any, schema: type | Variants, path: str = "", *, needed: bool = False) -> list[str]:
    """Every problem of ``value`` against ``schema``; ``needed``: also require the keys marked needed."""
    walker = Walker(needed)
    walker.node(value, schema, {}, path)
    return walker.problems


def unhashed(value: Any, schema: type | Variants) -> list[str]:
    """Dotted paths (relative to ``value``) of the keys marked speed or control."""
    if isinstance(schema, Variants):
        schema = schema.pick(value)
    if schema is None or not dataclasses.is_dataclass(schema) or not isinstance(value, Mapping):
        return []
    out = []
    for f in dataclasses.fields(schema):
        if f.metadata.get("speed") or f.metadata.get("control"):
            out.append(f.name)
        elif f.name in value:
            hint, _ = _optional(_hints(schema)[f.name])
            out += [f"{f.name}.{p}" for p in unhashed(value[f.name], hint)]
    return out


def field_names(schema: type) -> list[str]:
    return [f.name for f in dataclasses.fields(schema)]


@cache
def _hints(schema: type) -> dict[str, Any]:
    return get_type_hints(schema)


def _optional(hint: Any) -> tuple[Any, bool]:
    """The type inside ``X | None``, and whether None is allowed."""
    if get_origin(hint) in (Union, types.UnionType):
        args = [a for a in get_args(hint) if a is not type(None)]
        if len(args) == 1 and len(get_args(hint)) == 2:
            return args[0], True
    return hint, False


def _join(path: str, key: Any) -> str:
    return f"{path}.{key}" if path else str(key)


class Walker:
    """``needed``: require the keys marked needed; ``extra``: per mapping path (``""`` is the root), more
    keys that are allowed there and checked by someone else (a stage's own group or block)."""

    def __init__(self, needed: bool = False, extra: Mapping[str, Iterable[str]] | None = None):
        self.needed = needed
        self.extra = extra or {}
        self.problems: list[str] = []

    def node(self, value: Any, hint: Any, meta: Mapping, path: str) -> None:
        hint, optional = _optional(hint)
        if value is None:
            if not optional:
                self.problems.append(f"{path}=None: expected {describe(hint, meta)}")
            elif self.needed and "needed" in meta:
                self.problems.append(f"{path}=None: needs {meta['needed']}")
            return
        if isinstance(hint, Variants):
            self.variants(value, hint, path)
        elif dataclasses.is_dataclass(hint):
            self.fields(value, hint, path)
        elif get_origin(hint) is list:
            self.sequence(value, hint, meta, path, optional)
        elif get_origin(hint) is dict:
            self.mapping(value, hint, meta, path, optional)
        else:
            self.scalar(value, hint, meta, path, optional)

    def fields(
        self, value: Any, schema: type, path: str, *, also: Iterable[str] = (), quiet: Iterable[str] = ()
    ) -> None:
        """A mapping with exactly the schema's keys. ``also``: allowed and listed as known (someone else
        checks them); ``quiet``: allowed, not listed, not required (another variant's, or reported already)."""
        names = field_names(schema)
        if not isinstance(value, Mapping):
            self.problems.append(f"{path}={value!r}: expected a mapping of {', '.join(names)}")
            return
        allowed, quiet = {*names, *also, *self.extra.get(path, ())}, set(quiet)
        for key in value:
            if key not in allowed and key not in quiet:
                self.problems.append(f"{_join(path, key)}: unknown key; known: {', '.join(sorted(allowed))}")
        hints = _hints(schema)
        for f in dataclasses.fields(schema):
            if f.name in quiet and f.name not in value:
                continue
            if f.name not in value:
                self.problems.append(f"{_join(path, f.name)}: missing")
            else:
                self.node(value[f.name], hints[f.name], f.metadata, _join(path, f.name))

    def variants(self, value: Any, v: Variants, path: str) -> None:
        schema = v.pick(value)
        if schema is None:
            tag = value.get(v.tag) if isinstance(value, Mapping) else value
            self.problems.append(f"{_join(path, v.tag)}={tag!r}: expected one of {', '.join(v.options)}")
            return
        others = {n for s in v.options.values() if s is not schema for n in field_names(s)}
        self.fields(value, schema, path, quiet=others - set(field_names(schema)))

    def sequence(self, value: Any, hint: Any, meta: Mapping, path: str, optional: bool) -> None:
        if not isinstance(value, list) or len(value) < meta.get("min_len", 0):
            self.problems.append(f"{path}={value!r}: expected {describe(hint, meta, optional)}")
            return
        (elem,) = get_args(hint) or (Any,)
        inner = {k: v for k, v in meta.items() if k not in _CONTAINER_RULES}
        before = len(self.problems)
        for i, item in enumerate(value):
            self.node(item, elem, inner, f"{path}[{i}]")
            self._custom(item, meta.get("each"), f"{path}[{i}]")
        if len(self.problems) == before:
            self._custom(value, meta.get("check"), path)

    def mapping(self, value: Any, hint: Any, meta: Mapping, path: str, optional: bool) -> None:
        if not isinstance(value, Mapping):
            self.problems.append(f"{path}={value!r}: expected {describe(hint, meta, optional)}")
            return
        key_type, elem = get_args(hint) or (str, Any)
        inner = {k: v for k, v in meta.items() if k not in _CONTAINER_RULES}
        before = len(self.problems)
        for key, item in value.items():
            if isinstance(key_type, type) and issubclass(key_type, Enum) and key not in values(key_type):
                self.problems.append(f"{_join(path, key)}: unknown key; known: {', '.join(values(key_type))}")
            else:
                self.node(item, elem, inner, _join(path, key))
        if len(self.problems) == before:  # as for a list: a rule on the whole, once its parts are sound
            self._custom(value, meta.get("check"), path)

    def scalar(self, value: Any, hint: Any, meta: Mapping, path: str, optional: bool) -> None:
        if not (_type_ok(value, hint) and _rules_ok(value, meta)):
            self.problems.append(f"{path}={value!r}: expected {describe(hint, meta, optional)}")
            return
        self._custom(value, meta.get("check"), path)

    def _custom(self, value: Any, fn, path: str) -> None:
        message = fn(value) if fn is not None else None
        if message:
            self.problems.append(f"{path}={value!r}: {message}")


def _type_ok(value: Any, hint: Any) -> bool:
    if hint is Any:
        return True
    if isinstance(hint, type) and issubclass(hint, Enum):
        return isinstance(value, str) and value in values(hint)
    if hint is bool:
        return isinstance(value, bool)
    if hint is int:
        return isinstance(value, int) and not isinstance(value, bool)
    if hint is float:
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if hint is str:
        return isinstance(value, str)
    raise TypeError(f"the config schema has an unsupported type {hint!r}")  # a bug in a schema module


def _rules_ok(value: Any, meta: Mapping) -> bool:
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    if number and any(k in meta and not test(value, meta[k]) for k, test in _BOUNDS):
        return False
    if isinstance(value, str):
        if len(value.strip()) < meta.get("min_len", 0):
            return False
        if "pattern" in meta and not re.fullmatch(meta["pattern"], value):
            return False
    return True


def describe(hint: Any, meta: Mapping, optional: bool = False) -> str:
    """What a key accepts, in words: ``a whole number >= 1``, ``one of exact, renaming``, ``... or null``."""
    hint, opt = _optional(hint)
    suffix = " or null" if optional or opt else ""
    if "expect" in meta:
        return meta["expect"] + suffix
    if isinstance(hint, type) and issubclass(hint, Enum):
        return f"one of {', '.join(values(hint))}{suffix}"
    if dataclasses.is_dataclass(hint):
        return f"a mapping of {', '.join(field_names(hint))}{suffix}"
    origin = get_origin(hint)
    if origin is list:  # the elements' own problems are reported element by element
        return ("a non-empty list" if meta.get("min_len") else "a list") + suffix
    if origin is dict:
        return f"a mapping{suffix}"
    words = {bool: "true or false", int: "a whole number", float: "a number", str: "a text"}.get(hint, "a value")
    if hint is str and meta.get("min_len"):
        words = "a non-empty text"
    return words + _bounds(meta, hint is int) + suffix


def _bounds(meta: Mapping, whole: bool) -> str:
    lo = ("min", ">=", "[") if "min" in meta else ("gt", ">", "(") if "gt" in meta else None
    hi = ("max", "<=", "]") if "max" in meta else ("lt", "<", ")") if "lt" in meta else None
    if lo and hi:
        a, b = _num(meta[lo[0]]), _num(meta[hi[0]])
        return f" from {a} to {b}" if whole and lo[0] == "min" and hi[0] == "max" else f" in {lo[2]}{a}, {b}{hi[2]}"
    if lo or hi:
        key, op, _ = lo or hi
        return f" {op} {_num(meta[key])}"
    return ""


def _num(v: float) -> str:
    return str(int(v)) if float(v).is_integer() else str(v)
