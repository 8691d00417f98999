"""make_cot's datasets, shaped for TRL and measured against ``max_length``.

- ``sft_dataset``: rows of ``messages`` (system, user, assistant). They become
  TRL's conversational prompt-completion rows (prompt: system and user;
  completion: the assistant turn), so SFTTrainer's completion-only loss trains
  on the assistant part with any chat template (Qwen3's has no
  ``{% generation %}`` markers, which ``assistant_only_loss`` would need).
- ``preference_dataset``: TRL's conversational preference rows (prompt, chosen, rejected), as they are.

A row longer than ``max_length`` tokens (as the chat template renders it) would
be cut by the trainers, so its answer would lose its ``<FINAL>`` plan: such rows
are dropped, never truncated. The drop is loud: every row is measured with the
starting model's own tokenizer before training, and the rows and drops are
counted per plan-length bin (the row's ``length_bin``), since long plans are
the ones that go and a silent drop would tilt the bin mix towards short plans.
The counts go to a warning in the log and to metrics.json; if no row is left the stage fails.

``train.rows`` (null: every row) trains on a seeded subset of the train split
instead, for learning curves (benchmarks/learning_curve.py): the first N of one
permutation of the split seeded by ``train.seed``, so a given N is the same rows
every time and a larger N holds every row of a smaller one. It applies in
:func:`load`, before any method shapes or measures a row, so sft, dpo, cpo and
grpo choose their rows the same way (from their own dataset's train split), and
only for a stage that hashes ``train.rows``: base_model reads these datasets too
(the tiny tokenizer learns from every row) but does not hash it, so it must see
the whole split. The eval split is never cut: the eval loss of every N is
measured on the same rows.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass, field

from pipeline.cot.datasets import load_datasets
from pipeline.errors import ConfigError, InputFileError, StageFailed
from pipeline.outputs import Output
from pipeline.sampling.bins import bin_order
from pipeline.stages.make_cot import MakeCot

log = logging.getLogger("pipeline.train")

# make_cot's datasets outputs -> their schema in pipeline.cot.datasets
DATASETS = {"sft_dataset": "sft", "preference_dataset": "preference"}


def load(ctx, output: Output | str):
    """make_cot's DatasetDict ``output`` (``MakeCot.sft_dataset``, or its name: a method's ``dataset``; splits
    train and eval), read through ``ctx.path``; the train split cut to ``train.rows`` rows when that is set
    (:func:`select_rows`)."""
    out = MakeCot.output(output) if isinstance(output, str) else output
    hint = f"rerun `python -m pipeline stage=make_cot run={ctx.cfg.run} force=true`"
    # The configs' folders lie in the dataset's root, make_cot's folder, beside the card that declares them.
    dd = load_datasets(ctx.path(out).parent, DATASETS[out.name], hint)
    rows = ctx.cfg.train.rows
    if rows is not None and hashes_rows(ctx.stage, ctx.config):
        dd["train"] = select_rows(dd["train"], rows, ctx.cfg.train.seed, DATASETS[out.name])
        log.info(
            "train.rows=%d: training on %d seeded rows of the %s train split",
            rows,
            len(dd["train"]),
            DATASETS[out.name],
        )
    return dd


def hashes_rows(stage, cfg) -> bool:
    """Whether ``stage``'s config hash holds ``train.rows`` (the training stages'): only such a stage may train on
    a subset, or two runs with other rows would share its manifest and cached results."""
    keys = stage.config_keys
    if keys is not None and "train" not in keys:
        return False
    return not any(key in ("train", "train.rows") for key in stage.config_ignored(cfg))


def row_order(n: int, seed: int) -> list[int]:
    """One seeded permutation of ``range(n)``: ``train.rows=N`` takes its first N (so subsets nest)."""
    import numpy as np

    return np.random.default_rng(seed).permutation(n).tolist()


def select_rows(ds, rows: int | None, seed: int, name: str = "sft"):
    """``rows`` rows of the split ``ds`` (None: all of it), the first ``rows`` of :func:`row_order`.

    The chosen rows keep the split's own order (the trainer shuffles anyway), so ``rows`` equal to the split's
    size is the whole split, as it is. More rows than the split has is an error rather than every row: a
    learning curve whose largest N silently trained on fewer rows would plot a point that is not there.
    """
    if rows is None:
        return ds
    if isinstance(rows, bool) or not isinstance(rows, int) or rows < 1:
        raise ConfigError([f"train.rows={rows!r}: expected null (every row) or a whole number >= 1"])
    if rows > len(ds):
        raise ConfigError(
            [
                (
                    f"train.rows={rows}: the {name} train split has only {len(ds)} rows; set "
                    f"train.rows to at most {len(ds)}, or null for every row"
                )
            ]
        )
    return ds.select(sorted(row_order(len(ds), seed)[:rows]))


def unchanged(ds):
    """Preference rows go to TRL as make_cot wrote them."""
    return ds


def to_prompt_completion(ds):
    """messages -> prompt (all turns but the last) and completion (the assistant's answer)."""

    def split(row):
        msgs = row["messages"]
        if not msgs or msgs[-1]["role"] != "assistant":
            raise InputFileError(f"sft row {row.get('problem_id')}: the last message must be the assistant's answer")
        return {"prompt": msgs[:-1], "completion": msgs[-1:]}

    return ds.map(split, remove_columns=["messages"])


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
class TooLong:
    """A row dropped for its length: which one, and how long its longest sequence is."""

    problem_id: str | None
    family: str | None
    split: str
    tokens: int


@dataclass
class Filtered:
    dataset: object
    kept: int
    longest: int  # tokens of the longest sequence seen (kept or not)
    tokens: int  # tokens of the kept rows (every sequence of a row): what one epoch trains on
    too_long: list[TooLong] = field(default_factory=list)
    rows_per_bin: dict[str, int] = field(default_factory=dict)  # every row measured, by length_bin
    dropped_per_bin: dict[str, int] = field(default_factory=dict)  # rows over max_length, by length_bin (0s kept)

    @property
    def dropped(self) -> int:
        return len(self.too_long)


NO_BIN = "(no bin)"  # a row without a length_bin (a dataset written before rows carried one)


def _bin(row: dict) -> str:
    b = row.get("length_bin")
    return str(b) if b not in (None, "") else NO_BIN


def fit_length(ds, length: Callable[[dict], list[int]], max_length: int, split: str) -> Filtered:
    """Drop rows with a sequence over ``max_length`` (logged with their ids and counts per bin), keep the rest."""
    rows = list(ds)
    sequences = [length(row) for row in rows]
    lengths = [max(seq) for seq in sequences]
    keep = [i for i, n in enumerate(lengths) if n <= max_length]
    too_long = [
        TooLong(rows[i].get("problem_id"), rows[i].get("family"), split, n)
        for i, n in enumerate(lengths)
        if n > max_length
    ]
    bins = [_bin(r) for r in rows]
    per_bin = {b: bins.count(b) for b in sorted(set(bins), key=bin_order)}
    dropped_bins = {b: sum(1 for i, n in enumerate(lengths) if n > max_length and bins[i] == b) for b in per_bin}
    if too_long:
        ids = [str(t.problem_id) for t in too_long]
        shown = ", ".join(ids[:5]) + (" ..." if len(ids) > 5 else "")
        by_bin = ", ".join(f"{b}: {dropped_bins[b]} of {per_bin[b]}" for b in per_bin if dropped_bins[b])
        log.warning(
            "%s split: %d of %d rows are longer than train.max_length=%d tokens (longest %d) and are "
            "dropped, not truncated; dropped per plan-length bin: %s; rows: %s. Raise train.max_length "
            "(within the model's context) to keep them",
            split,
            len(too_long),
            len(lengths),
            max_length,
            max(lengths),
            by_bin,
            shown,
        )
    tokens = sum(sum(sequences[i]) for i in keep)
    dataset = ds.select(keep) if too_long else ds
    return Filtered(dataset, len(keep), max(lengths, default=0), tokens, too_long, per_bin, dropped_bins)


def require_rows(train: Filtered, max_length: int, name: str) -> None:
    if train.kept == 0:
        if train.dropped:
            raise StageFailed(
                f"every {name} train row is longer than train.max_length={max_length} tokens "
                f"(longest {train.longest}): raise train.max_length"
            )
        raise StageFailed(f"the {name} train split is empty: make_cot produced no training rows")
