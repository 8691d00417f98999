"""The base model of a run: what the base_model stage records, and where its readers find the model.

The base_model stage writes ``source.json``, one of:

- ``{"kind": "tiny", "model_path": null, "path": null, "fingerprint": ...}``: the tiny model it
  built into its own ``model`` folder (read with ``ctx.path("base_model", "model")``);
- ``{"kind": "path", "model_path": "<model.path>", "path": "<folder or hub id>", "fingerprint": ...}``:
  the model the user named; its weights stay where they are (no copy of a multi-GB folder).

Readers (training with ``train.init=base``, evaluate's ``base`` row) call :func:`base_model_path`,
which also refuses a base_model output made for another ``model.path`` than the current config's.
"""

from __future__ import annotations

from pathlib import Path

from pipeline.errors import PipelineError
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


def base_model_source(ctx) -> dict:
    """The base_model stage's ``source.json``, checked against this run's ``model.path``."""
    source = ctx.read("base_model", "source")
    wanted = ctx.cfg.model.path
    held = source.get("model_path")
    if (None if wanted is None else str(wanted)) != held:
        what = f"model.path={held}" if held is not None else "the tiny model (model.path=null)"
        asked = f"model.path={wanted}" if wanted is not None else "model.path=null (the tiny model)"
        raise PipelineError(
            f"stage '{ctx.stage.name}': the base_model stage of run '{ctx.cfg.run}' holds {what}, "
            f"but this config asks for {asked}: rerun `python -m pipeline stage=base_model "
            f"run={ctx.cfg.run}`"
        )
    return source


def base_model_path(ctx) -> str:
    """What ``from_pretrained`` gets for the run's base model: the tiny model's folder, or model.path."""
    source = base_model_source(ctx)
    if source["kind"] == "tiny":
        return str(ctx.path("base_model", "model"))
    return source["path"]
