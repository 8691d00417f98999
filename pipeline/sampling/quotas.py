"""One family's bins, quotas and size steering: what the sampler still needs, and which size to draw next.

Sizes are steered towards the bins that are short: each size keeps counts of
the bins its draws landed in, and the next size is drawn in proportion to how
likely it is to fill what is missing. Nothing here depends on the task kind:
a kind's sampler records each draw's size and reference length, and places
the problems it keeps.
"""

from __future__ import annotations

import random
from collections import Counter

from pipeline.sampling.bins import bin_labels, bin_of, family_quotas


class FamilyPlan:
    """Bins, quotas and size steering for one family."""

    def __init__(self, edges: list[float], quotas: dict[str, list[int]], sizes: range, max_length: int | None):
        self.edges = edges
        self.labels = bin_labels(edges)
        self.quotas = quotas
        self.max_length = max_length
        self.filled = {split: [0] * len(self.labels) for split in quotas}
        self.sizes = list(sizes)
        self.hits = {size: [0] * len(self.labels) for size in self.sizes}
        self.tries: Counter = Counter()

    @classmethod
    def for_family(cls, family, sample) -> FamilyPlan:
        """The plan of ``family`` under the ``sample`` config; family.yaml's ``length`` overrides bins and ratio."""
        length = family.length or {}
        edges = [float(v) for v in length.get("bins", sample.bins)]
        ratio = list(length.get("train_ratio", sample.train_ratio))
        quotas = family_quotas(sample.n, len(edges) - 1, ratio, sample.eval_ratio, family.unseen)
        lo, hi = family.size_range((sample.generic.goal_atoms.min, sample.generic.goal_atoms.max))
        return cls(edges, quotas, range(lo, hi + 1), length.get("max"))

    def deficit(self) -> list[int]:
        return [sum(self.quotas[sp][b] - self.filled[sp][b] for sp in self.quotas) for b in range(len(self.labels))]

    def done(self) -> bool:
        return not any(self.deficit())

    def choose_size(self, rng: random.Random) -> int:
        need = self.deficit()
        weights = []
        for size in self.sizes:
            t = self.tries[size]
            # Laplace-smoothed chance that this size lands in each bin, weighted by what is missing.
            p = [(self.hits[size][b] + 1 / len(need)) / (t + 1) for b in range(len(need))]
            weights.append(sum(n * q for n, q in zip(need, p)) ** 2 + 1e-9)
        return rng.choices(self.sizes, weights)[0]

    def record(self, size: int, length: int | None) -> None:
        """A draw of this size landed at this reference length (None: it has no label)."""
        self.tries[size] += 1
        b = None if length is None else bin_of(length, self.edges)
        if b is not None and size in self.hits:
            self.hits[size][b] += 1

    def bin(self, length: int) -> int | None:
        return bin_of(length, self.edges)

    def place(self, b: int) -> str | None:
        """The split a problem of bin b goes to, or None when the bin is full in every split."""
        best, best_gap = None, 0.0
        for split in ("eval", "train"):
            want = self.quotas[split][b]
            gap = (want - self.filled[split][b]) / want if want else 0.0
            if gap > best_gap:
                best, best_gap = split, gap
        return best

    def fill(self, split: str, b: int) -> None:
        self.filled[split][b] += 1

    def unfilled(self) -> dict[str, dict[str, int]]:
        """Per split, the bins still short of their quota and by how many."""
        out = {}
        for split, quota in self.quotas.items():
            short = {self.labels[b]: q - self.filled[split][b] for b, q in enumerate(quota) if self.filled[split][b] < q}
            if short:
                out[split] = short
        return out

    def by_label(self, counts: dict[str, list[int]]) -> dict[str, dict[str, int]]:
        return {split: dict(zip(self.labels, c)) for split, c in counts.items()}
