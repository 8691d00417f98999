"""The train / held-out split of each seen family, and how apart the two are, from sample_problems' summary.

A model that plans its held-out problems well has learned something only if it
never saw them: the table says how many held-out problems there are, how many
of their (init, goal) pairs are also in the train split (dedupe keeps that 0)
and how many are a renaming of a train problem (``sample.holdout=renaming``
keeps that 0 too; with ``exact`` it is counted, not hidden).
"""

from __future__ import annotations

from pipeline.report.document import Block, Row, Table, Text, fmt

HEADER = [
    "family",
    "train problems",
    "held-out problems",
    "held-out (init, goal) pairs in train",
    "held-out renaming classes",
    "of them with a renaming in train",
    "rule",
]


def blocks(sampling: dict[str, dict]) -> list[Block]:
    """The split table, or nothing when no family's summary has the counts (a run sampled before they existed)."""
    rows, clean = [], True
    for family, summary in sampling.items():
        h = (summary or {}).get("holdout")
        if not h or summary.get("family_split") == "unseen":
            continue
        rule = "no renaming of a train problem" if h["rule"] == "renaming" else "no train problem"
        rows.append(
            Row(
                [
                    family,
                    fmt(h["train"], 0),
                    fmt(h["eval"], 0),
                    fmt(h["eval_in_train"], 0),
                    fmt(h["eval_classes"], 0),
                    fmt(h["eval_classes_in_train"], 0),
                    rule,
                ]
            )
        )
        clean = clean and h["eval_in_train"] == 0
    if not rows:
        return []
    said = (
        "No held-out (init, goal) pair was trained on."
        if clean
        else "WARNING: some held-out problems are also in the train split (see the table)."
    )
    note = (
        "Counted on the kept problems' fingerprints (pipeline.sampling.canonical: exact, and up to renaming "
        "objects); unseen families have no train split."
    )
    return [Text(said), Table(HEADER, rows, note=note)]
