"""The make_cot datasets, shaped for TRL and measured against ``max_length``.

- ``sft/``: rows of ``messages`` (system, user, assistant). They become TRL's
  conversational prompt-completion rows (prompt: system and user; completion:
  the assistant turn), so SFTTrainer's completion-only loss trains on the
  assistant part with any chat template (Qwen3's has no ``{% generation %}``
  markers, which ``assistant_only_loss`` would need).
- ``preference/``: TRL's conversational preference rows (prompt, chosen, rejected).

A row longer than ``max_length`` tokens (as the chat template renders it) would
be cut by the trainers, so its answer would lose its ``<FINAL>`` plan: such rows
are dropped, counted and logged, never truncated; if none is left the stage fails.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from pipeline.errors import InputFileError, StageFailed

log = logging.getLogger("pipeline.train")

SPLITS = ("train", "eval")
COLUMNS = {"sft": ("messages",), "preference": ("prompt", "chosen", "rejected")}


def load(make_cot_dir: Path, name: str):
    """The DatasetDict ``make_cot/<name>/`` with its two splits and the columns training needs."""
    import datasets

    folder = make_cot_dir / name
    run = make_cot_dir.parent.name
    if not folder.is_dir():
        raise InputFileError(f"{folder}: missing (make_cot finished without its {name} dataset); "
                             f"rerun `python -m pipeline stage=make_cot run={run} force=true`")  # fmt: skip
    try:
        dd = datasets.load_from_disk(str(folder))
    except Exception as exc:  # not a saved dataset: say which folder
        raise InputFileError(f"{folder}: not a saved datasets folder: {exc}".splitlines()[0]) from None
    if not isinstance(dd, datasets.DatasetDict) or any(s not in dd for s in SPLITS):
        raise InputFileError(f"{folder}: expected a DatasetDict with splits {', '.join(SPLITS)}")
    for split in SPLITS:
        lacking = [c for c in COLUMNS[name] if c not in dd[split].column_names]
        if lacking:
            raise InputFileError(f"{folder} ({split}): missing column(s) {', '.join(lacking)}")
    return dd


def to_prompt_completion(ds):
    """messages -> prompt (all turns but the last) and completion (the assistant's answer)."""

    def split(row):
        msgs = row["messages"]
        if not msgs or msgs[-1]["role"] != "assistant":
            raise InputFileError(f"sft row {row.get('problem_id')}: the last message must be the assistant's answer")
        return {"prompt": msgs[:-1], "completion": msgs[-1:]}

    return ds.map(split, remove_columns=["messages"])


def tiny_texts(make_cot_dir: Path) -> Callable[[], list[str]]:
    """The texts the tiny tokenizer learns from: every message of both train splits (same for sft, dpo, cpo)."""

    def texts() -> list[str]:
        out: list[str] = []
        sft, pref = load(make_cot_dir, "sft")["train"], load(make_cot_dir, "preference")["train"]
        for row in sft:
            out += [m["content"] for m in row["messages"]]
        for row in pref:
            out += [m["content"] for key in ("prompt", "chosen", "rejected") for m in row[key]]
        return out

    return texts


def _ids(tok, messages: list[dict]) -> list[int]:
    enc = tok.apply_chat_template(messages, tokenize=True, return_dict=True)
    return list(enc["input_ids"])


def sft_length(tok) -> Callable[[dict], list[int]]:
    """Tokens of a prompt-completion row as SFTTrainer renders it (prompt + completion through the template)."""
    return lambda row: [len(_ids(tok, row["prompt"] + row["completion"]))]


def preference_length(tok, adds_eos: bool = False) -> Callable[[dict], list[int]]:
    """Tokens of prompt+chosen and of prompt+rejected (both go through the model).

    ``adds_eos``: the trainer appends an eos token when the rendered answer does
    not end with one (CPOTrainer does), which the row must have room for.
    """

    def lengths(row) -> list[int]:
        out = []
        for key in ("chosen", "rejected"):
            ids = _ids(tok, row["prompt"] + row[key])
            out.append(len(ids) + (1 if adds_eos and ids and ids[-1] != tok.eos_token_id else 0))
        return out

    return lengths


@dataclass
class Filtered:
    dataset: object
    kept: int
    dropped: int
    longest: int  # tokens of the longest sequence seen (kept or not)
    tokens: int  # tokens of the kept rows (every sequence of a row): what one epoch trains on


def fit_length(ds, length: Callable[[dict], list[int]], max_length: int, split: str) -> Filtered:
    """Drop rows with a sequence over ``max_length`` (logged with their ids), keep the rest untouched."""
    sequences = [length(row) for row in ds]
    lengths = [max(seq) for seq in sequences]
    keep = [i for i, n in enumerate(lengths) if n <= max_length]
    dropped = len(lengths) - len(keep)
    if dropped:
        ids = [str(ds[i].get("problem_id", i)) for i, n in enumerate(lengths) if n > max_length]
        shown = ", ".join(ids[:5]) + (" ..." if len(ids) > 5 else "")
        log.warning("%s split: %d of %d rows are longer than train.max_length=%d tokens (longest %d) and are "
                    "dropped, not truncated: %s",
                    split, dropped, len(lengths), max_length, max(lengths), shown)  # fmt: skip
    tokens = sum(sum(sequences[i]) for i in keep)
    return Filtered(ds.select(keep) if dropped else ds, len(keep), dropped, max(lengths, default=0), tokens)


def require_rows(train: Filtered, max_length: int, name: str) -> None:
    if train.kept == 0:
        if train.dropped:
            raise StageFailed(f"every {name} train row is longer than train.max_length={max_length} tokens "
                              f"(longest {train.longest}): raise train.max_length")  # fmt: skip
        raise StageFailed(f"the {name} train split is empty: make_cot produced no training rows")
