"""Training rows dropped over ``train.max_length``, per plan-length bin, said loudly.

A dropped row is a training example the model never saw; long plans are the
ones that go, so the trained mix tilts to short plans without any error. Each
training stage's metrics.json says, per split and bin, how many rows it had
(``rows_per_bin``) and how many it dropped (``dropped_over_max_length``); older
metrics have only the total (``rows.dropped_too_long``), still shown.
"""

from __future__ import annotations

from pipeline.report.document import Block, Row, Table, Text, fmt


def _per_split(value) -> dict[str, dict[str, int]]:
    """{split: {bin: n}}; a flat {bin: n} (no split) reads as the train split."""
    if not isinstance(value, dict):
        return {}
    if all(isinstance(v, dict) for v in value.values()):
        return {str(s): {str(b): int(n) for b, n in bins.items() if isinstance(n, int)} for s, bins in value.items()}
    return {"train": {str(b): int(n) for b, n in value.items() if isinstance(n, int)}}


def dropped(metrics: dict) -> dict[str, dict[str, int]]:
    return _per_split(metrics.get("dropped_over_max_length"))


def total_dropped(metrics: dict) -> int:
    """Every row dropped, from the per-bin counts, else from the older per-split total."""
    per_bin = dropped(metrics)
    if per_bin:
        return sum(n for bins in per_bin.values() for n in bins.values())
    old = (metrics.get("rows") or {}).get("dropped_too_long") if isinstance(metrics.get("rows"), dict) else None
    return sum(n for n in old.values() if isinstance(n, int)) if isinstance(old, dict) else 0


def warning(training: dict[str, dict]) -> Text | None:
    """One loud line for the top of the report when any training stage dropped a row, else None."""
    parts = []
    for stage, m in training.items():
        n = total_dropped(m)
        if not n:
            continue
        bins = {}
        for split_bins in dropped(m).values():
            for b, k in split_bins.items():
                bins[b] = bins.get(b, 0) + k
        where = ", ".join(f"{b}: {k}" for b, k in bins.items() if k)
        parts.append(f"{stage} dropped {n} rows" + (f" (per plan-length bin: {where})" if where else ""))
    if not parts:
        return None
    limit = next((m.get("max_length") for m in training.values() if m.get("max_length") is not None), None)
    over = f"train.max_length={limit}" if limit is not None else "train.max_length"
    return Text(
        f"WARNING: training rows over {over} were dropped: {'; '.join(parts)}. The models never saw them "
        "and the trained length mix is not the dataset's: raise train.max_length (within the model's "
        "context) or see 'Rows dropped over train.max_length' below."
    )


def table(training: dict[str, dict]) -> list[Block]:
    """Rows and drops per stage, split and bin (only stages whose metrics have per-bin counts)."""
    rows = []
    for stage, m in training.items():
        counts, lost = _per_split(m.get("rows_per_bin")), dropped(m)
        for split in dict.fromkeys([*counts, *lost]):
            have, gone = counts.get(split, {}), lost.get(split, {})
            for b in dict.fromkeys([*have, *gone]):
                n, d = have.get(b), gone.get(b, 0)
                share = d / n if n else None
                rows.append(Row([stage, split, b, fmt(n, 0), fmt(d, 0), fmt(share, 2)]))
    if not rows:
        return []
    note = (
        "rows: before the length filter (the starting model's tokenizer); dropped: over train.max_length, "
        "never trained on."
    )
    return [Table(["stage", "split", "plan-length bin", "rows", "dropped", "share dropped"], rows, note=note)]
