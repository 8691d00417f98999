"""The train / held-out split of each seen family, and how apart the two are, from sample_problems' summary.

A model that plans its held-out problems well has learned something only if it
never saw them: the table says how many held-out problems there are, how many
of their (init, goal) pairs are also in the train split (dedupe keeps that 0)
and how many are a renaming of a train problem (``sample.holdout=renaming``
keeps that 0 too; with ``exact`` it is counted, not hidden). With
``sample.benchmark_holdout`` the last count is of kept problems (train or held out)
that are a renaming of one of the run's benchmark problems: the draw rejects them,
so it is 0; without it the benchmark was not checked, and the table says so.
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
    "renamings of a benchmark problem",
]


def blocks(sampling: dict[str, dict]) -> list[Block]:
    """The split table, or nothing when no family's summary has the counts (a run sampled before they existed)."""
    rows, clean, tested = [], True, True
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
                    fmt(h["in_benchmark"], 0) if "in_benchmark" in h else "not checked",
                ]
            )
        )
        clean = clean and h["eval_in_train"] == 0
        tested = tested and h.get("in_benchmark", 1) == 0
    if not rows:
        return []
    said = (
        "No held-out (init, goal) pair was trained on."
        if clean
        else "WARNING: some held-out problems are also in the train split (see the table)."
    )
    said += (
        " No training problem is a renaming of a benchmark problem."
        if tested
        else " The benchmark was not checked against the training problems (sample.benchmark_holdout=false), or"
        " some are renamings of its problems: see the last column."
    )
    note = (
        "Counted on the kept problems' fingerprints (pipeline.sampling.canonical: exact, and up to renaming "
        "objects); unseen families have no train split."
    )
    return [Text(said), Table(HEADER, rows, note=note)]
