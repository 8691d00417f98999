"""dpo: Direct Preference Optimization on make_cot's preference pairs (TRL DPOTrainer).

Starts from the sft stage's model (``train.init=sft``, the default) or from the
base model (``train.init=base``): the paper's P2E-DPO is ``train.init=base``.
With LoRA the reference model is the starting model with the adapter switched
off, so no second copy is held. Output as for sft, under ``<run>/dpo/``.
"""

from __future__ import annotations

from typing import ClassVar

from omegaconf import DictConfig

from pipeline.stages import Stage, register
from pipeline.train import driver, settings
from pipeline.train.data import preference_length


def make_trainer(cfg, model, tok, train, evals, args: dict, peft, callbacks):
    from trl import DPOConfig, DPOTrainer

    d = cfg.train.dpo
    config = DPOConfig(**args, max_length=cfg.train.max_length, beta=float(d.beta), loss_type=[d.loss_type])
    return DPOTrainer(model=model, ref_model=None, args=config, train_dataset=train, eval_dataset=evals,
                      processing_class=tok, peft_config=peft, callbacks=callbacks)  # fmt: skip


RECIPE = driver.Recipe("dpo", "preference", lambda ds: ds, preference_length, make_trainer)


def check_preference_block(cfg: DictConfig, stage: str, keys: tuple[str, ...]) -> list[str]:
    block = (cfg.get("train") or {}).get(stage)
    if block is None:
        return [f"train.{stage}: missing from the preset (conf/train/)"]
    problems = [f"train.{stage}.{k}: missing from the preset (conf/train/)" for k in keys if k not in block]
    beta = block.get("beta")
    if "beta" in block and (not isinstance(beta, (int, float)) or isinstance(beta, bool) or beta <= 0):
        problems.append(f"train.{stage}.beta={beta!r}: expected a number > 0")
    return problems


class PreferenceStage(Stage):
    """dpo and cpo: the same inputs, bookkeeping and checks; only the trainer (the recipe) differs."""

    requires = ("make_cot",)  # and sft with train.init=sft (see upstream)
    config_keys = ("train", "model")
    rejected_file = None
    recipe: ClassVar[driver.Recipe]
    block_keys: ClassVar[tuple[str, ...]]  # the keys of train.<stage> the preset must have

    def upstream(self, cfg: DictConfig) -> tuple[str, ...]:
        return ("make_cot", "sft") if cfg.train.init == "sft" else ("make_cot",)

    def config_ignored(self, cfg: DictConfig) -> tuple[str, ...]:
        return tuple(f"train.{other}" for other in ("dpo", "cpo") if other != self.name)  # the other one's settings

    def validate_config(self, cfg: DictConfig) -> list[str]:
        return settings.check(cfg, self.name) + check_preference_block(cfg, self.name, self.block_keys)

    def run(self, ctx) -> dict:
        return driver.run(ctx, self.recipe)


@register
class DPO(PreferenceStage):
    name = "dpo"
    recipe = RECIPE
    block_keys = ("beta", "loss_type")
