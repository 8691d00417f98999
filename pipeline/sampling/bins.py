"""Plan-length bins and quotas.

Bins are half-open intervals [edge_i, edge_i+1) from ``sample.bins`` (default
0, 10, 20, 30, inf: "0-10", "10-20", "20-30", "30+"). Quotas split ``n``
problems of a family by ratio with largest-remainder rounding, so they always
sum to ``n``: training by ``sample.train_ratio`` (the paper's 6:2:1:1),
evaluation uniformly.
"""

from __future__ import annotations

import itertools
import math
from fractions import Fraction


def bin_labels(edges: list[float]) -> list[str]:
    labels = []
    for lo, hi in itertools.pairwise(edges):
        labels.append(f"{int(lo)}+" if math.isinf(hi) else f"{int(lo)}-{int(hi)}")
    return labels


def bin_of(length: int, edges: list[float]) -> int | None:
    for i, (lo, hi) in enumerate(itertools.pairwise(edges)):
        if lo <= length < hi:
            return i
    return None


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


def family_quotas(n: int, n_bins: int, train_ratio: list[float], eval_ratio: float, unseen: bool) -> dict[str, list[int]]:
    """Problems wanted per split and bin for one family."""
    if unseen:
        return {"train": [0] * n_bins, "eval": split_by_ratio(n, [1] * n_bins)}
    n_eval = round(n * eval_ratio)
    return {
        "train": split_by_ratio(n - n_eval, train_ratio),
        "eval": split_by_ratio(n_eval, [1] * n_bins),
    }
