"""One training stage from start to finish: data, model, resume, TRL trainer, export, metrics.

The stage modules (sft, dpo, cpo) give a :class:`Recipe`: which make_cot
dataset, how to measure a row, and how to build their TRL trainer. The rest is
the same for all three:

- a *stamp* (hash of the stage's config, the upstream manifests and, for
  ``train.init=sft``, the sft manifest) is written next to the checkpoints; a
  rerun with the same stamp resumes from the last checkpoint, a rerun with a
  different one starts over (the checkpoints belong to another experiment);
- a finished stage (``metrics.json`` with the same stamp and a model folder)
  is not trained again; ``force=true`` wipes the stage folder (the runner does) and retrains;
- rows too long for ``train.max_length`` are dropped and counted (``data``);
- output: ``model/`` (merged), ``adapter/`` (LoRA only), ``checkpoints/``,
  ``metrics.json``, ``loss.png``.
"""

from __future__ import annotations

import json
import logging
import os
import shutil
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from pipeline.config import stage_config
from pipeline.errors import ConfigError
from pipeline.io import atomic_write_json, content_hash
from pipeline.train import base_model, data, report, settings

log = logging.getLogger("pipeline.train")

CHECKPOINTS = "checkpoints"
STAMP = "stamp.json"
METRICS = "metrics.json"


@dataclass
class Recipe:
    stage: str  # sft | dpo | cpo
    dataset: str  # make_cot/<dataset>: "sft" or "preference"
    prepare: Callable  # Dataset -> Dataset in the shape the trainer reads
    length: Callable  # tokenizer -> (row -> tokens)
    # (cfg, model, tokenizer, train, eval or None, TrainingArguments kwargs, peft config, callbacks) -> trainer
    make_trainer: Callable


def _stamp(ctx, init_hash: str | None) -> str:
    return content_hash({"config": stage_config(ctx.cfg, ctx.stage.config_keys, ctx.stage.config_ignored(ctx.cfg)), "upstream": ctx.upstream_hashes,
                         "init": init_hash}, length=64)  # fmt: skip


def _start_over_if_stale(stage_dir: Path, stamp: str) -> None:
    """Keep checkpoints and the tiny base only when they were made for this very stamp."""
    path = stage_dir / CHECKPOINTS / STAMP
    if path.exists() and json.loads(path.read_text()).get("stamp") == stamp:
        return
    outputs = ("checkpoints", "base_model", "adapter", "model", METRICS, "loss.png")
    stale = [p for p in outputs if (stage_dir / p).exists()]
    if stale:
        log.warning("the config or inputs changed since %s was written: starting over (removing %s)",
                    stage_dir, ", ".join(stale))  # fmt: skip
    for name in stale:
        p = stage_dir / name
        shutil.rmtree(p) if p.is_dir() else p.unlink()
    atomic_write_json(path, {"stamp": stamp})


def _finished(stage_dir: Path, stamp: str) -> dict | None:
    path = stage_dir / METRICS
    if not path.exists() or base_model.check_model_path(str(stage_dir / "model")):
        return None
    metrics = json.loads(path.read_text())
    return metrics if metrics.get("stamp") == stamp else None


def _epoch_at(checkpoint: str | None) -> float:
    if checkpoint is None:
        return 0.0
    state = json.loads((Path(checkpoint) / "trainer_state.json").read_text())
    return float(state.get("epoch") or 0.0)


def _summary(metrics: dict) -> dict:
    rows = metrics["rows"]
    return {
        "counts": {"rows_trained": rows["train"], "rows_eval": rows["eval"],
                   "dropped_too_long": rows["dropped_too_long"]["train"] + rows["dropped_too_long"]["eval"]},
        **{k: metrics[k] for k in ("model", "init", "base_model", "init_manifest", "train_loss_first",
                                   "train_loss_last", "eval_loss", "steps", "tokens_per_second")},
    }  # fmt: skip


def run(ctx, recipe: Recipe) -> dict:
    import datasets
    from accelerate import PartialState

    datasets.disable_progress_bars()  # TRL's tokenizing passes would print a bar each; the stage has its own

    cfg, stage_dir = ctx.cfg, ctx.dir
    state = PartialState()
    launched = int(os.environ.get("WORLD_SIZE") or "1")
    if launched > 1 and state.num_processes != launched:
        # e.g. torchrun on CPU: every process would think it is the only one and they would overwrite each other.
        raise ConfigError([(f"{launched} processes were launched but accelerate sees {state.num_processes}: "
                            "on CPU train in one process; on GPUs start the stage with `accelerate launch` "
                            "(see the README, 'Many GPUs')")])  # fmt: skip
    make_cot = ctx.upstream_dir("make_cot")
    dd = data.load(make_cot, recipe.dataset)
    from_sft = recipe.stage != "sft" and cfg.train.init == "sft"
    init = base_model.sft_source(ctx.run_dir, recipe.stage, cfg.run) if from_sft else None
    stamp = _stamp(ctx, init.manifest_hash if init else None)
    if state.is_main_process:
        _start_over_if_stale(stage_dir, stamp)
    state.wait_for_everyone()
    done = _finished(stage_dir, stamp)
    if done is not None:
        log.info("stage %s: already trained with this config (%s); force=true retrains",
                 recipe.stage, stage_dir / "model")  # fmt: skip
        return _summary(done)

    with state.main_process_first():  # the main process builds the tiny model, the others then read it
        source = init or base_model.resolve(cfg, recipe.stage, ctx.run_dir, stage_dir, data.tiny_texts(make_cot))
    tok = base_model.load_tokenizer(source.path)
    max_length = cfg.train.max_length
    measure = recipe.length(tok)
    train = data.fit_length(recipe.prepare(dd["train"]), measure, max_length, "train")
    data.require_rows(train, max_length, recipe.dataset)
    evals = data.fit_length(recipe.prepare(dd["eval"]), measure, max_length, "eval")
    eval_ds = evals.dataset if cfg.train.eval and evals.kept else None

    from transformers import TrainerCallback, set_seed
    from transformers.trainer_utils import get_last_checkpoint

    from pipeline.train.export import save_final
    from pipeline.train.progress import ProgressBar

    precision = settings.precision(cfg)
    set_seed(cfg.train.seed)  # the LoRA init and the shuffling order follow the seed
    model = base_model.load_model(source.path, cfg, precision)
    peft = base_model.peft_config(cfg)
    ckpt_dir = stage_dir / CHECKPOINTS
    bar = ProgressBar(recipe.stage)
    callbacks: list[TrainerCallback] = [bar]
    trainer = recipe.make_trainer(cfg, model, tok, train.dataset, eval_ds, settings.training_arguments(cfg, ckpt_dir),
                                  peft, callbacks)  # fmt: skip
    from transformers.trainer_callback import PrinterCallback

    trainer.remove_callback(PrinterCallback)  # the progress bar logs the losses instead of printing dicts

    last = get_last_checkpoint(str(ckpt_dir)) if ckpt_dir.is_dir() else None
    if last:
        log.info("stage %s: resuming from %s", recipe.stage, last)
    epoch_before = _epoch_at(last)
    t0 = time.monotonic()
    try:
        out = trainer.train(resume_from_checkpoint=last)
    finally:
        bar.close()
    seconds = time.monotonic() - t0
    eval_loss = trainer.evaluate()["eval_loss"] if eval_ds is not None else None
    save_final(trainer, tok, source.path, base_model.torch_dtype(precision), peft is not None, stage_dir)

    history = trainer.state.log_history
    train_losses, eval_losses = report.losses(history)
    # Tokens (no padding) from our own row lengths, the same way for all three trainers
    # (transformers' counter cannot see CPO's batches): one epoch is train.tokens.
    epochs_done = float(trainer.state.epoch or 0.0)
    session_tokens = round(train.tokens * (epochs_done - epoch_before))
    metrics = {
        "stage": recipe.stage,
        "stamp": stamp,
        "model": "model",
        "method": cfg.train.method,
        "init": source.kind,
        "base_model": source.path,
        "init_manifest": source.manifest_hash,
        "train_loss_first": train_losses[0][1] if train_losses else None,
        "train_loss_last": train_losses[-1][1] if train_losses else None,
        "train_loss_mean": out.training_loss,
        "eval_loss": eval_loss,
        "steps": trainer.state.global_step,
        "epochs": trainer.state.epoch,
        "resumed_from_step": int(Path(last).name.split("-")[-1]) if last else 0,
        "rows": {
            "train": train.kept,
            "eval": evals.kept,
            "dropped_too_long": {"train": train.dropped, "eval": evals.dropped},
        },
        "max_length": max_length,
        "longest_row_tokens": max(train.longest, evals.longest),
        "tokens_per_epoch": train.tokens,
        "tokens": round(train.tokens * epochs_done),
        "session_tokens": session_tokens,
        "seconds": round(seconds, 3),
        "tokens_per_second": round(session_tokens / seconds, 1) if seconds > 0 else None,
        "precision": precision,
        "device": str(trainer.args.device),
        "world_size": trainer.args.world_size,
        "losses": [{"step": s, "loss": v} for s, v in train_losses],
    }
    if state.is_main_process:
        report.plot_losses(stage_dir / "loss.png", f"{recipe.stage} ({cfg.train.method}, {source.kind})",
                           train_losses, eval_losses)  # fmt: skip
        atomic_write_json(stage_dir / METRICS, metrics)  # last: its presence marks a finished training
    state.wait_for_everyone()
    return _summary(metrics)
