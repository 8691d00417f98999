"""base_model: the model training starts from and evaluate's ``base`` row answers with.

- ``model.path`` given: the folder is checked (config.json, a tokenizer; no
  weights read) and recorded with its fingerprint in ``source.json``; its
  weights are not copied. A hub id (``owner/name``) is recorded as it is.
- no ``model.path``, with a preset that has a ``train.tiny`` block: a
  random-init small Llama with a byte-level BPE tokenizer trained on make_cot's
  training texts (every message of both train splits) is built into
  ``model/`` (:mod:`pipeline.models.tiny`). The same texts and seed give the
  same model.

Readers go through :func:`base_model_path` (and :func:`base_model_source`).
"""

from __future__ import annotations

import logging
import shutil
from pathlib import Path

from omegaconf import DictConfig

from pipeline.errors import PipelineError
from pipeline.models.base import given_source, tiny_source
from pipeline.outputs import Output
from pipeline.stages import Stage, register
from pipeline.stages.make_cot import MakeCot
from pipeline.train import data, settings

log = logging.getLogger("pipeline.train")


@register
class BaseModel(Stage):
    name = "base_model"
    requires = ("make_cot",)  # the tiny model's tokenizer learns from make_cot's texts (see upstream)
    config_keys = ("model", "train")
    model = Output("model", "model", format="folder", optional=True)  # the tiny model; absent with model.path
    source = Output("source", "source.json", format="json")  # what the base model is (pipeline.models.base)

    def upstream(self, cfg: DictConfig) -> tuple[str, ...]:
        return () if cfg.model.path is not None else self.requires

    def config_ignored(self, cfg: DictConfig) -> tuple[str, ...]:
        # Of train, only the tiny block shapes the model built here; with model.path nothing of it does.
        keep = () if cfg.model.path is not None else ("tiny",)
        # Of model, only the path: a preset's sampling or thinking switch changes how it is talked to, not it.
        return tuple(f"train.{key}" for key in cfg.train if key not in keep) + tuple(
            f"model.{key}" for key in cfg.model if key != "path"
        )

    def validate_config(self, cfg: DictConfig) -> list[str]:
        return settings.base_model_problems(cfg)

    def run(self, ctx) -> dict:
        model_dir = ctx.output_path("model")
        if ctx.cfg.model.path is None:
            source = _tiny(ctx, model_dir)
        else:
            source = given_source(ctx.cfg.model.path)
            shutil.rmtree(model_dir, ignore_errors=True)  # a tiny model of an earlier run is not the base now
        ctx.write("source", source)
        log.info("base_model: %s (%s)", source["path"] or model_dir, source["kind"])
        return {"source": source}


def _tiny(ctx, model_dir: Path) -> dict:
    from accelerate import PartialState

    state = PartialState()  # under a multi-process launch one process builds, the others wait for it
    if state.is_main_process:
        build_tiny(ctx, model_dir)
    state.wait_for_everyone()
    return tiny_source(model_dir)


def training_texts(ctx) -> list[str]:
    """What the tiny tokenizer learns from: every message of both train splits, sft rows first."""
    sft = data.load(ctx, MakeCot.sft_dataset)["train"]
    preference = data.load(ctx, MakeCot.preference_dataset)["train"]
    texts = [m["content"] for row in sft for m in row["messages"]]
    texts += [m["content"] for row in preference for key in ("prompt", "chosen", "rejected") for m in row[key]]
    return texts


def build_tiny(ctx, model_dir: Path) -> None:
    """The tiny model in ``model_dir``, written beside and renamed, so the folder is complete or absent."""
    from pipeline.models.tiny import build_tiny_model

    t = ctx.cfg.train.tiny
    log.info(
        "building the tiny model (%d layers, hidden %d) with a tokenizer trained on the run's texts",
        t.layers,
        t.hidden_size,
    )
    tmp = model_dir.with_name(f".{model_dir.name}.tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    build_tiny_model(
        tmp,
        training_texts(ctx),
        vocab_size=t.vocab_size,
        hidden_size=t.hidden_size,
        layers=t.layers,
        heads=t.heads,
        seed=t.seed,
        max_positions=t.max_positions,
        init_std=t.init_std,
        pieces=t.pieces,
    )
    shutil.rmtree(model_dir, ignore_errors=True)
    tmp.rename(model_dir)


def base_model_source(ctx) -> dict:
    """The base_model stage's ``source.json``, checked against this run's ``model.path``."""
    source = ctx.read(BaseModel.source)
    wanted = ctx.cfg.model.path
    held = source.get("model_path")
    if wanted != held:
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
        return str(ctx.path(BaseModel.model))
    return source["path"]
