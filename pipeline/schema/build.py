"""Build the schema dataclasses from a config that passed the check: the typed config stages and kinds read.

:func:`pipeline.schema.check_run` walks the plain config once and reports every
problem; only a config without problems is built. Building converts nothing the
walker did not already accept, so it cannot fail on a checked config:

- a dataclass field gets its schema's type built recursively (``cfg.solve.ff`` is a ``bool``,
  ``cfg.train.grpo`` a :class:`~pipeline.schema.train.Grpo`, an llm block the class of its ``backend``);
- a ``float`` field holding a whole number becomes a float (``learning_rate: 1`` is ``1.0``);
- an Enum field keeps the YAML's text (``cfg.solve.mode == "ff"``): records, hashes and file names
  carry the same text, and the walker has checked that it is one of the choices;
- keys a schema does not declare but allows (a training method's block ``train.<stage>``, a plugin's
  group) are attributes of the same object (``cfg.train.dpo``): built as the schema passed for them in
  ``blocks`` (``{"train.dpo": Dpo}``), else a read-only OmegaConf node of their values (``cfg.count.n``).

The typed object is a snapshot: it is built once per run, and nothing writes to it. Hashes are still taken
from the plain config (:func:`pipeline.config.stage_config`), so building changes no manifest.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from enum import Enum
from typing import Any, get_args, get_origin

from omegaconf import OmegaConf

from pipeline.schema.check import Variants, _hints, _optional


def build(value: Any, schema: Any, path: str = "", blocks: Mapping[str, type] | None = None) -> Any:
    """``value`` (plain, checked against ``schema``) as the schema's types; ``blocks``: schemas of extra keys by
    dotted path."""
    return _Builder(blocks or {}).node(value, schema, path)


class _Builder:
    def __init__(self, blocks: Mapping[str, type]):
        self.blocks = blocks

    def node(self, value: Any, hint: Any, path: str) -> Any:
        hint, _ = _optional(hint)
        if value is None:
            return None
        if isinstance(hint, Variants):
            return self.fields(value, hint.pick(value), path)
        if dataclasses.is_dataclass(hint):
            return self.fields(value, hint, path)
        origin = get_origin(hint)
        if origin is list:
            (elem,) = get_args(hint) or (Any,)
            return [self.node(v, elem, f"{path}[{i}]") for i, v in enumerate(value)]
        if origin is dict:
            _, elem = get_args(hint) or (str, Any)
            return {k: self.node(v, elem, _join(path, k)) for k, v in value.items()}
        if hint is float and isinstance(value, int) and not isinstance(value, bool):
            return float(value)
        if isinstance(hint, type) and issubclass(hint, Enum):
            return value  # the YAML's text (see the module's docstring)
        return value

    def fields(self, value: Mapping, schema: type, path: str) -> Any:
        hints = _hints(schema)
        names = {f.name for f in dataclasses.fields(schema)}
        obj = schema(**{n: self.node(value.get(n), hints[n], _join(path, n)) for n in names if n in value})
        for key in value:  # allowed extra keys: a method's block, a plugin's group (see the module's docstring)
            if key not in names:
                where = _join(path, key)
                block = self.blocks.get(where)
                setattr(obj, key, self.node(value[key], block, where) if block else as_node(value[key]))
        return obj


def as_node(value: Any) -> Any:
    """A value no schema describes, with attribute access and read-only (a plugin's group); scalars as they are."""
    if isinstance(value, (dict, list)):
        node = OmegaConf.create(value)
        OmegaConf.set_readonly(node, True)
        return node
    return value


def _join(path: str, key: Any) -> str:
    return f"{path}.{key}" if path else str(key)
