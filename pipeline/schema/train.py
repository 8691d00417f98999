"""train: the settings every training stage shares (conf/train/*.yaml presets).

The checks that need more than the config (a CUDA GPU for qlora and bf16/fp16,
bitsandbytes, a usable model.path) stay with the training stages.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

from pipeline.schema.fields import choices, rule

Tuning = choices("Tuning", ("lora", "full", "qlora"))  # which weights train (train.method)
Precision = choices("Precision", ("auto", "bf16", "fp16", "fp32"))
Extract = choices("Extract", ("lenient", "strict"))  # how a <FINAL> block is read (pipeline.pddl.plan_text)
QuantType = choices("QuantType", ("nf4", "fp4"))
CpoLoss = choices("CpoLoss", ("sigmoid", "hinge", "ipo", "simpo", "alphapo"))  # TRL CPOConfig.loss_type


def _modules(value: Any) -> str | None:
    if isinstance(value, str) and value or isinstance(value, list) and value and all(isinstance(m, str) for m in value):
        return None
    return "expected all-linear or a list of module names"


def _steps(value: int) -> str | None:
    return None if value == -1 or value >= 1 else "expected -1 (use epochs) or a whole number >= 1"


def _report_to(value: Any) -> str | None:
    """none, one integration's name, or a list of names (which ones exist and are installed: the stage checks)."""
    if isinstance(value, str) and value.strip():
        return None
    if isinstance(value, list) and all(isinstance(v, str) and v.strip() for v in value):
        return None
    return "expected none, an integration's name (tensorboard, wandb, ...) or a list of them"


TinyPieces = choices("TinyPieces", ("gpt2", "atoms"))
VllmMode = choices("VllmMode", ("colocate", "server"))  # TRL GRPOConfig.vllm_mode


@dataclass
class Lora:
    r: int = field(metadata=rule(min=1))
    alpha: float
    dropout: float = field(metadata=rule(min=0, lt=1))
    target_modules: Any = field(metadata=rule(check=_modules))


@dataclass
class Qlora:
    quant_type: QuantType
    double_quant: bool


@dataclass
class Tiny:
    vocab_size: int = field(metadata=rule(min=1))
    pieces: TinyPieces  # what BPE merges within: gpt2 (its byte-level regex) | atoms (whole PDDL atom parts)
    hidden_size: int = field(metadata=rule(min=1))
    layers: int = field(metadata=rule(min=1))
    heads: int = field(metadata=rule(min=1))
    max_positions: int = field(metadata=rule(min=1))
    init_std: float = field(metadata=rule(gt=0))
    seed: int


@dataclass
class GrpoReward:
    success: float = field(metadata=rule(min=0))
    progress: float = field(metadata=rule(min=0))


@dataclass
class GrpoCost:
    invalid: float = field(metadata=rule(min=0))
    unparsable: float = field(metadata=rule(min=0))
    over_budget: float = field(metadata=rule(min=0))
    weight: float = field(metadata=rule(min=0))  # the cost's weight (the Lagrangian's starting weight)


@dataclass
class GrpoLagrangian:
    enabled: bool
    d: float = field(metadata=rule(min=0))  # the constraint: expected cost <= d
    lr: float = field(metadata=rule(gt=0))  # the dual ascent step


# A training method's own block train.<name> is a dataclass named by its entry (Method.block, pipeline.train.methods);
# the built-in methods' blocks live here, a plugin method's in its own module.


@dataclass
class Dpo:
    """train.dpo, the dpo stage's own block (TRL DPOConfig)."""

    beta: float = field(metadata=rule(gt=0))  # strength of the pull towards the reference (starting) model
    loss_type: str = field(metadata=rule(min_len=1))  # DPO's own loss; TRL lists the others (ipo, hinge, ...)


@dataclass
class Cpo:
    """train.cpo, the cpo stage's own block (TRL's experimental CPOConfig)."""

    beta: float = field(metadata=rule(gt=0))
    loss_type: CpoLoss
    cpo_alpha: float = field(metadata=rule(min=0))  # weight of the behaviour-cloning (NLL) term
    simpo_gamma: float  # target reward margin, only for loss_type=simpo


@dataclass
class Grpo:
    """train.grpo, the grpo stage's own block (TRL GRPOConfig and our validator reward)."""

    num_generations: int = field(metadata=rule(min=2))  # GRPO's group: answers sampled per prompt
    max_completion_length: int = field(metadata=rule(min=1))
    temperature: float = field(metadata=rule(gt=0))
    beta: float = field(metadata=rule(min=0))  # KL weight towards the starting model (0: no reference model)
    # RL on top of sft wants a far smaller step than sft's, more answers a step and fewer steps than sft's
    # epochs: grpo's own, null for train.learning_rate / per_device_batch_size / epochs. A train.max_steps >= 1
    # still wins over max_steps. per_device_batch_size: answers per device per step (whole groups or not).
    learning_rate: float | None = field(metadata=rule(gt=0))
    per_device_batch_size: int | None = field(metadata=rule(min=1))
    max_steps: int | None = field(metadata=rule(min=1))
    extract: Extract
    # Generate the answers with vLLM (TRL's GRPOConfig.use_vllm): hashed, since its sampling is not
    # transformers' (other answers, so another model). vllm_mode: colocate (in the training process) or
    # server (a `trl vllm-serve` started beside it); only how it runs.
    use_vllm: bool
    vllm_mode: VllmMode = field(metadata=rule(speed=True))
    reward: GrpoReward
    cost: GrpoCost
    lagrangian: GrpoLagrangian


@dataclass
class Train:
    # train.<name> is the own block of the stage <name> when that stage hashes train (a training method's
    # settings, e.g. train.dpo): the method declares and checks it, so adding a method does not touch this file.
    STAGE_BLOCKS: ClassVar[bool] = True

    method: Tuning
    init: str = field(metadata=rule(min_len=1))  # base or an earlier method: the method's own starts decide
    max_length: int = field(metadata=rule(min=8))
    # Train on a seeded subset of this many train rows (null: all of them): learning curves over data size.
    rows: int | None = field(metadata=rule(min=1))
    epochs: int = field(metadata=rule(min=1))
    max_steps: int = field(metadata=rule(check=_steps))
    learning_rate: float = field(metadata=rule(gt=0))
    per_device_batch_size: int = field(metadata=rule(min=1))  # not speed: the effective batch changes the updates
    gradient_accumulation_steps: int = field(metadata=rule(min=1))
    optimizer: str = field(metadata=rule(min_len=1))  # a TrainingArguments optim name
    weight_decay: float = field(metadata=rule(min=0))
    lr_scheduler: str = field(metadata=rule(min_len=1))
    warmup: float = field(metadata=rule(min=0))  # optimizer steps, or a fraction < 1 of all steps
    max_grad_norm: float = field(metadata=rule(min=0))
    seed: int = field(metadata=rule(min=0))
    precision: Precision
    # Recomputes the same activations in the backward pass: memory for time.
    activation_checkpointing: bool = field(metadata=rule(speed=True))
    # Where the trainer's logs go besides metrics.json (TrainingArguments.report_to): only how a stage runs.
    report_to: Any = field(metadata=rule(check=_report_to, speed=True))
    logging_steps: int = field(metadata=rule(min=1))  # not speed: the loss curve in metrics.json has this resolution
    save_steps: int = field(metadata=rule(min=1, speed=True))  # checkpoints only decide how much a resume redoes
    save_total_limit: int | None = field(metadata=rule(min=1, speed=True))  # null keeps all
    eval: bool
    lora: Lora
    qlora: Qlora
    # The accelerate config file the preset expects to be launched with (ZeRO-3 for the 8B): a stage started
    # otherwise logs the command. Hashed although it only spreads the work: it is a preset's constant, not a
    # per-run choice, so hashing it never retrains anything (and keeps the list of unhashed keys short).
    accelerate_config: str | None = field(metadata=rule(min_len=1, expect="an accelerate config file"))
    suggested_model: str | None = field(metadata=rule(min_len=1, expect="a model name"))
    tiny: Tiny | None
