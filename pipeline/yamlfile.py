"""Read a small YAML file of settings (a family's family.yaml) strictly, keeping where each key is written.

PyYAML's ``safe_load`` keeps the last of two equal keys without a word (``sizes`` given twice: the first is
silently dropped) and forgets line numbers; errors here name ``FILE:LINE`` so the user finds the key.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from pipeline.errors import InputFileError


def read_yaml(path: Path) -> tuple[Any, dict[str, int]]:
    """The file's data and the line (1-based) of each mapping key by dotted path (``sizes.min``).

    Raises InputFileError naming ``FILE:LINE`` for text that is not UTF-8, not YAML, or has a key twice.
    """
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise InputFileError(f"{path}: not UTF-8 text (byte {exc.start}): a YAML file is expected") from None
    loader = yaml.SafeLoader(text)
    try:
        node = loader.get_single_node()
        lines: dict[str, int] = {}
        if node is not None:
            _key_lines(node, "", lines, path)
        return (loader.construct_document(node) if node is not None else None), lines
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f":{mark.line + 1}:{mark.column + 1}" if mark else ""
        raise InputFileError(f"{path}{where}: not valid YAML ({getattr(exc, 'problem', exc)})") from None
    finally:
        loader.dispose()


def _key_lines(node: yaml.Node, prefix: str, lines: dict[str, int], path: Path) -> None:
    if isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _key_lines(item, f"{prefix}[{i}]", lines, path)
    if not isinstance(node, yaml.MappingNode):
        return
    for key, value in node.value:
        name = f"{prefix}.{key.value}" if prefix else str(key.value)
        line = key.start_mark.line + 1
        if name in lines:
            raise InputFileError(f"{path}:{line}: key {name} is given twice (first on line {lines[name]})")
        lines[name] = line
        _key_lines(value, name, lines, path)
