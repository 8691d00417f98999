"""Where a training stage's starting model comes from, and how it is loaded.

Three sources, in this order of precedence:
- ``train.init=sft`` (dpo and cpo only): the sft stage's merged model;
- ``model.path``: a local model folder (or, where the machine is online, a hub id);
- neither, with a preset that has a ``train.tiny`` block: a random-init small
  Llama with a tokenizer trained on the run's own SFT texts, built into the
  stage folder (``pipeline.models.tiny``). The same texts and seed give the
  same model, so sft, dpo and cpo of one run start from the same tiny base.

Folders are checked before torch is imported or any weight is read.
"""

from __future__ import annotations

import logging
import re
from dataclasses import dataclass
from pathlib import Path

from omegaconf import DictConfig

from pipeline.errors import MissingUpstreamError, PipelineError
from pipeline.io import file_hash
from pipeline.llm.transformers_backend import TOKENIZER_FILES

log = logging.getLogger("pipeline.train")

# "owner/name": what the hub calls a model. Only tried when no such local folder exists.
_HUB_ID = re.compile(r"^[A-Za-z0-9][\w.-]*/[\w.-]+$")


def check_model_path(path: str) -> str | None:
    """The problem with a model folder (None when it looks loadable); reads no weights."""
    p = Path(path).expanduser()
    if not p.exists():
        if _HUB_ID.match(path):
            return None  # a hub id: transformers fetches it where the machine is online
        return f"model.path={path}: no such folder (expected a local model folder with config.json and a tokenizer)"
    if not p.is_dir():
        return f"model.path={path}: not a folder (expected a model folder with config.json and a tokenizer)"
    if not (p / "config.json").is_file():
        return f"model.path={path}: the folder has no config.json, so it holds no transformers model"
    if not any((p / f).is_file() for f in TOKENIZER_FILES):
        return f"model.path={path}: the folder has no tokenizer (none of {', '.join(TOKENIZER_FILES)})"
    return None


@dataclass
class Source:
    path: str  # what from_pretrained gets
    kind: str  # "sft" | "path" | "tiny"
    manifest_hash: str | None = None  # the sft stage's manifest, for the resume stamp and the summary


def sft_source(run_dir: Path, stage: str, run: str) -> Source:
    manifest = run_dir / "sft" / "manifest.json"
    if not manifest.exists():
        raise MissingUpstreamError(stage, "sft", run, str(manifest))
    model = run_dir / "sft" / "model"
    problem = check_model_path(str(model))
    if problem:
        raise PipelineError(f"stage '{stage}' starts from the sft model (train.init=sft), but {problem}; "
                            f"rerun `python -m pipeline stage=sft run={run} force=true`")  # fmt: skip
    return Source(str(model), "sft", file_hash(manifest))


def resolve(cfg: DictConfig, stage: str, run_dir: Path, stage_dir: Path, texts) -> Source:
    """The starting model of ``stage``; builds the tiny model (from ``texts()``) when that is the source."""
    if stage != "sft" and cfg.train.init == "sft":
        return sft_source(run_dir, stage, cfg.run)
    if cfg.model.path is not None:
        local = Path(cfg.model.path).expanduser()
        return Source(str(local) if local.exists() else str(cfg.model.path), "path")  # else a hub id
    return Source(str(build_tiny(cfg, stage_dir / "base_model", texts)), "tiny")


def build_tiny(cfg: DictConfig, out: Path, texts) -> Path:
    """The tiny base model in ``out``, built once (a resumed run reuses it: checkpoints refer to it)."""
    if not check_model_path(str(out)) and (out / "model.safetensors").exists():
        return out
    from pipeline.models.tiny import build_tiny_model

    t = cfg.train.tiny
    log.info("building the tiny model (%d layers, hidden %d) with a tokenizer trained on the run's texts",
             t.layers, t.hidden_size)  # fmt: skip
    return build_tiny_model(
        out, list(texts()), vocab_size=t.vocab_size, hidden_size=t.hidden_size, layers=t.layers, heads=t.heads,
        seed=t.seed, max_positions=t.max_positions, init_std=t.init_std,
    )  # fmt: skip


def load_tokenizer(path: str):
    from transformers import AutoTokenizer

    try:
        tok = AutoTokenizer.from_pretrained(path)
    except Exception as exc:  # a broken or unreachable tokenizer is the user's to fix: one line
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


def load_model(path: str, cfg: DictConfig, precision: str):
    """The model to train: full precision (or bf16), or 4-bit quantized for QLoRA."""
    from transformers import AutoModelForCausalLM

    kwargs: dict = {"dtype": torch_dtype(precision)}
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
    try:
        return AutoModelForCausalLM.from_pretrained(path, **kwargs)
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
