"""The report's statistics: Wilson intervals against their closed form, counts recovered from summary rates."""

from __future__ import annotations

import math

from pipeline.report.stats import count_of, group_rate, rate_cell, sign_test, wilson


def _wilson_closed_form(s: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    p = s / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return centre - half, centre + half


def test_wilson_is_the_score_interval():
    for s, n in ((0, 16), (8, 16), (3, 7), (7, 7)):
        lo, hi = wilson(s, n)
        want = _wilson_closed_form(s, n)
        assert math.isclose(lo, max(want[0], 0.0), abs_tol=1e-9) and math.isclose(hi, min(want[1], 1.0), abs_tol=1e-9)
    assert wilson(0, 0) is None and rate_cell(0, 0, 2) == "–"
    assert rate_cell(8, 16, 2) == "0.50 [0.28, 0.72]"


def test_the_count_behind_a_summary_rate_rounded_to_four_decimals():
    for n in (1, 7, 199, 1400, 9999):
        assert all(count_of(round(s / n, 4), n) == s for s in range(0, n + 1, max(1, n // 97)))
    assert count_of(0.4, 0) is None and count_of(None, 10) is None
    assert count_of(0.45, 7) is None  # a mean of family rates (report.overall=family_mean): no count of 7 gives it
    assert group_rate({"n": 7, "success_rate": 0.45}, 2) == "0.45"  # shown without an interval it does not have


def test_the_sign_test_counts_only_the_untied_problems():
    t = sign_test({"a": True, "b": True, "c": False, "d": True}, {"a": False, "b": True, "c": False, "e": True})
    assert (t.wins, t.losses, t.ties, t.p) == (1, 0, 2, 1.0)  # "d" and "e" are not shared
