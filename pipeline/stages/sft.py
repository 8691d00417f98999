"""sft: supervised fine-tuning on make_cot's chains of thought (TRL SFTTrainer, PEFT LoRA by default).

Loss on the assistant's answer only: rows go to TRL as conversational
prompt-completion pairs and SFTTrainer masks the prompt. The model comes from
``model.path`` or, with ``train=tiny`` and no path, a tiny Llama built from
the run's own texts. Output under ``<run>/sft/``: ``model/`` (LoRA merged,
with tokenizer and chat template), ``adapter/``, ``checkpoints/``,
``metrics.json``, ``loss.png``. See ``pipeline.train.driver`` for resume.
"""

from __future__ import annotations

from omegaconf import DictConfig

from pipeline.stages import Stage, register
from pipeline.train import data, driver, settings


def make_trainer(cfg, model, tok, train, evals, args: dict, peft, callbacks):
    from trl import SFTConfig, SFTTrainer

    config = SFTConfig(**args, max_length=cfg.train.max_length, completion_only_loss=True, packing=False)
    return SFTTrainer(model=model, args=config, train_dataset=train, eval_dataset=evals, processing_class=tok,
                      peft_config=peft, callbacks=callbacks)  # fmt: skip


RECIPE = driver.Recipe("sft", "sft", data.to_prompt_completion, data.sft_length, make_trainer)


@register
class SFT(Stage):
    name = "sft"
    requires = ("make_cot",)
    config_keys = ("train", "model")
    config_ignore = ("train.init", "train.dpo", "train.cpo")  # settings of the preference stages only
    rejected_file = None  # rows too long are counted in metrics.json and the manifest, not records

    def validate_config(self, cfg: DictConfig) -> list[str]:
        return settings.check(cfg, self.name)

    def run(self, ctx) -> dict:
        return driver.run(ctx, RECIPE)
