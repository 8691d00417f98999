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


def over_max_length(sft: list[dict], lengths: list[int], max_length: int) -> dict:
    """Per plan-length bin: SFT rows (train and eval) and those longer than ``max_length`` tokens."""
    from pipeline.sampling.bins import bin_order

    bins = sorted({str(r["length_bin"]) for r in sft}, key=bin_order)
    rows = {b: sum(1 for r in sft if str(r["length_bin"]) == b) for b in bins}
    over = {
        b: sum(1 for r, n in zip(sft, lengths, strict=False) if str(r["length_bin"]) == b and n > max_length)
        for b in bins
    }
    return {"max_length": int(max_length), "rows": rows, "over": over, "total_over": sum(over.values())}


def stats(
    sft: list[dict],
    preference: list[dict],
    tokenizer: str | None,
    max_length: int | None = None,
    trust_remote_code: bool = False,
) -> dict:
    """The card's numbers; ``max_length`` (train.max_length) adds the rows over it per bin."""
    name, count = token_counter(tokenizer, trust_remote_code)
    lengths = [count(r["messages"]) for r in sft]
    extra = {"over_max_length": over_max_length(sft, lengths, max_length)} if max_length is not None else {}
    return {
        "counts": {
            "sft": dict(Counter(r["split"] for r in sft)),
            "preference": dict(Counter(r["split"] for r in preference)),
        },
        "by_family": dict(Counter(r["family"] for r in sft)),
        "by_bin": dict(Counter(r["length_bin"] for r in sft)),
        "by_style": dict(Counter(r["style"] for r in sft)),
        "by_plan_kind": dict(Counter(r["plan_kind"] for r in sft)),
        "rejected_kinds": dict(Counter(r["rejected_kind"] for r in preference)),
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


def header(data, run: str) -> str:
    """The card's YAML header: the datasets writer's ``configs`` and ``dataset_info``
    (:func:`pipeline.cot.datasets.save_datasets`) and what the Hub shows of a dataset."""
    from huggingface_hub import DatasetCard

    data.pretty_name = f"plan2evolve make_cot ({run})"
    data.task_categories = ["text-generation"]
    data.tags = ["planning", "chain-of-thought", "plan2evolve"]
    # DatasetCard parses the header back: a header it cannot read fails here, not on the Hub.
    return str(DatasetCard(f"---\n{data.to_yaml()}\n---\n"))


def card_text(run: str, st: dict, sft: list[dict], preference: list[dict], samples: int, data=None) -> str:
    """The card; ``data`` (the datasets writer's ``DatasetCardData``) becomes its YAML header."""
    tok = st["tokens"]
    parts = [
        *([header(data, run)] if data is not None else []),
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
