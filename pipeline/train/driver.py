"""One training stage from start to finish: data, model, resume, TRL trainer, export, metrics.

Every stage made from a :class:`~pipeline.train.methods.Method` runs :func:`run`.
The training is one item of the runner's contract, keyed by what the manifest
hashes (the stage's config and its upstream manifests):

- ``stage=all`` skips a complete stage from its manifest; a direct rerun with the
  same key finds the finished training in the runner's cache and trains nothing;
- checkpoints lie under ``checkpoints/<key>/``: a rerun with the same key resumes
  from the last one; with another key it starts over and removes the other key's
  checkpoints (they belong to another experiment); ``force=true`` wipes the stage
  folder (the runner does) and retrains;
- rows too long for ``train.max_length`` are dropped and counted per plan-length
  bin (a warning in the log, metrics.json's ``rows_per_bin`` and
  ``dropped_over_max_length``, the manifest summary) and listed in
  rejected.jsonl with reason ``too_long``;
- outputs: ``model/`` (merged, with its model card README.md: pipeline.train.card),
  ``metrics.json``, ``adapter/`` (LoRA only), ``loss.png``, ``checkpoints/``.
"""

from __future__ import annotations

import logging
import os
import shutil
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from pipeline.config import stage_config
from pipeline.errors import ConfigError, PipelineError
from pipeline.models.folder import folder_fingerprint
from pipeline.records import Reason, Record, Rejection
from pipeline.train import data, report, settings
from pipeline.train.card import model_card
from pipeline.train.export import save_final
from pipeline.train.methods import Method, TrainerParts
from pipeline.train.model import Start, load_model, load_tokenizer, peft_config, starting_model, torch_dtype
from pipeline.work import Item, Outcome

log = logging.getLogger("pipeline.train")

# Outputs of an earlier training that a new one replaces (the checkpoints are sorted out by key).
FINAL_OUTPUTS = ("model", "adapter", "metrics", "loss_plot")


@dataclass
class TrainingRun(Record):
    """A finished training as the runner's cache keeps it: its metrics and the model folder it wrote."""

    metrics: dict[str, Any]
    model_fingerprint: str


@dataclass
class Fit:
    trainer: Any
    output: Any  # what trainer.train() returned
    resumed_from: str | None  # the checkpoint it resumed from
    epoch_before: float  # epochs done before this session
    seconds: float
    eval_loss: float | None
    precision: str
    peft: bool  # LoRA: the adapter is merged into model/


def run(ctx, method: Method) -> dict:
    """Train (or find trained) this stage's model; returns the manifest summary."""
    _refuse_unseen_processes()
    _check_launch(ctx.cfg)
    stage, config = ctx.stage, ctx.config  # the key: the stage's part of the config as composed
    key = ctx.key("train", stage_config(config, stage.config_keys, stage.config_ignored(config)), ctx.upstream_hashes)
    [outcome] = ctx.map(lambda keys: [_train(ctx, method, k) for k in keys], [Item(key, key)], batch=1)
    done = outcome.records[0]
    if outcome.reused:
        model_dir = ctx.output_path("model")
        if not model_dir.is_dir() or folder_fingerprint(model_dir) != done.model_fingerprint:
            raise PipelineError(
                f"{model_dir}: changed or removed since stage {method.name} trained it with this "
                f"config; rerun with force=true to train it again"
            )
        log.info("stage %s: already trained with this config (%s); force=true retrains", method.name, model_dir)
    return _summary(done.metrics)


def _refuse_unseen_processes() -> None:
    from accelerate import PartialState

    launched = int(os.environ.get("WORLD_SIZE") or "1")
    seen = PartialState().num_processes
    if launched > 1 and seen != launched:
        # e.g. torchrun on CPU: every process would think it is the only one and they would overwrite each other.
        raise ConfigError(
            [
                (
                    f"{launched} processes were launched but accelerate sees {seen}: "
                    "on CPU train in one process; on GPUs start the stage with `accelerate launch` "
                    "(see docs/training.md, 'Many GPUs')"
                )
            ]
        )


def _check_launch(cfg) -> None:
    """A preset that expects ``accelerate launch --config_file X`` (train.accelerate_config) says so when it lacks
    it."""
    expected = cfg.train.accelerate_config
    if not expected:
        return
    from pipeline.train.model import under_deepspeed

    try:
        kind = yaml.safe_load(Path(expected).read_text(encoding="utf-8")).get("distributed_type")
    except (OSError, AttributeError, yaml.YAMLError):
        kind = None  # relative to another folder, or not a config: say what was expected all the same
    launched = under_deepspeed() if kind in (None, "DEEPSPEED") else int(os.environ.get("WORLD_SIZE") or "1") > 1
    if not launched:
        log.warning(
            "train.accelerate_config=%s: this preset (%s) expects to run under it, but the stage was not "
            "started so; full fine-tuning this model on one device will most likely run out of "
            "memory. Start it with `accelerate launch --config_file %s -m pipeline stage=... <same "
            "overrides>` (docs/training.md, 'Many GPUs')",
            expected,
            cfg.train.suggested_model or "this model",
            expected,
        )


def _summary(metrics: dict) -> dict:
    rows = metrics["rows"]
    return {
        "counts": {
            "rows_trained": rows["train"],
            "rows_eval": rows["eval"],
            "dropped_too_long": rows["dropped_too_long"]["train"] + rows["dropped_too_long"]["eval"],
        },
        **{
            k: metrics[k]
            for k in (
                "model",
                "init",
                "base_model",
                "init_manifest",
                "train_loss_first",
                "train_loss_last",
                "eval_loss",
                "steps",
                "tokens_per_second",
            )
        },
        # only the bins that lost rows (an empty mapping: nothing was dropped)
        "dropped_over_max_length": {
            split: {b: n for b, n in bins.items() if n}
            for split, bins in metrics.get("dropped_over_max_length", {}).items()
            if any(bins.values())
        },
    }


def _start_clean(ctx, key: str) -> None:
    """Keep only this key's checkpoints; remove the final outputs of any earlier training."""
    checkpoints = ctx.output_path("checkpoints")
    stale = [p for p in checkpoints.iterdir() if p.name != key] if checkpoints.is_dir() else []
    stale += [p for p in (ctx.output_path(name) for name in FINAL_OUTPUTS) if p.exists()]
    if stale:
        log.warning(
            "stage %s: starting a training for this config and inputs; removing what an earlier one left: %s",
            ctx.stage.name,
            ", ".join(str(p.relative_to(ctx.dir)) for p in stale),
        )
    for p in stale:
        shutil.rmtree(p) if p.is_dir() else p.unlink()


def _train(ctx, method: Method, key: str) -> Outcome:
    from accelerate import PartialState

    state = PartialState()
    if state.is_main_process:
        _start_clean(ctx, key)
    state.wait_for_everyone()
    start = starting_model(ctx, method)
    tok = load_tokenizer(start.path, ctx.cfg.trust_remote_code)
    max_length = ctx.cfg.train.max_length
    dd = data.load(ctx, method.dataset)
    measure = method.length(tok)
    train = data.fit_length(method.prepare(dd["train"]), measure, max_length, "train")
    data.require_rows(train, max_length, data.DATASETS[method.dataset])
    evals = data.fit_length(method.prepare(dd["eval"]), measure, max_length, "eval")
    fit = _fit(ctx, method, start, tok, train, evals, ctx.output_path("checkpoints") / key)
    metrics = _metrics(ctx, method, start, fit, train, evals)
    save_final(
        fit.trainer,
        tok,
        start.path,
        torch_dtype(fit.precision),
        fit.peft,
        ctx.output_path("model"),
        ctx.output_path("adapter"),
        ctx.cfg.trust_remote_code,
        model_card(ctx.config, method, metrics, ctx.upstream_hashes.get("make_cot")),
    )
    if state.is_main_process:
        train_losses, eval_losses = report.losses(fit.trainer.state.log_history)
        report.plot_losses(
            ctx.output_path("loss_plot"),
            f"{method.name} ({ctx.cfg.train.method}, {start.kind})",
            train_losses,
            eval_losses,
        )
        ctx.write("metrics", metrics)
    state.wait_for_everyone()
    rejections = [
        Rejection(
            Reason.TOO_LONG,
            f"{t.tokens} tokens > train.max_length={max_length} ({t.split} split)",
            family=t.family,
            problem_id=t.problem_id,
            info={"split": t.split, "tokens": t.tokens},
        )
        for t in train.too_long + evals.too_long
    ]
    fingerprint = folder_fingerprint(ctx.output_path("model"))
    return Outcome(records=[TrainingRun(metrics, fingerprint)], rejections=rejections)


def _fit(ctx, method: Method, start: Start, tok, train: data.Filtered, evals: data.Filtered, ckpt_dir: Path) -> Fit:
    """Build the method's trainer, train (resuming from the last checkpoint of this key), evaluate, export."""
    from transformers import set_seed
    from transformers.trainer_callback import PrinterCallback
    from transformers.trainer_utils import get_last_checkpoint

    from pipeline.train.progress import ProgressBar

    # TRL's and PEFT's arguments are mapped from the composed config (pipeline.train.settings, model);
    # the method's own block arrives typed, as ctx.cfg built it (its Method.block dataclass).
    cfg = ctx.config
    precision = settings.precision(cfg)
    set_seed(cfg.train.seed)  # the LoRA init and the shuffling order follow the seed
    model = load_model(start.path, cfg, precision)
    peft = peft_config(cfg)
    eval_ds = evals.dataset if cfg.train.eval and evals.kept else None
    bar = ProgressBar(method.name)
    parts = TrainerParts(
        cfg,
        getattr(ctx.cfg.train, method.name) if method.block is not None else None,
        model,
        tok,
        train.dataset,
        eval_ds,
        settings.training_arguments(cfg, ckpt_dir),
        peft,
        [bar],
        ctx,
    )
    trainer = method.make_trainer(parts)
    trainer.remove_callback(PrinterCallback)  # the progress bar logs the losses instead of printing dicts
    last = get_last_checkpoint(str(ckpt_dir)) if ckpt_dir.is_dir() else None
    if last:
        log.info("stage %s: resuming from %s", method.name, last)
    epoch_before = report.epoch_at(last)
    t0 = time.monotonic()
    try:
        output = trainer.train(resume_from_checkpoint=last)
    finally:
        bar.close()
    seconds = time.monotonic() - t0
    eval_loss = trainer.evaluate()["eval_loss"] if eval_ds is not None else None
    return Fit(trainer, output, last, epoch_before, seconds, eval_loss, precision, peft is not None)


def _metrics(ctx, method: Method, start: Start, fit: Fit, train: data.Filtered, evals: data.Filtered) -> dict:
    trainer = fit.trainer
    train_losses, _ = report.losses(trainer.state.log_history)
    # Tokens (no padding) from our own row lengths, the same way for every trainer
    # (transformers' counter cannot see CPO's batches): one epoch is train.tokens.
    epochs_done = float(trainer.state.epoch or 0.0)
    session_tokens = round(train.tokens * (epochs_done - fit.epoch_before))
    return {
        "stage": method.name,
        "model": "model",
        "method": ctx.cfg.train.method,
        "init": start.kind,
        "base_model": start.path,
        "init_manifest": ctx.upstream_hashes.get(start.stage),
        "train_loss_first": train_losses[0][1] if train_losses else None,
        "train_loss_last": train_losses[-1][1] if train_losses else None,
        "train_loss_mean": fit.output.training_loss,
        "eval_loss": fit.eval_loss,
        "steps": trainer.state.global_step,
        "epochs": trainer.state.epoch,
        "resumed_from_step": int(Path(fit.resumed_from).name.split("-")[-1]) if fit.resumed_from else 0,
        "rows": {
            "train": train.kept,
            "eval": evals.kept,
            "dropped_too_long": {"train": train.dropped, "eval": evals.dropped},
        },
        # Per plan-length bin (make_cot's length_bin), measured with the starting model's tokenizer before
        # training: every row, and the rows over train.max_length that were dropped (the report shows both).
        "rows_per_bin": {"train": train.rows_per_bin, "eval": evals.rows_per_bin},
        "dropped_over_max_length": {"train": train.dropped_per_bin, "eval": evals.dropped_per_bin},
        "max_length": ctx.cfg.train.max_length,
        "longest_row_tokens": max(train.longest, evals.longest),
        "tokens_per_epoch": train.tokens,
        "tokens": round(train.tokens * epochs_done),
        "session_tokens": session_tokens,
        "seconds": round(fit.seconds, 3),
        "tokens_per_second": round(session_tokens / fit.seconds, 1) if fit.seconds > 0 else None,
        "precision": fit.precision,
        "device": str(trainer.args.device),
        "world_size": trainer.args.world_size,
        "losses": [{"step": s, "loss": v} for s, v in train_losses],
        **(method.metrics(trainer) if method.metrics else {}),  # a method's own entries (grpo: its rewards)
    }
