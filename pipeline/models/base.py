"""The base model of a run: what the base_model stage records in ``source.json``, one of:

- ``{"kind": "tiny", "model_path": null, "path": null, "fingerprint": ...}``: the tiny model it
  built into its own ``model`` folder (``BaseModel.model``);
- ``{"kind": "path", "model_path": "<model.path>", "path": "<folder or hub id>", "fingerprint": ...}``:
  the model the user named; its weights stay where they are (no copy of a multi-GB folder).

Readers (training with ``train.init=base``, evaluate's ``base`` row) call
:func:`pipeline.stages.base_model.base_model_path`, which also refuses a base_model output made
for another ``model.path`` than the current config's.
"""

from __future__ import annotations

from pathlib import Path

from pipeline.models.folder import folder_fingerprint, is_hub_id

SOURCE_KINDS = ("tiny", "path")


def given_source(model_path: str) -> dict:
    """``source.json`` for ``model.path``: the folder (or hub id) to load and what identifies it."""
    local = Path(model_path).expanduser()
    if is_hub_id(model_path):
        return {"kind": "path", "model_path": model_path, "path": model_path, "fingerprint": model_path}
    return {"kind": "path", "model_path": model_path, "path": str(local), "fingerprint": folder_fingerprint(local)}


def tiny_source(model_dir: Path) -> dict:
    """``source.json`` for the tiny model built into ``model_dir``."""
    return {"kind": "tiny", "model_path": None, "path": None, "fingerprint": folder_fingerprint(model_dir)}
