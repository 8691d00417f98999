"""cpo: TRL's Contrastive Preference Optimization on make_cot's preference pairs.

Note the name: the paper's "CPO" is Constrained Policy Optimization (Achiam et
al., 2017); what TRL offers, and this stage runs, is Contrastive Preference
Optimization (Xu et al., 2024: a DPO-like loss without a reference model plus a
behaviour-cloning term on the chosen answer, weight ``train.cpo.cpo_alpha``).
``trl.experimental.cpo.CPOTrainer`` in TRL 1.x. The paper's P2E-CPO is
``train.init=base``, P2E-SFT-CPO is ``train.init=sft`` (the default). Output as
for sft, under ``<run>/cpo/``.
"""

from __future__ import annotations

import os
from functools import partial

from pipeline.stages import register
from pipeline.stages.dpo import PreferenceStage
from pipeline.train import driver
from pipeline.train.data import preference_length


def make_trainer(cfg, model, tok, train, evals, args: dict, peft, callbacks):
    # TRL warns on every import from trl.experimental; the stage knows, and says so in its docs.
    os.environ.setdefault("TRL_EXPERIMENTAL_SILENCE", "1")
    from trl.experimental.cpo import CPOConfig, CPOTrainer

    c = cfg.train.cpo
    # remove_unused_columns=False: its collator reads the tokenized columns (CPOTrainer warns and sets it otherwise).
    config = CPOConfig(**args, max_length=cfg.train.max_length, beta=float(c.beta), loss_type=c.loss_type,
                       cpo_alpha=float(c.cpo_alpha), simpo_gamma=float(c.simpo_gamma),
                       remove_unused_columns=False)  # fmt: skip
    return CPOTrainer(model=model, args=config, train_dataset=train, eval_dataset=evals, processing_class=tok,
                      peft_config=peft, callbacks=callbacks)  # fmt: skip


# CPOTrainer appends an eos token to an answer that does not end with one: the length counts it.
RECIPE = driver.Recipe("cpo", "preference", lambda ds: ds, partial(preference_length, adds_eos=True), make_trainer)


@register
class CPO(PreferenceStage):
    name = "cpo"
    recipe = RECIPE
    block_keys = ("beta", "loss_type", "cpo_alpha", "simpo_gamma")
