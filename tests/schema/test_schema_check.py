"""The schema walker: every problem at once, each with its dotted path; speed and control keys found."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import get_args, get_type_hints

import pytest

from pipeline.schema.check import Variants, check, describe, unhashed
from pipeline.schema.fields import choices, rule

Color = choices("Color", ("red", "gbfs-add"))


@dataclass
class Inner:
    ratio: float = field(metadata=rule(gt=0, max=1))
    fast: int = field(metadata=rule(min=1, speed=True))


@dataclass
class Outer:
    n: int = field(metadata=rule(min=1))
    flag: bool
    color: Color
    name: str | None = field(metadata=rule(min_len=1, needed="a name"))
    edges: list[float] = field(metadata=rule(min=0, min_len=1, check=lambda v: None if v == sorted(v) else "unsorted"))
    weights: dict[Color, float] = field(metadata=rule(min=0))
    inner: Inner
    where: str = field(metadata=rule(control=True))


GOOD = {
    "n": 1,
    "flag": True,
    "color": "gbfs-add",
    "name": None,
    "edges": [0, 1.5, float("inf")],
    "weights": {"red": 2},
    "inner": {"ratio": 1, "fast": 3},
    "where": "x",
}


def test_a_good_value_has_no_problem_and_ints_pass_as_floats():
    assert check(GOOD, Outer, "g") == []


def test_every_problem_is_reported_with_its_path():
    bad = {
        **GOOD,
        "n": True,
        "flag": 1,
        "color": "blue",
        "typo": 1,
        "edges": [0, -1],
        "weights": {"green": 1, "red": -1},
        "inner": {"ratio": 0},
    }
    del bad["where"]
    assert check(bad, Outer, "g") == [
        "g.typo: unknown key; known: color, edges, flag, inner, n, name, weights, where",
        "g.n=True: expected a whole number >= 1",  # a bool is not a number
        "g.flag=1: expected true or false",
        "g.color='blue': expected one of red, gbfs-add",
        "g.edges[1]=-1: expected a number >= 0",  # an element's problem; the whole-list check waits for it
        "g.weights.green: unknown key; known: red, gbfs-add",
        "g.weights.red=-1: expected a number >= 0",
        "g.inner.ratio=0: expected a number in (0, 1]",
        "g.inner.fast: missing",
        "g.where: missing",
    ]


def test_whole_value_checks_run_once_the_elements_are_fine():
    assert check({**GOOD, "edges": [2, 1]}, Outer, "g") == ["g.edges=[2, 1]: unsorted"]
    assert check({**GOOD, "edges": []}, Outer, "g") == ["g.edges=[]: expected a non-empty list"]


def test_needed_keys_only_when_asked():
    assert check(GOOD, Outer, "g") == []
    assert check(GOOD, Outer, "g", needed=True) == ["g.name=None: needs a name"]
    assert check({**GOOD, "n": None}, Outer, "g") == ["g.n=None: expected a whole number >= 1"]
    assert check({**GOOD, "name": "  "}, Outer, "g") == ["g.name='  ': expected a non-empty text or null"]


@dataclass
class Cat:
    backend: str
    purr: int = field(metadata=rule(min=0, speed=True))


@dataclass
class Dog:
    backend: str
    bark: str


PETS = Variants("backend", {"cat": Cat, "dog": Dog})


def test_variants_pick_by_tag_and_ignore_only_the_other_variants_keys():
    assert check({"backend": "cat", "purr": 1, "bark": "x"}, PETS, "pet") == []
    unknown = ["pet.meow: unknown key; known: backend, purr"]  # the dog's keys are not listed
    assert check({"backend": "cat", "purr": 1, "meow": 1}, PETS, "pet") == unknown
    assert check({"backend": "cow"}, PETS, "pet") == ["pet.backend='cow': expected one of cat, dog"]


def test_unhashed_paths_follow_nesting_and_variants():
    assert unhashed(GOOD, Outer) == ["inner.fast", "where"]
    assert unhashed({"backend": "cat", "purr": 1}, PETS) == ["purr"]
    assert unhashed({"backend": "dog", "bark": "x"}, PETS) == []


@pytest.mark.parametrize(
    "meta, text",
    [
        ({"min": 0, "max": 6}, "a whole number from 0 to 6"),
        ({"min": 0, "lt": 1}, "a whole number in [0, 1)"),
        ({"gt": 0.5}, "a whole number > 0.5"),
        ({}, "a whole number"),
    ],
)
def test_describe_states_the_bounds(meta, text):
    assert describe(int, meta) == text


def test_schema_fields_have_no_defaults():
    """Every default lives in conf/: a schema field with a default would be a second one."""
    from pipeline import schema
    from pipeline.kinds import kinds

    kinds()  # the task kinds' groups too (they register their schemas)
    for group in [schema.root_schema(), *schema.groups().values()]:
        for cls in group.options.values() if isinstance(group, Variants) else [group]:
            for f in _all_fields(cls):
                assert f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING, f


def _all_fields(cls):
    hints = get_type_hints(cls)
    for f in dataclasses.fields(cls):
        yield f
        for inner in (hints[f.name], *get_args(hints[f.name])):  # nested groups, also inside X | None
            if dataclasses.is_dataclass(inner):
                yield from _all_fields(inner)
