"""How the answers were read and scored, in words: the <FINAL> reader and what success and progress compare with.

From evaluate's manifest (its ``eval`` config: ``eval.extract``) and its
summary (per row: the readers and references the answers recorded). Results
written before these existed still render, and the text says what they are.
"""

from __future__ import annotations

READERS = {
    "strict": "strict, the paper's extractor (B.2.3): an unterminated <FINAL> is no answer",
    "lenient": "lenient: an unterminated <FINAL> (a generation cut at its token limit) counts up to the end",
}


def _tally(models: dict[str, dict], key: str) -> dict[str, int]:
    out: dict[str, int] = {}
    for m in models.values():
        for value, n in (m.get(key) or {}).items():
            out[value] = out.get(value, 0) + int(n)
    return out


def extractor(eval_config: dict, models: dict[str, dict]) -> str | None:
    """eval.extract as evaluate ran (its manifest), else as the answers recorded it, else None."""
    configured = eval_config.get("extract")
    if configured is not None:
        return str(configured)
    seen = _tally(models, "extract")
    return ", ".join(sorted(seen)) if seen else None


def extractor_sentence(eval_config: dict, models: dict[str, dict]) -> str:
    reader = extractor(eval_config, models)
    if reader is None:
        return (
            "Answer extraction (eval.extract): not recorded; these results predate the setting, when every "
            "answer was read leniently (an unterminated <FINAL> counted up to the end)."
        )
    return f"Answer extraction (eval.extract): {READERS.get(reader, reader)}."


def has_target_scores(models: dict[str, dict]) -> bool:
    """True when the summary has the goal-atom score beside eq. 10's (results scored against the target state)."""
    return any("goal_progress_score" in (m.get("overall_all") or m.get("overall") or {}) for m in models.values())


def scores_sentence(models: dict[str, dict]) -> str:
    if not has_target_scores(models):
        return (
            "Scores: these results predate the target-state scores: success is the PDDL goal test and the "
            "progress score the Jaccard with the goal atoms only (the paper's eqs. 9-10 compare with the full "
            "target state)."
        )
    text = (
        "Scores: success is the paper's eq. 9 (the final state equals the full target state) and the progress "
        "score its eq. 10 (Jaccard of the state after the last valid step with the target state); the goal "
        "progress score is the same Jaccard against the PDDL goal atoms only (not a paper metric)."
    )
    against = _tally(models, "scored_against")
    if against.get("goal"):
        text += (
            f" {against['goal']} of {sum(against.values())} answers had no target state recorded and were "
            "scored against the goal instead."
        )
    return text
