"""One family's bins, quotas and size steering: what the sampler still needs, and which size to draw next.

Sizes are steered towards the bins that are short: each size keeps counts of
the bins its draws landed in, and the next size is drawn in proportion to how
likely it is to fill what is missing. Nothing here depends on the task kind:
a kind's sampler records each draw's size and reference length, and places
the problems it keeps.

A family's ``length`` in family.yaml (see :func:`length_problems`) may shape its
lengths finely: narrow quota ``bins`` with per-bin ``train_ratio`` and
``eval_ratio`` weights (bw_classic: roughly normal over 0-20), ``closed`` so the
last bin keeps its upper edge, and coarse ``labels`` edges that name the
problems' ``length_bin`` (the paper's intervals), whatever the quota bins.
How many problems a family gets: ``sample.counts[family]`` (train and eval)
where given, else ``sample.n`` split by ``sample.eval_ratio``. A run may draw a
family at other sizes and lengths than its folder says: ``sample.families[name]``
gives ``sizes`` and ``length`` in family.yaml's form, replacing the folder's
(:func:`as_sampled`; the learning quickstart draws bw_classic at 3-5 blocks).
"""

from __future__ import annotations

import random
from collections import Counter
from dataclasses import replace
from itertools import pairwise

from pipeline.sampling.bins import bin_labels, bin_of, family_quotas, split_counts

LENGTH_KEYS = ("max", "bins", "closed", "train_ratio", "eval_ratio", "labels")
# what sample.families[name] may replace of a family folder's family.yaml (generator_args: {} draws as if the
# folder gave none, e.g. the quickstart's uniform bw_classic draws)
OVERRIDE_KEYS = ("sizes", "length", "generator_args")


def as_sampled(family, sample):
    """The family as this run samples it: ``sample.families[name]``'s ``sizes``, ``length`` and
    ``generator_args`` replace the folder's.

    Only sampling reads them (the size knob's range, the bins and quotas, the generator's own settings), so the
    family stays the same family everywhere else: its name, domain, generator and split.
    """
    given = (sample.families or {}).get(getattr(family, "name", None))
    if not given:
        return family
    changes = {key: _plain(given[key]) for key in OVERRIDE_KEYS if given.get(key) is not None}
    return replace(family, **changes) if changes else family


def _plain(value):
    from omegaconf import OmegaConf

    return OmegaConf.to_container(value, resolve=True) if OmegaConf.is_config(value) else value


class FamilyPlan:
    """Bins, quotas and size steering for one family."""

    def __init__(
        self,
        edges: list[float],
        quotas: dict[str, list[int]],
        sizes: range,
        max_length: int | None,
        closed: bool = False,
        label_edges: list[float] | None = None,
    ):
        self.edges = edges
        self.closed = closed
        self.labels = bin_labels(edges)
        # Problems are named by these coarser edges' bins where given (the quota bins may be narrow).
        self.label_edges = label_edges
        self.quotas = quotas
        self.max_length = max_length
        self.filled = {split: [0] * len(self.labels) for split in quotas}
        self.sizes = list(sizes)
        self.hits = {size: [0] * len(self.labels) for size in self.sizes}
        self.tries: Counter = Counter()

    @classmethod
    def for_family(cls, family, sample, counts: tuple[int, int] | None = None) -> FamilyPlan:
        """The plan of ``family`` under the ``sample`` config; family.yaml's ``length`` overrides bins and ratios.

        ``counts``: (train, eval) problems; default :func:`family_counts`.
        """
        family = as_sampled(family, sample)
        length = family.length or {}
        edges = [float(v) for v in length.get("bins", sample.bins)]
        ratio = list(length.get("train_ratio", sample.train_ratio))
        n_train, n_eval = counts if counts is not None else family_counts(family, sample)
        eval_weights = length.get("eval_ratio")
        if eval_weights is None and sample.eval_lengths == "train":
            eval_weights = ratio  # a random holdout has the training data's shape
        quotas = family_quotas(n_train, n_eval, ratio, eval_weights)
        lo, hi = family.size_range((sample.generic.goal_atoms.min, sample.generic.goal_atoms.max))
        labels = length.get("labels")
        return cls(
            edges,
            quotas,
            range(lo, hi + 1),
            length.get("max"),
            bool(length.get("closed", False)),
            [float(v) for v in labels] if labels is not None else None,
        )

    @property
    def total(self) -> int:
        return sum(sum(q) for q in self.quotas.values())

    def label(self, length: int) -> str:
        """The ``length_bin`` of a problem of this length (it lies in a quota bin)."""
        if self.label_edges is None:
            return self.labels[self.bin(length)]
        return bin_labels(self.label_edges)[bin_of(length, self.label_edges, self.closed)]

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
            weights.append(sum(n * q for n, q in zip(need, p, strict=False)) ** 2 + 1e-9)
        return rng.choices(self.sizes, weights)[0]

    def record(self, size: int, length: int | None) -> None:
        """A draw of this size landed at this reference length (None: it has no label)."""
        self.tries[size] += 1
        b = None if length is None else self.bin(length)
        if b is not None and size in self.hits:
            self.hits[size][b] += 1

    def bin(self, length: int) -> int | None:
        return bin_of(length, self.edges, self.closed)

    def place(self, b: int) -> str | None:
        """The split a problem of bin b goes to, or None when the bin is full in every split."""
        best, best_gap = None, 0.0
        for split in ("eval", "train"):
            if split not in self.quotas:
                continue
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
            short = {
                self.labels[b]: q - self.filled[split][b] for b, q in enumerate(quota) if self.filled[split][b] < q
            }
            if short:
                out[split] = short
        return out

    def by_label(self, counts: dict[str, list[int]]) -> dict[str, dict[str, int]]:
        return {split: dict(zip(self.labels, c, strict=False)) for split, c in counts.items()}


def family_counts(family, sample) -> tuple[int, int]:
    """(train, eval) problems of ``family``: ``sample.counts[name]`` where given, else ``sample.n`` by eval_ratio."""
    given = (sample.counts or {}).get(getattr(family, "name", None))
    if given is not None:
        return given.train, given.eval
    return split_counts(sample.n, sample.eval_ratio, family.unseen)


def _numbers(value) -> bool:
    return isinstance(value, list) and all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)


def length_problems(family, sample) -> list[str]:
    """What is wrong with a family's ``length`` (family.yaml, or ``sample.families``) and its ``sample.counts``
    entry, as messages."""
    given = (sample.families or {}).get(family.name) or {}
    out = _override_problems(family.name, given)
    if out:
        return out
    where = (
        f"sample.families.{family.name}.length"
        if given.get("length") is not None
        else f"{family.path / 'family.yaml'}: length"
    )
    family = as_sampled(family, sample)
    length = family.length or {}
    if not isinstance(length, dict):
        return [f"{where}: expected a mapping of {', '.join(LENGTH_KEYS)}"]
    edges = length.get("bins", list(sample.bins))
    out = _length_key_problems(where, length, len(edges) - 1, sample)
    labels = length.get("labels")
    if not out and labels is not None:
        out += _label_problems(where, labels, edges, bool(length.get("closed", False)))
    given = (sample.counts or {}).get(family.name)
    if given is not None and family.unseen and int(given.train):
        out.append(f"sample.counts.{family.name}.train={given.train}: an unseen family has no training problems")
    return out


def _override_problems(name: str, given) -> list[str]:
    """Unknown keys and a malformed ``sizes`` in ``sample.families.<name>``."""
    out = [
        f"sample.families.{name}.{k}: unknown key; known: {', '.join(OVERRIDE_KEYS)}"
        for k in given
        if k not in OVERRIDE_KEYS
    ]
    args = given.get("generator_args")
    if args is not None and not isinstance(_plain(args), dict):
        out.append(
            f"sample.families.{name}.generator_args={_plain(args)!r}: expected a mapping of the generator's settings"
        )
    sizes = given.get("sizes")
    if sizes is not None and not _size_range(sizes):
        out.append(f"sample.families.{name}.sizes={_plain(sizes)!r}: expected {{min: N, max: M}} with 1 <= N <= M")
    return out


def _length_key_problems(where: str, length: dict, n_bins: int, sample) -> list[str]:
    """Each key of a ``length`` mapping on its own: unknown keys, edges, weights per bin, ``closed``."""
    out = [f"{where}.{k}: unknown key; known: {', '.join(LENGTH_KEYS)}" for k in length if k not in LENGTH_KEYS]
    for key in ("bins", "labels"):
        v = length.get(key)
        if v is not None and not (_numbers(v) and len(v) >= 2 and all(b > a for a, b in pairwise(v))):
            out.append(f"{where}.{key}={v!r}: expected increasing edges such as [0, 10, 20]")
    for key in ("train_ratio", "eval_ratio"):
        v = length.get(key)
        if v is None:
            continue
        if not (_numbers(v) and all(x >= 0 for x in v) and sum(v) > 0):
            out.append(f"{where}.{key}={v!r}: expected weights >= 0, one per bin, not all 0")
        elif len(v) != n_bins:
            out.append(f"{where}.{key} has {len(v)} weights for {n_bins} bins")
    if "train_ratio" not in length and "bins" in length and len(sample.train_ratio) != n_bins:
        out.append(
            f"{where}.bins has {n_bins} bins: give train_ratio for them (sample.train_ratio has "
            f"{len(sample.train_ratio)})"
        )
    top = length.get("max")
    if top is not None and not (isinstance(top, int) and not isinstance(top, bool) and top >= 0):
        # -1 (say, for "no limit") would drop every draw as too long, each one after a planner call
        out.append(f"{where}.max={top!r}: expected a whole number >= 0 (the longest optimal plan kept) or null")
    if "closed" in length and not isinstance(length["closed"], bool):
        out.append(f"{where}.closed={length['closed']!r}: expected true or false")
    return out


def _label_problems(where: str, labels, edges, closed: bool) -> list[str]:
    """The first quota bin that straddles label bins (checked only once the edges themselves are sound)."""
    n_bins = len(edges) - 1
    for i, (lo, hi) in enumerate(pairwise(edges)):
        if not _inside(lo, hi, labels, closed and i == n_bins - 1):
            return [f"{where}.labels={labels!r}: the quota bin {lo:g}-{hi:g} is not inside one label bin"]
    return []


def _size_range(sizes) -> bool:
    try:
        lo, hi = sizes["min"], sizes["max"]
    except (KeyError, TypeError):
        return False
    ints = all(isinstance(v, int) and not isinstance(v, bool) for v in (lo, hi))
    return ints and 1 <= lo <= hi and set(sizes) <= {"min", "max"}


def _inside(lo: float, hi: float, labels: list[float], holds_top: bool) -> bool:
    """Whether the quota bin [lo, hi) (with ``holds_top``: [lo, hi]) lies inside one bin of the label edges,
    so a problem's label follows from its quota bin."""
    for a, b in pairwise(labels):
        if a <= lo and hi <= b:
            # [lo, hi] holds hi: inside only if hi is not the next label bin's start
            return not (holds_top and hi == b and b != labels[-1])
    return False
