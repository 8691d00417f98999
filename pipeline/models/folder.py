"""A model folder on disk: is it loadable, and what identifies it (without reading any weights)."""

from __future__ import annotations

import re
from pathlib import Path

from pipeline.io import content_hash
from pipeline.llm.transformers_backend import TOKENIZER_FILES
from pipeline.models.weights import PickleWeightsRefused, pickle_only

# "owner/name": what the hub calls a model. Only tried when no such local folder exists.
_HUB_ID = re.compile(r"^[A-Za-z0-9][\w.-]*/[\w.-]+$")


def is_hub_id(path: str) -> bool:
    """True for an ``owner/name`` that is not a local folder: transformers fetches it where the machine is online."""
    return not Path(path).expanduser().exists() and bool(_HUB_ID.match(path))


def check_model_path(path: str) -> str | None:
    """The problem with a model folder (None when it looks loadable); reads no weights."""
    p = Path(path).expanduser()
    if not p.exists():
        if is_hub_id(path):
            return None
        return f"model.path={path}: no such folder (expected a local model folder with config.json and a tokenizer)"
    if not p.is_dir():
        return f"model.path={path}: not a folder (expected a model folder with config.json and a tokenizer)"
    if not (p / "config.json").is_file():
        return f"model.path={path}: the folder has no config.json, so it holds no transformers model"
    if not any((p / f).is_file() for f in TOKENIZER_FILES):
        return f"model.path={path}: the folder has no tokenizer (none of {', '.join(TOKENIZER_FILES)})"
    found = pickle_only(p)
    return str(PickleWeightsRefused(f"model.path={path}", path, found)) if found else None


def folder_fingerprint(path: Path) -> str:
    """Changes when the model in the folder does: name, size and mtime of every file (weights are not read)."""
    files = sorted(p for p in path.rglob("*") if p.is_file())
    return content_hash([(str(p.relative_to(path)), p.stat().st_size, p.stat().st_mtime_ns) for p in files])
