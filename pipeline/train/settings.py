"""The ``train`` config: the checks the schema cannot make, and its mapping onto TRL's TrainingArguments.

Types, ranges and missing keys of ``train`` are the schema's (``pipeline/schema/train.py``), checked
first; what is left here needs more than the config: where a method may start, a GPU and
bitsandbytes for qlora and bf16/fp16, a usable ``model.path``, the tiny model's length, and each
method's own block ``train.<name>``. Every default lives in ``conf/train/*.yaml``.
"""

from __future__ import annotations

import importlib.util
from dataclasses import fields
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from pipeline.models.context import model_context
from pipeline.models.folder import check_model_path
from pipeline.schema.check import check as check_schema
from pipeline.train.methods import BASE, Method


def cuda_available() -> bool:
    import torch

    return torch.cuda.is_available()


def check(cfg: DictConfig, method: Method) -> list[str]:
    """Every problem with ``train`` (and ``model.path``) for ``method``'s stage that the schema does not see."""
    t = cfg.train
    problems: list[str] = []
    if t.method == "qlora":
        problems += _qlora_problems()
    if len(method.starts) > 1 and t.init not in method.starts:
        starts = ", ".join(f"{s} (the {'base_model' if s == BASE else s} stage's model)" for s in method.starts)
        problems.append(f"train.init={t.init!r}: {method.name} starts from one of {starts}")
    if t.precision in ("bf16", "fp16") and not cuda_available():
        problems.append(f"train.precision={t.precision}: needs a CUDA GPU; on CPU use auto or fp32")
    if method.start(cfg) == BASE:
        problems += base_model_problems(cfg) + tiny_length_problems(cfg)
    problems += report_to_problems(t.report_to)
    blocks = block_problems(cfg, method)
    if not blocks and method.check is not None:  # the method's own checks read its block: a valid one
        blocks = method.check(cfg)
    return problems + context_length_problems(cfg) + blocks


def report_targets(value) -> list[str]:
    """train.report_to as TrainingArguments takes it: a list of integration names, empty for none."""
    names = [value] if isinstance(value, str) else list(value)
    return [n for n in names if n != "none"]


def report_to_problems(value) -> list[str]:
    """Every name of train.report_to must be an integration transformers has, and installed here."""
    from transformers.integrations import integration_utils as hf

    problems = []
    installed = set(hf.get_available_reporting_integrations())
    for name in report_targets(value):
        if name not in hf.INTEGRATION_TO_CALLBACK:
            known = ", ".join(sorted(hf.INTEGRATION_TO_CALLBACK))
            problems.append(f"train.report_to: {name!r} is not one of none, {known}")
        elif name not in installed:
            problems.append(f"train.report_to={name}: needs the {name} package (pip install {name}); or set none")
    return problems


def context_length_problems(cfg: DictConfig) -> list[str]:
    """A training row may not be longer than the base model's context (a trained model keeps its base's)."""
    ctx = model_context(cfg.model.path)
    if ctx is None or cfg.train.max_length <= ctx.tokens:
        return []
    return [
        (
            f"train.max_length={cfg.train.max_length}: longer than the context of model.path={cfg.model.path} "
            f"({ctx.tokens} tokens: {ctx.how}); lower train.max_length, or extend the model's context "
            "(rope_scaling yarn in its config.json, as the model card describes)"
        )
    ]


def block_problems(cfg: DictConfig, method: Method) -> list[str]:
    """The method's own ``train.<name>`` block against its dataclass (``Method.block``): keys, types, rules."""
    if method.block is None:
        return []
    block = cfg.train.get(method.name)
    if block is None:
        return [f"train.{method.name}: missing from the preset (conf/train/)"]
    problems = check_schema(OmegaConf.to_container(block, resolve=True), method.block, f"train.{method.name}")
    return [f"{p} from the preset (conf/train/)" if p.endswith(": missing") else p for p in problems]


def _qlora_problems() -> list[str]:
    """QLoRA quantizes the frozen base with bitsandbytes, which needs a CUDA GPU."""
    problems = []
    if importlib.util.find_spec("bitsandbytes") is None:
        problems.append("train.method=qlora: needs bitsandbytes (pip install bitsandbytes); use train.method=lora")
    if not cuda_available():
        problems.append(
            "train.method=qlora: needs a CUDA GPU (bitsandbytes 4-bit layers); on CPU use train.method=lora or full"
        )
    return problems


def base_model_problems(cfg: DictConfig) -> list[str]:
    """``model.path`` must be usable, or the preset must build the tiny model (checked before anything loads)."""
    path = cfg.model.path
    if path is not None:
        problem = check_model_path(str(path))
        return [problem] if problem else []
    if cfg.train.tiny is None:
        hint = cfg.train.suggested_model or "a base model"
        return [
            (
                f"model.path: required with this train preset (a local folder of {hint}); only train=tiny "
                "builds its own model"
            )
        ]
    return []


def tiny_length_problems(cfg: DictConfig) -> list[str]:
    """Training rows must fit the tiny model it starts from (the model cannot take longer sequences)."""
    tiny = cfg.train.tiny
    if cfg.model.path is not None or tiny is None:
        return []
    if cfg.train.max_length > tiny.max_positions:
        return [
            (
                f"train.max_length={cfg.train.max_length}: longer than the tiny model's "
                f"train.tiny.max_positions={tiny.max_positions}; raise that too"
            )
        ]
    return []


def precision(cfg: DictConfig) -> str:
    """bf16 on a GPU that has it (auto), else fp32; CPU training is always fp32."""
    p = cfg.train.precision
    if p != "auto":
        return p
    if cuda_available():
        import torch

        return "bf16" if torch.cuda.is_bf16_supported() else "fp16"
    return "fp32"


def training_arguments(cfg: DictConfig, output_dir: Path) -> dict:
    """Keyword arguments shared by SFTConfig, DPOConfig and CPOConfig (all TrainingArguments)."""
    from transformers import TrainingArguments

    t = cfg.train
    prec = precision(cfg)
    kwargs = {
        "output_dir": str(output_dir),
        "num_train_epochs": t.epochs,
        "max_steps": t.max_steps,
        "learning_rate": float(t.learning_rate),
        "per_device_train_batch_size": t.per_device_batch_size,
        "per_device_eval_batch_size": t.per_device_batch_size,
        "gradient_accumulation_steps": t.gradient_accumulation_steps,
        "optim": t.optimizer,
        "weight_decay": float(t.weight_decay),
        "lr_scheduler_type": t.lr_scheduler,
        "warmup_steps": t.warmup,  # steps, or a fraction < 1 of all steps
        "max_grad_norm": float(t.max_grad_norm),
        "seed": t.seed,
        "data_seed": t.seed,
        "bf16": prec == "bf16",
        "fp16": prec == "fp16",
        "use_cpu": not cuda_available(),
        "logging_steps": t.logging_steps,
        "logging_first_step": True,  # train_loss_first is the loss before any update has had much effect
        "save_strategy": "steps",
        "save_steps": t.save_steps,
        "save_total_limit": t.save_total_limit,
        "eval_strategy": "no",  # evaluated once at the end (train.eval), so checkpoints stay cheap
        "report_to": report_targets(t.report_to),
        "disable_tqdm": True,  # our progress bar (pipeline.train.progress) replaces transformers' tqdm
        "dataloader_num_workers": 0,
    }
    # transformers 5.23 renamed gradient_checkpointing to activation_checkpointing (the old name warns).
    names = {f.name for f in fields(TrainingArguments)}
    key = "activation_checkpointing" if "activation_checkpointing" in names else "gradient_checkpointing"
    kwargs[key] = t.activation_checkpointing
    return kwargs
