"""Training throughput of the tiny preset: tokens per second of the sft stage, against bare TRL.

    python benchmarks/train.py [--rows 256] [--epochs 2] [--methods full lora]

Ours: ``stage=sft train=tiny`` in-process on synthetic make_cot data (the
tests' short blocksworld-like chains of thought) from the base_model stage's
tiny model, timed by the stage around
``trainer.train()``; tokens are the non-padding tokens of the rows trained
(``metrics.json``: ``tokens_per_second``). Baseline: TRL's SFTTrainer called
directly on the same rows, the same tiny base model and the same arguments,
timed the same way: the ratio is what the stage's wiring costs (or saves).
Prints a Markdown table and one JSON line.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tests"))  # the synthetic make_cot writer lives with the tests


def ours(out: Path, method: str, epochs: int) -> dict:
    from support.pipeline_run import run_stage

    run_stage(
        out,
        "stage=sft",
        f"run={method}",
        f"train.method={method}",
        f"train.epochs={epochs}",
        "train.max_length=512",
        "train.save_steps=100000",
        "train.eval=false",
        "force=true",
    )
    return json.loads((out / method / "sft" / "metrics.json").read_text())


def bare_trl(out: Path, method: str, epochs: int) -> float:
    """Tokens per second of SFTTrainer on the stage's own prepared rows and base model, without the stage."""
    from support.pipeline_run import config
    from transformers import AutoModelForCausalLM, AutoTokenizer, PrinterCallback
    from trl import SFTConfig, SFTTrainer

    from pipeline.cot.datasets import load_datasets
    from pipeline.train import data
    from pipeline.train.model import peft_config

    cfg = config(
        out, "stage=sft", f"run={method}", f"train.method={method}", f"train.epochs={epochs}", "train.max_length=512"
    )
    base = out / method / "base_model" / "model"
    tok = AutoTokenizer.from_pretrained(base)
    train = data.to_prompt_completion(load_datasets(out / method / "make_cot", "sft")["train"])
    tokens = sum(data.sft_length(tok)(row)[0] for row in train) * epochs
    t = cfg.train
    args = SFTConfig(
        output_dir=str(out / "bare"),
        num_train_epochs=epochs,
        learning_rate=t.learning_rate,
        per_device_train_batch_size=t.per_device_batch_size,
        gradient_accumulation_steps=t.gradient_accumulation_steps,
        max_length=512,
        use_cpu=True,
        bf16=False,
        activation_checkpointing=False,
        save_strategy="no",
        report_to=[],
        logging_steps=1,
        disable_tqdm=True,
        seed=0,
    )
    trainer = SFTTrainer(
        model=AutoModelForCausalLM.from_pretrained(base),
        args=args,
        train_dataset=train,
        processing_class=tok,
        peft_config=peft_config(cfg),
    )
    trainer.remove_callback(PrinterCallback)
    t0 = time.monotonic()
    trainer.train()
    return tokens / (time.monotonic() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", type=int, default=256, help="SFT rows (train split)")
    ap.add_argument("--epochs", type=int, default=2)
    ap.add_argument("--methods", nargs="+", default=["full", "lora"])
    a = ap.parse_args()
    os.environ.setdefault("TOKENIZERS_PARALLELISM", "false")
    import torch
    from support.cot_data import ready_to_train

    results = []
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        for method in a.methods:
            ready_to_train(out, method, n_train=a.rows, n_eval=0)  # make_cot's stand-in and the tiny base model
            ours(out, method, 1)  # warm-up: pays first-call costs
            baseline = bare_trl(out, method, a.epochs)
            m = ours(out, method, a.epochs)
            results.append(
                {
                    "method": method,
                    "rows": m["rows"]["train"],
                    "steps": m["steps"],
                    "tokens": m["session_tokens"],
                    "seconds": m["seconds"],
                    "tokens_per_second": m["tokens_per_second"],
                    "bare_trl_tokens_per_second": round(baseline, 1),
                    "ratio": round(m["tokens_per_second"] / baseline, 2),
                }
            )
    print(f"tiny preset, {a.epochs} epochs of {a.rows} rows, torch threads {torch.get_num_threads()}\n")
    print("| method | rows | steps | tokens | seconds | stage tokens/s | bare TRL tokens/s | ratio |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for r in results:
        print(
            f"| {r['method']} | {r['rows']} | {r['steps']} | {r['tokens']} | {r['seconds']:.1f} | "
            f"{r['tokens_per_second']:.0f} | {r['bare_trl_tokens_per_second']:.0f} | {r['ratio']:.2f} |"
        )
    print(json.dumps({"benchmark": "train_tiny", "threads": torch.get_num_threads(), "results": results}))


if __name__ == "__main__":
    main()
