"""A row against a control on the same episodes: the paired sign test as a report table (the grid and scene kinds).

``wins``: {row label: {problem id: success}} in the table's order; ``control``: the label of the control row (its
own line is left out). Each other row gets the episodes both played, the paired difference of success rates,
the episodes only it succeeds on (wins) and only the control does (losses), and the two-sided exact sign test of
wins against losses (:func:`pipeline.report.stats.sign_test`). :func:`control_blocks`: one such table per control
row present (the scene kind's controls, the PDDL rows' base, random and planner).
"""

from __future__ import annotations

from pipeline.report.document import MISSING, Block, Heading, Row, Table, fmt
from pipeline.report.stats import SignTest, sign_test


def p_cell(p: float | None) -> str:
    return MISSING if p is None else ("< 0.001" if p < 0.001 else fmt(p, 3))


def tests(wins: dict[str, dict[str, bool]], control: str) -> dict[str, SignTest]:
    """Every other row's sign test against the control, in the rows' order."""
    return {m: sign_test(mine, wins[control]) for m, mine in wins.items() if m != control}


def paired_table(
    wins: dict[str, dict[str, bool]], control: str, digits: int, what: str = "", unit: str = "episodes"
) -> Table:
    """The table (``what``: a few words on the control, for the note; ``unit``: what one paired item is)."""
    rows = []
    for m, t in tests(wins, control).items():
        shared = t.wins + t.losses + t.ties
        diff = (t.wins - t.losses) / shared if shared else None  # the paired difference of success rates
        rows.append(Row([m, str(shared), fmt(diff, digits), str(t.wins), str(t.losses), p_cell(t.p)]))
    note = (
        f"Paired on the same {unit} against the {control} row{f' ({what})' if what else ''}: the difference of "
        f"success rates, the {unit} only this row succeeds on (wins) and only the control does (losses), and the "
        "two-sided exact sign test of wins against losses (ties carry no information)."
    )
    header = ["model", unit, f"success − {control}", "wins", "losses", "sign test p"]
    return Table(header, rows, note=note)


def control_blocks(
    wins: dict[str, dict[str, bool]], controls: dict[str, str], digits: int, unit: str = "episodes"
) -> list[Block]:
    """A heading and a paired table per control row present ({label: a few words on it}), in ``controls``' order;
    nothing with a single row."""
    out: list[Block] = []
    one = unit.rstrip("s")
    for control, what in controls.items():
        if control in wins and len(wins) > 1:
            out += [Heading(f"Against {control}, {one} by {one}", 3), paired_table(wins, control, digits, what, unit)]
    return out


def as_results(wins: dict[str, dict[str, bool]], controls) -> dict:
    """results.json's paired tests: {control: {row: {"wins", "losses", "ties", "p"}}} for the controls present."""
    return {
        c: {m: {"wins": t.wins, "losses": t.losses, "ties": t.ties, "p": t.p} for m, t in tests(wins, c).items()}
        for c in controls
        if c in wins and len(wins) > 1
    }
