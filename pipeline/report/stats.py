"""The report's statistics, one home for every kind's section: Wilson intervals and the paired sign test.

Every success rate a report table shows carries its 95% Wilson interval (:func:`rate_cell`, ``0.50 [0.30, 0.70]``).

A closed-loop table compares rows on the same episodes, so a row against its control is a paired comparison:
:func:`sign_test` counts the episodes one row wins and the other loses (ties, both succeeding or both failing,
carry no information) and gives scipy's exact two-sided binomial p-value of that split.
"""

from __future__ import annotations

from dataclasses import dataclass

from scipy import stats as sps

from pipeline.report.document import MISSING, fmt

CONFIDENCE = 0.95
CI_LABEL = "[95% Wilson CI]"  # what a rate's bracketed interval is, for headers and notes


def wilson(successes: int, trials: int) -> tuple[float, float] | None:
    """The 95% Wilson score interval of a success rate (scipy's binomtest); None without trials."""
    if trials <= 0:
        return None
    ci = sps.binomtest(successes, trials).proportion_ci(confidence_level=CONFIDENCE, method="wilson")
    return float(ci.low), float(ci.high)


def interval_cell(successes: int, trials: int, digits: int) -> str:
    """A success rate's Wilson interval, ``[0.30, 0.70]``; – without trials."""
    ci = wilson(successes, trials)
    return MISSING if ci is None else f"[{fmt(ci[0], digits)}, {fmt(ci[1], digits)}]"


def rate_cell(successes: int, trials: int, digits: int) -> str:
    """A success rate with its Wilson interval, ``0.50 [0.30, 0.70]``; – without trials."""
    if trials <= 0:
        return MISSING
    return f"{fmt(successes / trials, digits)} {interval_cell(successes, trials, digits)}"


def count_of(rate, n) -> int | None:
    """The successes behind an aggregate's share of ``n`` problems (evaluate's summary keeps the rate, rounded to 4
    decimals, and n: the count is exact below 10,000 problems). None where the rate is not such a share (missing, or
    a mean of family rates, ``report.overall=family_mean``, that no count of n gives)."""
    if not isinstance(n, int) or isinstance(n, bool) or n <= 0:
        return None
    if not isinstance(rate, (int, float)) or isinstance(rate, bool):
        return None
    count = round(rate * n)
    return count if abs(rate * n - count) <= 0.5e-4 * n + 1e-9 and 0 <= count <= n else None


def group_interval(group: dict, digits: int) -> str:
    """A summary group's (``{"n", "success_rate"}``) success interval; – where no count of n gives the rate."""
    count = count_of(group.get("success_rate"), group.get("n"))
    return MISSING if count is None else interval_cell(count, group["n"], digits)


def group_rate(group: dict, digits: int) -> str:
    """A summary group's success rate with its interval; the rate alone where no count of n gives it."""
    count = count_of(group.get("success_rate"), group.get("n"))
    return fmt(group.get("success_rate"), digits) if count is None else rate_cell(count, group["n"], digits)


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
