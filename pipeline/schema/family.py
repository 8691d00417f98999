"""The keys of a family folder's ``family.yaml`` (:mod:`pipeline.families`), checked when the family is read.

Every key is optional (a family without family.yaml is a PDDL family sampled by the generic sampler), so the
walker is told not to require any; a key that is given is checked like a config key, before any draw: a
reversed or negative ``sizes``, a ``task_types`` given as one text or a ``vocabulary`` that is no mapping
would otherwise show only draws later (an IndexError, or every draw failing). ``length`` is checked key by
key by :func:`pipeline.sampling.quotas.length_problems`, where its keys are read.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from pipeline.schema.check import Walker, field_names
from pipeline.schema.fields import choices, rule

FamilySplit = choices("FamilySplit", ["seen", "unseen"])
SizeKey = choices("SizeKey", ["min", "max"])


def _ordered(sizes: dict) -> str | None:
    lo, hi = sizes.get("min"), sizes.get("max")
    return "expected min <= max" if lo is not None and hi is not None and lo > hi else None


def _name(value: Any) -> str | None:
    return "expected a non-empty name" if isinstance(value, str) and not value.strip() else None


@dataclass
class FamilyFile:
    kind: str = field(metadata=rule(min_len=1))
    family_split: FamilySplit
    # "module:function" (the function is "generate" when only the module is given)
    generator: str | None = field(metadata=rule(pattern=r"[\w.]+(:\w+)?", expect="module:function"))
    labeler: str | None = field(metadata=rule(min_len=1))
    sizes: dict[SizeKey, int] | None = field(
        metadata=rule(min=1, check=_ordered, expect="{min: N, max: M}, whole numbers with 1 <= N <= M")
    )
    task_types: list[str] = field(metadata=rule(each=_name, expect="a list of task type names such as [stack]"))
    vocabulary: dict[str, list[str]] = field(metadata=rule(expect="a mapping of name lists: {objects: [...]}"))
    # the generator's own settings, checked by its module's check_args (pipeline.kinds.pddl)
    generator_args: dict[str, Any] = field(metadata=rule(expect="a mapping of the generator's settings"))
    length: dict[str, Any]
    description: str


def family_file_problems(spec: Any) -> list[str]:
    """Every problem of a family.yaml's contents, each naming its dotted key (``sizes.min=-3: expected ...``)."""
    walker = Walker()
    walker.fields(spec, FamilyFile, "", quiet=field_names(FamilyFile))  # quiet: allowed, and only checked when given
    return walker.problems
