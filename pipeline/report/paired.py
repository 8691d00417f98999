"""A row against a control on the same episodes: the paired sign test as a report table (the grid and scene kinds).

``wins``: {row label: {problem id: success}} in the table's order; ``control``: the label of the control row (its
own line is left out). Each other row gets the episodes both played, the paired difference of success rates,
the episodes only it succeeds on (wins) and only the control does (losses), and the two-sided exact sign test of
wins against losses (:func:`pipeline.report.stats.sign_test`).
"""

from __future__ import annotations

from pipeline.report.document import MISSING, Row, Table, fmt
from pipeline.report.stats import sign_test


def p_cell(p: float | None) -> str:
    return MISSING if p is None else ("< 0.001" if p < 0.001 else fmt(p, 3))


def paired_table(wins: dict[str, dict[str, bool]], control: str, digits: int, what: str = "") -> Table:
    """The table (``what``: a few words on the control, for the note)."""
    floor = wins[control]
    rows = []
    for m, mine in wins.items():
        if m == control:
            continue
        t = sign_test(mine, floor)
        shared = t.wins + t.losses + t.ties
        diff = (t.wins - t.losses) / shared if shared else None  # the paired difference of success rates
        rows.append(Row([m, str(shared), fmt(diff, digits), str(t.wins), str(t.losses), p_cell(t.p)]))
    note = (
        f"Paired on the same episodes against the {control} row{f' ({what})' if what else ''}: the difference of "
        "success rates, the episodes only this row succeeds on (wins) and only the control does (losses), and the "
        "two-sided exact sign test of wins against losses (ties carry no information)."
    )
    header = ["model", "episodes", f"success − {control}", "wins", "losses", "sign test p"]
    return Table(header, rows, note=note)
