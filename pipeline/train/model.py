"""The model a training stage starts from: where it is, and how it is loaded (tokenizer, weights, LoRA).

A method starts from ``base`` (the base_model stage's model: ``model.path`` or
the tiny model) or from an earlier method's saved model (``train.init=sft``),
read through ``ctx.path``; the runner has made sure that stage finished.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

from omegaconf import DictConfig

from pipeline.errors import PipelineError, RemoteCodeRefused
from pipeline.models import remote_code, weights
from pipeline.models.folder import check_model_path
from pipeline.stages import registry
from pipeline.stages.base_model import BaseModel, base_model_path, base_model_source
from pipeline.train.methods import BASE, Method


@dataclass(frozen=True)
class Start:
    path: str  # what from_pretrained gets
    kind: str  # tiny | path (the base model) | the method it continues (sft)
    stage: str  # the stage the model comes from: base_model or that method


def start_stage(start: str) -> str:
    """The stage holding a starting model: base_model's for ``base``, else that method's."""
    return BaseModel.name if start == BASE else start


def upstream_of(method: Method, cfg: DictConfig) -> str:
    """The stage holding the model this run of ``method`` starts from."""
    return start_stage(method.start(cfg))


def starting_model(ctx, method: Method) -> Start:
    start = method.start(ctx.cfg)
    if start == BASE:
        kind = base_model_source(ctx)["kind"]
        return Start(base_model_path(ctx), kind, BaseModel.name)
    path = ctx.path(registry()[start].model)
    problem = check_model_path(str(path))
    if problem:
        raise PipelineError(
            f"stage '{method.name}' starts from the {start} model (train.init={start}), but {problem}; "
            f"rerun `python -m pipeline stage={start} run={ctx.cfg.run} force=true`"
        )
    return Start(str(path), start, start)


def load_tokenizer(path: str, trust_remote_code: bool):
    from transformers import AutoTokenizer

    try:
        tok = remote_code.load(AutoTokenizer.from_pretrained, path, trust_remote_code, f"model {path}")
    except RemoteCodeRefused:
        raise
    except Exception as exc:  # noqa: BLE001 - tokenizer classes raise many kinds; the user's to fix: one line
        raise PipelineError(f"model {path}: cannot load its tokenizer: {exc}".splitlines()[0]) from None
    if not getattr(tok, "chat_template", None):
        raise PipelineError(f"model {path}: the tokenizer has no chat template, so chats cannot become training text")
    if tok.pad_token is None:
        tok.pad_token = tok.eos_token  # batching needs a pad token; the loss masks padding anyway
    return tok


def torch_dtype(precision: str):
    import torch

    # fp16 training keeps fp32 master weights (AMP); bf16 trains the weights in bf16 directly.
    return torch.bfloat16 if precision == "bf16" else torch.float32


def under_deepspeed() -> bool:
    """Whether this process was started by ``accelerate launch`` with a DeepSpeed config."""
    return os.environ.get("ACCELERATE_USE_DEEPSPEED", "").lower() in ("1", "true")


def load_dtype(cfg: DictConfig, precision: str):
    """The dtype the trained weights are held in.

    Full fine-tuning in bf16 loads the weights in fp32 and lets the trainer's bf16 autocast compute: Adam's steps
    at lr 1e-5 are below bf16's resolution (8 bits of mantissa) for most weights and would round away, so a model
    held in bf16 barely moves. DeepSpeed keeps fp32 master weights itself, so under it the bf16 copy is enough (and
    halves what each process loads). LoRA trains an fp32 adapter (PEFT's default) over a frozen base: bf16 is fine.
    """
    import torch

    if cfg.train.method == "full" and precision == "bf16" and not under_deepspeed():
        return torch.float32
    return torch_dtype(precision)


def load_model(path: str, cfg: DictConfig, precision: str):
    """The model to train: fp32 master weights for full fine-tuning, bf16 for LoRA, or 4-bit quantized for QLoRA."""
    from transformers import AutoModelForCausalLM

    kwargs: dict = {"dtype": load_dtype(cfg, precision)}
    if cfg.train.method == "qlora":
        import torch
        from accelerate import PartialState
        from transformers import BitsAndBytesConfig

        q = cfg.train.qlora
        kwargs["quantization_config"] = BitsAndBytesConfig(
            load_in_4bit=True,
            bnb_4bit_quant_type=q.quant_type,
            bnb_4bit_use_double_quant=q.double_quant,
            bnb_4bit_compute_dtype=torch.bfloat16 if precision == "bf16" else torch.float16,
        )
        kwargs["device_map"] = {"": PartialState().process_index}  # each process holds its own quantized copy
    weights.refuse_pickle(path, f"model {path}")
    kwargs.update(weights.LOAD_KWARGS)
    try:
        return remote_code.load(
            AutoModelForCausalLM.from_pretrained, path, cfg.trust_remote_code, f"model {path}", **kwargs
        )
    except RemoteCodeRefused:
        raise
    except (OSError, ValueError) as exc:  # unreachable hub id, unknown architecture, broken weights
        raise PipelineError(f"model {path}: cannot load it: {exc}".splitlines()[0]) from None


def peft_config(cfg: DictConfig):
    """LoRA settings for lora and qlora; None for full fine-tuning."""
    if cfg.train.method == "full":
        return None
    from omegaconf import OmegaConf
    from peft import LoraConfig

    lora = cfg.train.lora
    targets = lora.target_modules
    return LoraConfig(
        r=lora.r,
        lora_alpha=lora.alpha,
        lora_dropout=float(lora.dropout),
        target_modules=targets if isinstance(targets, str) else list(OmegaConf.to_container(targets)),
        task_type="CAUSAL_LM",
    )
