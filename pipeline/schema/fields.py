"""How a schema field says what it accepts: the type is its annotation, the rest is metadata.

Fields have no defaults: every default lives in the YAML under ``conf/``, and a
key the YAML lacks is reported as missing. ``rule(...)`` puts the declarative
checks in the field's metadata (``field(metadata=rule(min=1))``), where the one walker (:mod:`pipeline.schema.check`)
reads them:

- ``min`` / ``max`` (inclusive), ``gt`` / ``lt`` (exclusive): bounds of a number,
  of every element of a list of numbers, of every value of a mapping;
- ``min_len``: the least length of a list, or of a text (blank texts count as empty);
- ``pattern``: a regular expression a text must match whole;
- ``check``: ``value -> message or None``, for a rule on the whole value;
  ``each``: the same for every element of a list;
- ``expect``: the wording of what is expected, where the type's own is too vague;
- ``needed``: an optional key that must be set when the group is used (an llm's
  ``model``), checked only when asked (``needed=True`` in the walker);
- ``speed``: the key changes only how fast or how a stage runs, never what it
  writes; ``control``: the key says which stage runs where (``stage``, ``run``).
  Neither is hashed into a stage's config hash.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import field
from enum import Enum
from typing import Any

# The longest time limit a key takes: a week. Longer is a typo (1e9 s is 31 years), and Python's and the OS's
# timers overflow on such values (an OverflowError deep in a planner call instead of a message naming the key).
MAX_SECONDS = 7 * 24 * 3600


def rule(
    *,
    min: float | None = None,
    max: float | None = None,
    gt: float | None = None,
    lt: float | None = None,
    min_len: int | None = None,
    pattern: str | None = None,
    check: Callable[[Any], str | None] | None = None,
    each: Callable[[Any], str | None] | None = None,
    expect: str | None = None,
    needed: str | None = None,
    speed: bool = False,
    control: bool = False,
) -> dict[str, Any]:
    """Field metadata holding the rules above (only those given): ``x: int = field(metadata=rule(min=1))``."""
    given = {
        "min": min,
        "max": max,
        "gt": gt,
        "lt": lt,
        "min_len": min_len,
        "pattern": pattern,
        "check": check,
        "each": each,
        "expect": expect,
        "needed": needed,
        "speed": speed,
        "control": control,
    }
    return {k: v for k, v in given.items() if v is not None and v is not False}


def odd_view(value: int) -> str | None:
    """A MiniGrid view size's check: odd, so the agent sits in the middle of its view."""
    return (
        None
        if isinstance(value, int) and value % 2 == 1
        else "expected an odd whole number (the agent sits in the middle)"
    )


def choices(name: str, values: Iterable[str]) -> type[Enum]:
    """An Enum whose member names and values are the given strings (``gbfs-add`` is a valid member)."""
    return Enum(name, {v: v for v in values})


def values(enum: type[Enum]) -> tuple[str, ...]:
    return tuple(m.value for m in enum)


def probability() -> Any:
    """A dataclass field holding a chance, a float in [0, 1] (the perception noise rates)."""
    return field(metadata=rule(min=0.0, max=1.0))
