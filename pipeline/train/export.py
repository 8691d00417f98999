"""The final model folder: LoRA merged into its base, with the tokenizer and chat template.

``trainer.save_model`` is called on every process (under DeepSpeed ZeRO-3 it
gathers the sharded weights); the merge then runs on the main process alone, on
a fresh copy of the base loaded on the CPU, so it never depends on how the
training copy was sharded or quantized (a QLoRA adapter is merged into the
unquantized base). The model card goes in as README.md. The folder is written under a temporary name and renamed,
so ``model/`` is either complete or absent.
"""

from __future__ import annotations

import logging
import shutil
from pathlib import Path

log = logging.getLogger("pipeline.train")


def save_final(
    trainer,
    tokenizer,
    base_path: str,
    dtype,
    is_peft: bool,
    model_dir: Path,
    adapter_dir: Path,
    trust_remote_code: bool,
    card: str | None = None,
) -> Path:
    """Write ``model_dir`` (and ``adapter_dir`` for LoRA): the stage's declared outputs, with the model card
    ``card`` as its README.md; returns ``model_dir``."""
    tmp = model_dir.with_name(f".{model_dir.name}.tmp")
    target = adapter_dir if is_peft else tmp
    trainer.save_model(str(target))  # collective: every process takes part
    if trainer.accelerator.is_main_process:
        if is_peft:
            _merge(base_path, adapter_dir, dtype, tmp, trust_remote_code)
        tokenizer.save_pretrained(tmp)  # with its chat template, so the model folder stands alone
        if card is not None:  # in before the rename: model/ is whole with its card or absent
            (tmp / "README.md").write_text(card, encoding="utf-8")
        if model_dir.exists():
            shutil.rmtree(model_dir)
        tmp.rename(model_dir)
        log.info("model saved to %s", model_dir)
    trainer.accelerator.wait_for_everyone()
    return model_dir


def _merge(base_path: str, adapter_dir: Path, dtype, out: Path, trust_remote_code: bool) -> None:
    from peft import PeftModel
    from transformers import AutoModelForCausalLM

    from pipeline.models import remote_code, weights

    weights.refuse_pickle(base_path, f"model {base_path}")
    # The same setting the training copy was loaded with: a base that loaded then loads now.
    base = remote_code.load(
        AutoModelForCausalLM.from_pretrained,
        base_path,
        trust_remote_code,
        f"model {base_path}",
        dtype=dtype,
        **weights.LOAD_KWARGS,
    )
    merged = PeftModel.from_pretrained(base, str(adapter_dir)).merge_and_unload()
    merged.save_pretrained(out)
