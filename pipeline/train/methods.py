"""The training methods: one registry entry each, one stage each.

A :class:`Method` holds everything that differs between two training methods:
the make_cot dataset it trains on, how a row is shaped for its trainer and
measured in tokens, how its TRL trainer is built, where it may start from and
the keys of its ``train.<name>`` config block. The rest (data, length filter,
resume, export, metrics) is the same for all (:mod:`pipeline.train.driver`).

Registering a method (:func:`pipeline.train.stage.register_method`) registers its stage;
evaluate's model rows and the report read this registry too, so no other list
of "the stages that train" exists. Adding a method: docs/adding-a-training-method.md.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from typing import Any

from omegaconf import DictConfig

from pipeline.schema.train import Cpo, Dpo, Grpo
from pipeline.train import data, grpo

# The starting point that is no method: the base_model stage's model (model.path, or the tiny model).
BASE = "base"


@dataclass(frozen=True)
class TrainerParts:
    """What a method's ``make_trainer`` gets: everything already loaded, checked and filtered."""

    cfg: DictConfig
    block: Any  # the method's own train.<name> block, built as its Method.block dataclass (None when it has none)
    model: Any
    tokenizer: Any
    train: Any  # the train split, rows shaped by ``prepare`` and no longer than train.max_length
    eval: Any  # the eval split, or None (train.eval=false, or an empty split)
    args: dict  # TrainingArguments keyword arguments shared by every method (pipeline.train.settings)
    peft: Any  # the LoRA config, or None for full fine-tuning
    callbacks: list
    ctx: Any = None  # the stage's context, for a method that reads more than its dataset (grpo: the problems)


@dataclass(frozen=True)
class Method:
    name: str  # its stage's name and its config block train.<name>
    dataset: str  # the make_cot output it trains on: one of data.DATASETS
    prepare: Callable  # datasets.Dataset -> Dataset, rows in the shape the trainer reads
    length: Callable  # tokenizer -> (row -> tokens of every sequence the trainer makes of the row)
    make_trainer: Callable[[TrainerParts], Any]  # -> a transformers Trainer
    starts: tuple[str, ...]  # where it may start: BASE or an earlier method; train.init picks among several
    block: type | None  # the dataclass of its train.<name> block (its keys, types and rules); None: no block
    summary: str  # one line: what the stage trains (its description in the docs and errors)
    reads: tuple[str, ...] = ()  # more upstream stages than make_cot and its start (grpo: sample_problems)
    metrics: Callable[[Any], dict] | None = None  # trainer -> its own entries of metrics.json (grpo: rewards)
    check: Callable[[DictConfig], list[str]] | None = (
        None  # config -> problems of its valid block the schema cannot see
    )

    def start(self, cfg: DictConfig) -> str:
        """Where this run of the method starts: ``train.init`` when it has a choice, else its only start."""
        return str(cfg.train.init) if len(self.starts) > 1 else self.starts[0]


_METHODS: dict[str, Method] = {}


def add_method(method: Method) -> None:
    """Check a method and keep it; :func:`pipeline.train.stage.register_method` also makes its stage."""
    if method.dataset not in data.DATASETS:
        raise ValueError(
            f"training method {method.name}: dataset {method.dataset!r} is not one of "
            f"{', '.join(data.DATASETS)} (make_cot's datasets)"
        )
    unknown = [s for s in method.starts if s != BASE and s not in _METHODS]
    if not method.starts or unknown:
        raise ValueError(
            f"training method {method.name}: starts {method.starts!r} must name {BASE} or methods registered before it"
        )
    _METHODS[method.name] = method


def drop_method(name: str) -> bool:
    """Forget a method; True when it was registered."""
    return _METHODS.pop(name, None) is not None


def methods() -> dict[str, Method]:
    """Every registered method, in registration order (the built-in ones load with the stage registry)."""
    from pipeline.stages import registry

    registry()
    return dict(_METHODS)


# ---- the built-in methods ------------------------------------------------------------------------------------


def sft_trainer(p: TrainerParts):
    from trl import SFTConfig, SFTTrainer

    # Loss on the assistant's answer only (prompt-completion rows); no packing: every row was measured alone.
    config = SFTConfig(**p.args, max_length=p.cfg.train.max_length, completion_only_loss=True, packing=False)
    return SFTTrainer(
        model=p.model,
        args=config,
        train_dataset=p.train,
        eval_dataset=p.eval,
        processing_class=p.tokenizer,
        peft_config=p.peft,
        callbacks=p.callbacks,
    )


def dpo_trainer(p: TrainerParts):
    from trl import DPOConfig, DPOTrainer

    config = DPOConfig(**p.args, max_length=p.cfg.train.max_length, beta=p.block.beta, loss_type=[p.block.loss_type])
    # ref_model=None: with LoRA the reference is the starting model with the adapter off (no second copy).
    return DPOTrainer(
        model=p.model,
        ref_model=None,
        args=config,
        train_dataset=p.train,
        eval_dataset=p.eval,
        processing_class=p.tokenizer,
        peft_config=p.peft,
        callbacks=p.callbacks,
    )


def cpo_trainer(p: TrainerParts):
    # TRL warns on every import from trl.experimental; the stage knows, and says so in its docs.
    os.environ.setdefault("TRL_EXPERIMENTAL_SILENCE", "1")
    from trl.experimental.cpo import CPOConfig, CPOTrainer

    b = p.block
    # remove_unused_columns=False: its collator reads the tokenized columns (CPOTrainer warns and sets it otherwise).
    config = CPOConfig(
        **p.args,
        max_length=p.cfg.train.max_length,
        beta=b.beta,
        loss_type=b.loss_type,
        cpo_alpha=b.cpo_alpha,
        simpo_gamma=b.simpo_gamma,
        remove_unused_columns=False,
    )
    return CPOTrainer(
        model=p.model,
        args=config,
        train_dataset=p.train,
        eval_dataset=p.eval,
        processing_class=p.tokenizer,
        peft_config=p.peft,
        callbacks=p.callbacks,
    )


SFT = Method(
    name="sft",
    dataset="sft_dataset",
    prepare=data.to_prompt_completion,
    length=data.sft_length,
    make_trainer=sft_trainer,
    starts=(BASE,),
    block=None,
    summary="supervised fine-tuning on make_cot's chains of thought (TRL SFTTrainer)",
)
DPO = Method(
    name="dpo",
    dataset="preference_dataset",
    prepare=data.unchanged,
    length=data.preference_length,
    make_trainer=dpo_trainer,
    starts=(BASE, "sft"),  # the paper's P2E-DPO is train.init=base
    block=Dpo,
    summary="Direct Preference Optimization on make_cot's preference pairs (TRL DPOTrainer)",
)
CPO = Method(
    name="cpo",
    dataset="preference_dataset",
    prepare=data.unchanged,
    # CPOTrainer appends an eos token to an answer that does not end with one: the length counts it.
    length=partial(data.preference_length, adds_eos=True),
    make_trainer=cpo_trainer,
    starts=(BASE, "sft"),  # P2E-CPO is train.init=base, P2E-SFT-CPO train.init=sft
    block=Cpo,
    summary=(
        "TRL's Contrastive Preference Optimization on make_cot's preference pairs (not the paper's "
        "Constrained Policy Optimization)"
    ),
)
GRPO = Method(
    name="grpo",
    dataset="sft_dataset",  # its train split's prompts; the answers are the policy's own, scored by the validator
    prepare=grpo.to_prompts,
    length=grpo.prompt_length,
    make_trainer=grpo.make_trainer,
    starts=(BASE, "sft"),  # P2E-GRPO is train.init=base, P2E-SFT-GRPO train.init=sft
    block=Grpo,
    summary=(
        "GRPO (TRL GRPOTrainer) with the validator as reward: success and progress minus a cost for invalid, "
        "unparsable or cut-off answers, optionally a Lagrangian on the cost (the paper's Constrained Policy "
        "Optimization, read as RL)"
    ),
    reads=("sample_problems",),  # the problems and their PDDL files, to build each validator task once
    metrics=grpo.metrics,
    check=grpo.check,
)
# Registered by pipeline.stages.training, in this order (the chain's order of the training stages).
BUILTIN = (SFT, DPO, CPO, GRPO)
