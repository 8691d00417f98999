"""The overall columns as the report is asked to aggregate them (``report.overall``, ``report.overall_exclude``).

The paper's "Overall" pools problems (every problem counts once) and leaves
BW Classic out: its Overall equals the problem-weighted mean over the 1,400
problems of the seven 200-problem test sets (see pipeline/evaluation/summary.py
for the fit). By default the report pools every family, which is evaluate's
own ``overall`` unchanged; any other reading is recombined from evaluate's
per-family figures by :func:`pipeline.evaluation.summary.combine`, and evaluate's
own overall is kept beside it as ``overall_all``.
"""

from __future__ import annotations

from pipeline.evaluation.summary import POOLED, combine


def describe(how: str, exclude: list[str], families: dict[str, str]) -> dict:
    """The reading, as results.json records it and the report's text states it."""
    left_out = [f for f in exclude if f in families]
    return {
        "how": how,
        "exclude": list(exclude),
        "families": [f for f in families if f not in set(exclude)],
        "left_out": left_out,
        "absent": [f for f in exclude if f not in families],
    }


def is_default(how: str, exclude: list[str]) -> bool:
    return how == POOLED and not exclude


def apply(models: dict[str, dict], how: str, exclude: list[str]) -> None:
    """Replace each model's ``overall`` by the reading asked for (evaluate's stays as ``overall_all``)."""
    if is_default(how, exclude):
        return
    for m in models.values():
        m.setdefault("overall_all", m["overall"])  # twice is once
        m["overall"] = combine(m.get("by_family") or {}, how, exclude)


def sentence(reading: dict) -> str:
    how = (
        "pooled over problems (every problem counts once, as in the paper's Overall)"
        if reading["how"] == POOLED
        else "the mean of the family figures (every family counts once; the paper pools problems instead)"
    )
    text = f"Overall columns: {how}"
    if reading["left_out"]:
        text += (
            f"; left out: {', '.join(reading['left_out'])} (report.overall_exclude; the paper's Overall leaves "
            "out BW Classic: it equals the mean over the 1,400 problems of its seven 200-problem test sets)"
        )
    else:
        text += "; every family counts (report.overall_exclude=[])"
    if reading["absent"]:
        text += f"; report.overall_exclude names families this run did not evaluate: {', '.join(reading['absent'])}"
    return text + "."
