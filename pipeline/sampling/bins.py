"""Plan-length bins and quotas.

Bins are half-open intervals [edge_i, edge_i+1) from ``sample.bins`` (default
0, 10, 20, 30, inf: "0-10", "10-20", "20-30", "30+"); with ``closed`` the last
one also holds its upper edge ([10, 20] keeps a plan of 20 steps; its label
stays "10-20"). Quotas split a number of problems by ratio with
largest-remainder rounding, so they always sum to it: training by
``train_ratio`` (the paper's 6:2:1:1), evaluation by ``eval_ratio`` weights
(uniform unless a family gives its own).
"""

from __future__ import annotations

import itertools
import math
import re
from fractions import Fraction


def bin_labels(edges: list[float]) -> list[str]:
    labels = []
    for lo, hi in itertools.pairwise(edges):
        labels.append(f"{int(lo)}+" if math.isinf(hi) else f"{int(lo)}-{int(hi)}")
    return labels


def bin_of(length: int, edges: list[float], closed: bool = False) -> int | None:
    """The bin holding ``length``, or None; ``closed``: the last bin includes its upper edge."""
    for i, (lo, hi) in enumerate(itertools.pairwise(edges)):
        if lo <= length < hi:
            return i
    if closed and len(edges) >= 2 and length == edges[-1]:
        return len(edges) - 2
    return None


def bin_order(label: str) -> tuple[float, str]:
    """Bins in plan-length order ("0-5" < "5-10" < "30+"), then by name: a sort key for bin labels."""
    m = re.match(r"(\d+)", label)
    return (float(m.group(1)) if m else float("inf"), label)


def split_by_ratio(n: int, ratio: list[float]) -> list[int]:
    total = sum(ratio)
    if n <= 0 or total <= 0:
        return [0] * len(ratio)
    # Exact fractions: float remainders such as 32.4 - 32 and 5.4 - 5 differ in the last bit.
    exact = [Fraction(n) * Fraction(r) / Fraction(total) for r in ratio]
    counts = [math.floor(x) for x in exact]
    # Largest remainder first; ties go to the larger ratio, then to the lower bin.
    order = sorted(range(len(ratio)), key=lambda i: (exact[i] - counts[i], ratio[i], -i), reverse=True)
    for i in order[: n - sum(counts)]:
        counts[i] += 1
    return counts


def split_counts(n: int, eval_ratio: float, unseen: bool) -> tuple[int, int]:
    """(train, eval) problems of a family of ``n``: an unseen family's all evaluate."""
    if unseen:
        return 0, n
    n_eval = round(n * eval_ratio)
    return n - n_eval, n_eval


def family_quotas(
    n_train: int, n_eval: int, train_ratio: list[float], eval_weights: list[float] | None = None
) -> dict[str, list[int]]:
    """Problems wanted per split and bin for one family (evaluation uniform unless ``eval_weights``)."""
    weights = list(eval_weights) if eval_weights is not None else [1] * len(train_ratio)
    return {"train": split_by_ratio(n_train, train_ratio), "eval": split_by_ratio(n_eval, weights)}
