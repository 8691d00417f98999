"""The report's statistics, one home for every kind's section: Wilson intervals and the paired sign test.

A closed-loop table compares rows on the same episodes, so a row against its control is a paired comparison:
:func:`sign_test` counts the episodes one row wins and the other loses (ties, both succeeding or both failing,
carry no information) and gives scipy's exact two-sided binomial p-value of that split.
"""

from __future__ import annotations

from dataclasses import dataclass

from scipy import stats as sps

CONFIDENCE = 0.95


def wilson(successes: int, trials: int) -> tuple[float, float] | None:
    """The 95% Wilson score interval of a success rate (scipy's binomtest); None without trials."""
    if trials <= 0:
        return None
    ci = sps.binomtest(successes, trials).proportion_ci(confidence_level=CONFIDENCE, method="wilson")
    return float(ci.low), float(ci.high)


@dataclass(frozen=True)
class SignTest:
    wins: int  # episodes the row succeeds on and the control fails
    losses: int  # the reverse
    ties: int
    p: float | None  # two-sided exact binomial p of wins against losses; None when there is no untied episode


def sign_test(row: dict[str, bool], control: dict[str, bool]) -> SignTest:
    """The paired sign test of two rows' successes on the episodes both played (keyed by problem id)."""
    shared = sorted(set(row) & set(control))
    wins = sum(row[k] and not control[k] for k in shared)
    losses = sum(control[k] and not row[k] for k in shared)
    ties = len(shared) - wins - losses
    p = float(sps.binomtest(wins, wins + losses, 0.5).pvalue) if wins + losses else None
    return SignTest(wins, losses, ties, p)
