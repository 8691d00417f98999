"""The dataset card: its Hub YAML header, counts per family, bin and style, token-length statistics and sample records.

Token lengths use the target model's tokenizer when one is given
(``cot.tokenizer`` or ``model.path``); otherwise a stated fallback: regex
word and punctuation pieces, a rough stand-in for subword tokens.

Given ``max_length`` (``train.max_length``), the card also counts per plan-length
bin the SFT rows longer than that: the rows a training stage with that limit
would drop (it drops, never truncates), so a tilt of the bin mix is seen before training.
"""

from __future__ import annotations

import re
import statistics
from collections import Counter
from collections.abc import Iterable

_PIECES = re.compile(r"\w+|[^\w\s]")
FALLBACK = "fallback: regex word/punctuation pieces (no tokenizer given)"


def token_counter(path: str | None, trust_remote_code: bool = False):
    """(name, function from a chat to its token count); a folder's own code runs only with ``trust_remote_code``."""
    if path:
        from transformers import AutoTokenizer

        from pipeline.models import remote_code

        tok = remote_code.load(AutoTokenizer.from_pretrained, path, trust_remote_code, f"the card's tokenizer {path}")

        def count(messages: list[dict]) -> int:
            if tok.chat_template:
                # return_dict: transformers 5 returns a BatchEncoding, whose len() is its number of keys
                return len(tok.apply_chat_template(messages, tokenize=True, return_dict=True)["input_ids"])
            return len(tok("\n".join(m["content"] for m in messages))["input_ids"])

        return str(path), count
    return FALLBACK, lambda messages: sum(len(_PIECES.findall(m["content"])) for m in messages)


def _describe(values: list[int]) -> dict:
    if not values:
        return {"n": 0}
    ordered = sorted(values)
    return {
        "n": len(values),
        "mean": round(statistics.fmean(values), 1),
        "median": statistics.median(values),
        "p95": ordered[min(len(ordered) - 1, int(0.95 * len(ordered)))],
        "max": ordered[-1],
    }


def over_max_length(bins: list[str], lengths: list[int], max_length: int) -> dict:
    """Per plan-length bin: SFT rows (train and eval; ``bins``: each row's bin) and those longer than
    ``max_length`` tokens (``lengths``: each row's)."""
    from pipeline.sampling.bins import bin_order

    order = sorted(set(bins), key=bin_order)
    rows = Counter(bins)
    over = Counter(b for b, n in zip(bins, lengths, strict=True) if n > max_length)
    return {
        "max_length": int(max_length),
        "rows": {b: rows[b] for b in order},
        "over": {b: over[b] for b in order},
        "total_over": sum(over.values()),
    }


def stats(
    sft: Iterable[dict],
    preference: Iterable[dict],
    tokenizer: str | None,
    max_length: int | None = None,
    trust_remote_code: bool = False,
) -> dict:
    """The card's numbers, in one pass over each of the rows (any iterable: make_cot hands them over one by one,
    never all as JSON at once); ``max_length`` (train.max_length) adds the rows over it per bin."""
    name, count = token_counter(tokenizer, trust_remote_code)
    lengths: list[int] = []
    bins: list[str] = []  # each row's bin as text, for over_max_length
    tally = {k: Counter() for k in ("split", "family", "length_bin", "style", "plan_kind")}
    for r in sft:
        lengths.append(count(r["messages"]))
        bins.append(str(r["length_bin"]))
        for k, c in tally.items():
            c[r[k]] += 1
    pairs, rejected = Counter(), Counter()
    for r in preference:
        pairs[r["split"]] += 1
        rejected[r["rejected_kind"]] += 1
    extra = {"over_max_length": over_max_length(bins, lengths, max_length)} if max_length is not None else {}
    return {
        "counts": {"sft": dict(tally["split"]), "preference": dict(pairs)},
        "by_family": dict(tally["family"]),
        "by_bin": dict(tally["length_bin"]),
        "by_style": dict(tally["style"]),
        "by_plan_kind": dict(tally["plan_kind"]),
        "rejected_kinds": dict(rejected),
        "tokens": {"tokenizer": name, **_describe(lengths)},
        **extra,
    }


def _over_section(over: dict, tokenizer: str) -> list[str]:
    rows = "".join(f"| {b} | {n} | {over['over'][b]} |\n" for b, n in over["rows"].items())
    note = " (an estimate: no tokenizer was given)" if tokenizer == FALLBACK else ""
    verdict = (
        f"**{over['total_over']} rows would be dropped** by a training with train.max_length="
        f"{over['max_length']}: raise it (within the model's context) to keep them."
        if over["total_over"]
        else "No row is longer than that."
    )
    return [
        f"## Rows over train.max_length={over['max_length']} tokens, per bin{note}\n",
        f"{verdict}\n",
        f"| plan-length bin | records | over train.max_length |\n| --- | --- | --- |\n{rows}",
    ]


def _table(title: str, counts: dict) -> str:
    rows = "".join(f"| {k} | {v} |\n" for k, v in sorted(counts.items()))
    return f"| {title} | records |\n| --- | --- |\n{rows}"


def header(data, run: str, rows: str | None = None) -> str:
    """The card's YAML header: the datasets writer's ``configs`` and ``dataset_info``
    (:func:`pipeline.cot.datasets.save_datasets`), what the Hub shows of a dataset, and ``rows``: the digest of
    the rows the files were written from (:func:`pipeline.cot.datasets.rows_digest`), so an unchanged rerun
    keeps them."""
    from huggingface_hub import DatasetCard

    if rows is not None:
        data.plan2evolve_rows = rows
    data.pretty_name = f"plan2evolve make_cot ({run})"
    data.task_categories = ["text-generation"]
    data.tags = ["planning", "chain-of-thought", "plan2evolve"]
    # DatasetCard parses the header back: a header it cannot read fails here, not on the Hub.
    return str(DatasetCard(f"---\n{data.to_yaml()}\n---\n"))


def card_text(run: str, st: dict, sft: list[dict], preference: list[dict], samples: int, head: str = "") -> str:
    """The card; ``head``: its YAML header (:func:`header`); ``sft``, ``preference``: at least the first
    ``samples`` rows of each, shown as samples."""
    tok = st["tokens"]
    parts = [
        *([head] if head else []),
        f"# make_cot datasets (run `{run}`)\n",
        (
            "Chain-of-thought records for supervised fine-tuning (config `sft`, TRL `messages` shape) and "
            "preference pairs (config `preference`, TRL `prompt`/`chosen`/`rejected` shape), one Parquet file a "
            "split. Every record's final plan was replayed by the pipeline's validator; the train/eval split is "
            'sample_problems\'. Load with `datasets.load_dataset(<this folder>, "sft")` (a config or split '
            "without rows is not declared: `datasets` cannot load one).\n"
        ),
        "## Counts\n",
        f"SFT: {st['counts']['sft']}; preference pairs: {st['counts']['preference']}.\n",
        _table("family", st["by_family"]),
        _table("plan-length bin", st["by_bin"]),
        _table("style", st["by_style"]),
        _table("plan kind", st["by_plan_kind"]),
        _table("rejected answer", st["rejected_kinds"]),
        "## Token lengths (whole chat)\n",
        f"Tokenizer: {tok['tokenizer']}.\n",
        "| n | mean | median | p95 | max |\n| --- | --- | --- | --- | --- |\n"
        + (
            f"| {tok['n']} | {tok['mean']} | {tok['median']} | {tok['p95']} | {tok['max']} |\n"
            if tok["n"]
            else "| 0 | | | | |\n"
        ),
        *(_over_section(st["over_max_length"], tok["tokenizer"]) if "over_max_length" in st else []),
        "## Sample records\n",
    ]
    for r in sft[:samples]:
        parts.append(f"### SFT: {r['problem_id']} ({r['style']}, {r['plan_kind']} plan)\n")
        for m in r["messages"]:
            parts.append(f"**{m['role']}**\n\n```\n{m['content']}\n```\n")
    for r in preference[:samples]:
        parts.append(f"### Preference: {r['problem_id']} (rejected: {r['rejected_kind']})\n")
        parts.append(f"**rejected**\n\n```\n{r['rejected'][0]['content']}\n```\n")
    return "\n".join(parts)
