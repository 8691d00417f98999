"""base_model: the model training starts from and evaluate's ``base`` row answers with.

- ``model.path`` given: the folder is checked (config.json, a tokenizer; no
  weights read) and recorded with its fingerprint in ``source.json``; its
  weights are not copied. A hub id (``owner/name``) is recorded as it is.
- no ``model.path``, with a preset that has a ``train.tiny`` block: a
  random-init small Llama with a byte-level BPE tokenizer trained on make_cot's
  training texts (every message of both train splits) is built into
  ``model/`` (:mod:`pipeline.models.tiny`). The same texts and seed give the
  same model.

Readers go through :func:`pipeline.models.base.base_model_path`.
"""

from __future__ import annotations

import logging
import shutil
from pathlib import Path

from omegaconf import DictConfig

from pipeline.models.base import given_source, tiny_source
from pipeline.outputs import Output
from pipeline.stages import Stage, register
from pipeline.train import data, settings

log = logging.getLogger("pipeline.train")


@register
class BaseModel(Stage):
    name = "base_model"
    requires = ("make_cot",)  # the tiny model's tokenizer learns from make_cot's texts (see upstream)
    config_keys = ("model", "train")
    outputs = (
        Output("model", "model", format="folder", optional=True),  # the tiny model; absent with model.path
        Output("source", "source.json", format="json"),  # what the base model is (pipeline.models.base)
    )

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
            source = given_source(str(ctx.cfg.model.path))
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
    sft = data.load(ctx, "sft_dataset")["train"]
    preference = data.load(ctx, "preference_dataset")["train"]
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
        pieces=str(t.get("pieces", "gpt2")),
    )
    shutil.rmtree(model_dir, ignore_errors=True)
    tmp.rename(model_dir)
