"""The PDDL rows paired on the same problems: every row against the base, sft, random and planner rows present.

Success rates of two rows evaluated on the same problems are compared problem by problem (the paired sign test of
:mod:`pipeline.report.paired`, as the grid and scene sections compare their episodes). The per-problem successes
are evaluate's answers reduced as its summary reduces them (:func:`pipeline.evaluation.summary.solved`), of the
answers no task kind's own section reads (the grid and scene sections pair their episodes themselves).
"""

from __future__ import annotations

from pipeline.evaluation.rows import BASE_ROW
from pipeline.report import paired
from pipeline.report.document import Block, Heading, Text
from pipeline.report.inputs import ReportInputs

HEADING = "Paired on the same problems"
CONTROLS = {  # a row kind (evaluate's summary) -> a few words on it; the base row is met by its label
    "random": "a uniformly drawn legal action, the floor",
    "planner": "the symbolic planner, the upper reference",
}


SFT_ROW = "sft"  # the row grpo and the preference methods go on from (docs/training.md), where both are evaluated


def controls(models: dict[str, dict]) -> dict[str, str]:
    """The control rows of this evaluation, {label: what it is}: the base row, the sft row (what a second training
    method adds to it: grpo against sft), then the random and planner rows."""
    out = {BASE_ROW: "the model before training"} if BASE_ROW in models else {}
    if SFT_ROW in models and len(models) > 1:
        out[SFT_ROW] = "the model after sft, which grpo and the preference methods go on from"
    for kind, what in CONTROLS.items():
        out.update({name: what for name, m in models.items() if m.get("kind") == kind})
    return out


def wins(inputs: ReportInputs) -> dict[str, dict[str, bool]]:
    """The summary's rows, in its order, that answered problems (the per-problem successes of their answers)."""
    return {name: inputs.solved[name] for name in inputs.models if inputs.solved.get(name)}


def blocks(inputs: ReportInputs, digits: int) -> list[Block]:
    """A heading and one paired table per control present; nothing without a control or a second row."""
    found = paired.control_blocks(wins(inputs), controls(inputs.models), digits, unit="problems")
    if not found:
        return []
    said = (
        "Rows evaluated on the same problems, compared problem by problem with each control row (a sign test on "
        "the problems where exactly one of the two succeeds: an exact paired test, unlike two overlapping "
        "intervals)."
    )
    return [Heading(HEADING), Text(said), *found]


def results(inputs: ReportInputs) -> dict:
    """results.json's "paired": {control: {row: {"wins", "losses", "ties", "p"}}}; {} without a control."""
    return paired.as_results(wins(inputs), controls(inputs.models))
