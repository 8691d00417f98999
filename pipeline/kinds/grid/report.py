"""The grid navigation section: closed-loop episode metrics per model row, aggregated from evaluate's answers.

evaluate's summary has no per-episode grid metrics it could be trusted for (a mean of means hides episode
counts), so this module reads the answers themselves (results.jsonl): one answer is one episode of one row, and
its ``metrics`` carry what the session measured (``goal_condition``, ``spl``, ``steps``, ``failed_moves``,
``failure_reasons``, ``calls``, ...; see the grid task kind). Every number in the section is a mean over those
episodes, computed here and nowhere else. PDDL answers (``metrics`` holds only the answer reader) are ignored,
so a PDDL-only run has no such section.
"""

from __future__ import annotations

import math
import re
from collections import Counter
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

from pipeline.kinds import ReportPart, ReportView
from pipeline.records import EvalAnswer
from pipeline.report import paired
from pipeline.report.document import MISSING, Block, Heading, Image, Row, Table, Text, fmt
from pipeline.report.episodes import Pictures, model_order
from pipeline.report.stats import CI_LABEL, interval_cell, rate_cell, wilson

# What marks a grid episode's metrics: PDDL answers have only metrics["extract"].
GRID_KEYS = ("goal_condition", "spl")
TOP_REASONS = 3  # failure reasons shown per row, the most frequent first
RANDOM_LABELS = ("random",)  # the random-legal-move row: its label, kind or baseline says so
HEADER = [
    "model",
    "episodes",
    "success rate",
    "95% CI",
    "goal-condition success",
    "SPL",
    "mean steps",
    "mean failed moves",
    "top failure reasons",
    "LLM calls / episode",
    "tokens / episode (prompt + completion)",
]
SECTION = "Grid navigation"


def is_grid(answer: EvalAnswer) -> bool:
    metrics = answer.metrics if isinstance(answer.metrics, dict) else {}
    return all(k in metrics for k in GRID_KEYS)


def grid_answers(answers: Iterable[EvalAnswer]) -> list[EvalAnswer]:
    """The answers that are grid episodes, in their order."""
    return [a for a in answers if is_grid(a)]


def is_grid_line(data) -> bool:
    """Whether one line of evaluate's results (plain JSON) is a grid episode: the report stage makes records of
    those lines only (:meth:`pipeline.kinds.TaskKind.report_keep`), so a PDDL-only run costs one JSON parse per
    line, and results written before a field was renamed (which EvalAnswer would refuse) still report as before."""
    metrics = data.get("metrics") if isinstance(data, dict) else None
    return isinstance(metrics, dict) and all(k in metrics for k in GRID_KEYS)


def _number(value) -> float | None:
    """A finite number (bools are not numbers here), else None."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    return float(value) if math.isfinite(value) else None


def _mean(values: Iterable[float | None]) -> float | None:
    kept = [v for v in values if v is not None]
    return sum(kept) / len(kept) if kept else None


@dataclass
class Stats:
    """One row's episodes in one part of the evaluation set."""

    episodes: int
    success_rate: float | None
    goal_condition: float | None
    spl: float | None
    steps: float | None
    failed_moves: float | None
    reasons: Counter = field(default_factory=Counter)  # failure reason -> count, summed over the episodes
    calls: float | None = None
    successes: int = 0
    tokens: float | None = None  # prompt + completion tokens per episode
    unsolvable: int = 0


def _metric(answers: list[EvalAnswer], key: str) -> float | None:
    return _mean(_number(a.metrics.get(key)) for a in answers)


def _summed(answers: list[EvalAnswer], key: str) -> Counter:
    """A per-episode count metric (``failure_reasons``, ``first_wrong``: name -> count) summed over the episodes."""
    out: Counter = Counter()
    for a in answers:
        got = a.metrics.get(key)
        if isinstance(got, dict):
            out.update({str(k): int(v) for k, v in got.items() if _number(v)})
    return out


def aggregate(answers: list[EvalAnswer]) -> Stats:
    """Means over the episodes (a metric an episode lacks is left out of its mean, not counted as zero)."""
    reasons = _summed(answers, "failure_reasons")
    return Stats(
        episodes=len(answers),
        success_rate=_mean(float(bool(a.success)) for a in answers),
        successes=sum(1 for a in answers if a.success),
        goal_condition=_metric(answers, "goal_condition"),
        spl=_metric(answers, "spl"),
        steps=_metric(answers, "steps"),
        failed_moves=_metric(answers, "failed_moves"),
        reasons=reasons,
        calls=_metric(answers, "calls"),
        tokens=_mean(float((a.tokens or 0) + (a.prompt_tokens or 0)) for a in answers),
        unsolvable=sum(1 for a in answers if a.metrics.get("unsolvable") is True),
    )


def _bin_key(label: str) -> tuple[float, str]:
    m = re.match(r"\s*(\d+)", label)
    return (float(m.group(1)) if m else math.inf, label)


def bin_order(answers: list[EvalAnswer], first: Iterable[str] = ()) -> list[str]:
    """The length bins in ``first``'s order (evaluate's), then the others by their lower bound."""
    present = {a.length_bin for a in answers}
    known = [b for b in first if b in present]
    return known + sorted(present - set(known), key=_bin_key)


def is_random_row(answers: list[EvalAnswer]) -> bool:
    a = answers[0]
    return any(str(v).lower() in RANDOM_LABELS for v in (a.model, a.model_kind, a.baseline))


def _reasons(counter: Counter) -> str:
    if not counter:
        return MISSING
    top = sorted(counter.items(), key=lambda kv: (-kv[1], kv[0]))[:TOP_REASONS]
    return ", ".join(f"{reason} ({n})" for reason, n in top)


def stats_row(model: str, s: Stats, digits: int) -> Row:
    return Row(
        [
            model,
            fmt(s.episodes, 0),
            fmt(s.success_rate, digits),
            interval_cell(s.successes, s.episodes, digits),
            fmt(s.goal_condition, digits),
            fmt(s.spl, digits),
            fmt(s.steps, 1),
            fmt(s.failed_moves, 1),
            _reasons(s.reasons),
            fmt(s.calls, 1),
            fmt(s.tokens, 0),
        ]
    )


def _by_model(answers: list[EvalAnswer], order: list[str]) -> dict[str, list[EvalAnswer]]:
    out: dict[str, list[EvalAnswer]] = {m: [] for m in order}
    for a in answers:
        out.setdefault(a.model, []).append(a)
    return {m: got for m, got in out.items() if got}


def floor_sentence(groups: dict[str, list[EvalAnswer]], digits: int, first: bool = True) -> str:
    """One sentence: which row is the random-legal-move floor, and which rows do not beat its success rate here
    (``first``: the section's first table says what the row is; later ones only its rate)."""
    floors = [m for m, got in groups.items() if is_random_row(got)]
    if not floors:
        return "No random-legal-move row was evaluated here, so there is no floor to read these rows against."
    floor = floors[0]
    rate = aggregate(groups[floor]).success_rate or 0.0
    below = [m for m, got in groups.items() if m not in floors and (aggregate(got).success_rate or 0.0) <= rate]
    if first:
        said = (
            f"The {floor} row moves to a random legal neighbour at every step: it is the floor any model must "
            f"beat (success rate {fmt(rate, digits)})"
        )
    else:
        said = f"Floor: the {floor} row's success rate in this part is {fmt(rate, digits)}"
    return said + (f"; not above it: {', '.join(below)}." if below else "; every other row is above it.")


def part_table(answers: list[EvalAnswer], order: list[str], digits: int, first: bool = True) -> Table:
    groups = _by_model(answers, order)
    rows = [stats_row(m, aggregate(got), digits) for m, got in groups.items()]
    note = floor_sentence(groups, digits, first) + " 95% CI: the success rate's 95% Wilson score interval."
    return Table(list(HEADER), rows, note=note)


def bin_table(answers: list[EvalAnswer], order: list[str], bins: list[str], digits: int) -> Table:
    """Success, goal-condition success and SPL per oracle-episode-length bin, n beside the success rate."""
    groups = _by_model(answers, order)
    rows = []
    for m, got in groups.items():
        per_bin = {b: [a for a in got if a.length_bin == b] for b in bins}
        stats = {b: aggregate(eps) for b, eps in per_bin.items() if eps}
        success = [
            f"{rate_cell(stats[b].successes, stats[b].episodes, digits)} (n={stats[b].episodes})"
            if b in stats
            else MISSING
            for b in bins
        ]
        goal = [fmt(stats[b].goal_condition, digits) if b in stats else MISSING for b in bins]
        spl = [fmt(stats[b].spl, digits) if b in stats else MISSING for b in bins]
        rows.append(Row([m, *success, *goal, *spl]))
    header = ["model", *bins, *bins, *bins]
    span = len(bins)
    groups_hdr = [("", 1), ("success rate", span), ("goal-condition success", span), ("SPL", span)]
    note = (
        "Bins are the oracle's episode lengths (moves on the full map); – marks a bin without episodes of a row. "
        f"Success rate {CI_LABEL} (n=episodes)."
    )
    return Table(header, rows, groups=groups_hdr, note=note)


@dataclass
class Part:
    """A part of the evaluation set: its heading and which episodes belong to it."""

    title: str
    keep: Callable[[EvalAnswer], bool]


def _values(answers: list[EvalAnswer], get: Callable[[EvalAnswer], str]) -> list[str]:
    return list(dict.fromkeys(get(a) for a in answers))


def _layout(a: EvalAnswer) -> str:
    return str(a.metrics.get("split") or MISSING)


def parts(answers: list[EvalAnswer]) -> list[Part]:
    """Every episode; then per family split (seen / unseen families), per family, per layout split (train / eval
    layouts). A part holding the same episodes as one before it is left out (one family, one split: one table)."""
    out = [Part("All grid episodes", lambda a: True)]
    splits = [s for s in ("seen", "unseen") if s in _values(answers, lambda a: a.family_split)]
    splits += [s for s in _values(answers, lambda a: a.family_split) if s not in splits]
    families = _values(answers, lambda a: a.family)
    split_of = {a.family: a.family_split for a in answers}
    for s in splits:
        names = ", ".join(f for f in families if split_of[f] == s)
        out.append(Part(f"{s.capitalize()} families ({names})", lambda a, s=s: a.family_split == s))
    ordered = sorted(families, key=lambda f: splits.index(split_of[f]))  # seen families first, stable
    out += [Part(f"Family {f} ({split_of[f]})", lambda a, f=f: a.family == f) for f in ordered]
    out += [Part(f"Layouts: {s}", lambda a, s=s: _layout(a) == s) for s in _values(answers, _layout)]
    kept, members = [], []
    for part in out:
        ids = {id(a) for a in answers if part.keep(a)}
        if ids and ids not in members:
            kept.append(part)
            members.append(ids)
    return kept


INTRO = (
    "One episode is one row's closed-loop run on one problem: the model is asked for the next cell, the move "
    "is executed in MiniGrid, until every subgoal is done, T steps or F failed moves. Success: every subgoal "
    "done; goal-condition success (GC): the share of the task's goal conditions that hold in the environment at "
    "the end (next to X; holding X; X moved and lying next to Y; the door open); SPL: success weighted by the "
    "oracle's shortest length over the moves executed; steps: moves asked; failed moves: moves refused (off the "
    "board, not a neighbour, into an occupied or unexplored cell, an unparsable answer), with the most frequent "
    "reasons and their counts over the row's episodes; LLM calls and tokens (prompt + completion) per episode."
)


def _wins(answers: list[EvalAnswer]) -> dict[str, bool]:
    return {a.problem_id: bool(a.success) for a in answers}


def paired_table(answers: list[EvalAnswer], order: list[str], digits: int) -> Table | None:
    """Each row against the random-legal row on the same episodes: the paired sign test (None without that row)."""
    groups = _by_model(answers, order)
    floors = [m for m, got in groups.items() if is_random_row(got)]
    if not floors:
        return None
    return paired.paired_table({m: _wins(got) for m, got in groups.items()}, floors[0], digits)


def wrong_table(answers: list[EvalAnswer], order: list[str], digits: int) -> Table | None:
    """Where the model rows go wrong: each answered turn against the oracle's answer for the same turn, by the
    first line that differs (None when no row has the counts)."""
    rows = []
    for m, got in _by_model(answers, order).items():
        counts = _summed(got, "first_wrong")
        turns = sum(counts.values())
        if not turns:
            continue
        wrong = Counter({k: v for k, v in counts.items() if k != "right"})
        rows.append(Row([m, str(turns), fmt(counts["right"] / turns, digits), _reasons(wrong)]))
    if not rows:
        return None
    note = (
        "Every answered turn against the oracle's answer for the same board: the share written exactly as the "
        "oracle would, and the first line that differs, by its first word (near: the predicted cell; up, down, "
        "left, right: a neighbour's analysis; next: the move), as benchmarks/r2c_step_errors.py counts on the "
        "oracle's own states. On the model's own states a wrong move changes every later board."
    )
    return Table(["model", "turns", "as the oracle", "first wrong line (turns)"], rows, note=note)


def split_table(answers: list[EvalAnswer], order: list[str], digits: int) -> Table | None:
    """SR and GC of seen and unseen families side by side, the shape of R2C's Table 2 (Val Seen / Val Unseen)."""
    splits = [s for s in ("seen", "unseen") if any(a.family_split == s for a in answers)]
    if len(splits) < 2:
        return None
    rows = []
    for m, got in _by_model(answers, order).items():
        cells = []
        for s in splits:
            st = aggregate([a for a in got if a.family_split == s])
            cells += [fmt(st.success_rate, digits), interval_cell(st.successes, st.episodes, digits)]
            cells.append(fmt(st.goal_condition, digits))
        rows.append(Row([m, *cells]))
    n = {s: len({a.problem_id for a in answers if a.family_split == s}) for s in splits}
    note = (
        "Ours against the paper's Val Seen / Val Unseen: every held-out episode here is a house layout no training "
        "episode has (its own seeds); the unseen families also hold out object classes and a room type. "
        + ", ".join(f"{s}: {k} episodes" for s, k in n.items())
        + ". SR 95% CI: the success rate's 95% Wilson score interval."
    )
    groups_hdr = [("", 1), *((f"{s} families", 3) for s in splits)]
    return Table(["model", *(x for _ in splits for x in ("SR", "SR 95% CI", "GC"))], rows, groups=groups_hdr, note=note)


def task_table(answers: list[EvalAnswer], order: list[str], digits: int) -> Table | None:
    """Success per task type (go to, pick up, put next to, open), the shape of R2C's Table 3."""
    types = _values(answers, lambda a: a.task_type)
    if len(types) < 2:
        return None
    rows = []
    for m, got in _by_model(answers, order).items():
        cells = []
        for t in types:
            eps = [a for a in got if a.task_type == t]
            st = aggregate(eps)
            cells.append(f"{rate_cell(st.successes, st.episodes, digits)} (n={st.episodes})" if eps else MISSING)
        rows.append(Row([m, *cells]))
    note = f"Success rate {CI_LABEL} per task type (R2C's Table 3 reports its ALFRED task types the same way)."
    return Table(["model", *types], rows, note=note)


def section(
    answers: list[EvalAnswer],
    digits: int,
    models: Iterable[str] = (),
    bins: Iterable[str] = (),
    pictures: Pictures | None = None,
) -> list[Block]:
    """The section's blocks; [] without grid episodes. ``models`` / ``bins``: evaluate's order, followed first."""
    answers = grid_answers(answers)
    if not answers:
        return []
    order = model_order(answers, models)
    problems = len({a.problem_id for a in answers})
    out: list[Block] = [
        Heading(SECTION),
        Text(f"{len(answers)} episodes: {problems} problems, {len(order)} rows. " + INTRO),
    ]
    unsolvable = len({a.problem_id for a in answers if a.metrics.get("unsolvable") is True})
    if unsolvable:
        out.append(
            Text(
                f"{unsolvable} of the {problems} problems are unsolvable (the oracle cannot reach the target "
                "on the full map): no row can succeed on them."
            )
        )
    for i, part in enumerate(parts(answers)):
        out += [Heading(part.title, 3), part_table([a for a in answers if part.keep(a)], order, digits, i == 0)]
        if i == 0 and (paired := paired_table(answers, order, digits)) is not None:
            out += [Heading("Against the random-legal row, episode by episode", 3), paired]
        if i == 0 and (wrong := wrong_table(answers, order, digits)) is not None:
            out += [Heading("Where the answers go wrong", 3), wrong]
    for title, table in (
        ("Seen and unseen families (the shape of R2C Table 2)", split_table(answers, order, digits)),
        ("Per task type (the shape of R2C Table 3)", task_table(answers, order, digits)),
    ):
        if table is not None:
            out += [Heading(title, 3), table]
    out += [
        Heading("Grid episodes per oracle episode-length bin", 3),
        bin_table(answers, order, bin_order(answers, bins), digits),
    ]
    if pictures is not None and (pictures.images or pictures.notes):
        out.append(Heading("Grid episodes drawn", 3))
        out += [Image(file, alt) for file, alt in pictures.images]
        out += [Text(note) for note in pictures.notes]
    return out


def stats_json(s: Stats) -> dict:
    """A Stats as results.json keeps it (full precision; reasons all of them, the most frequent first)."""
    out = {
        k: getattr(s, k)
        for k in (
            "episodes",
            "success_rate",
            "goal_condition",
            "spl",
            "steps",
            "failed_moves",
            "calls",
            "tokens",
            "unsolvable",
        )
    }
    ci = wilson(s.successes, s.episodes)
    out["successes"], out["success_ci"] = s.successes, list(ci) if ci else None
    out["failure_reasons"] = dict(sorted(s.reasons.items(), key=lambda kv: (-kv[1], kv[0])))
    return out


def results(answers: list[EvalAnswer], models: Iterable[str] = (), bins: Iterable[str] = ()) -> dict:
    """results.json's "grid": per row, its episodes' means overall, per family, family split, layout split and
    length bin (the numbers of the section's tables); {} without grid episodes."""
    answers = grid_answers(answers)
    if not answers:
        return {}
    breakdowns = {
        "by_family": lambda a: a.family,
        "by_split": lambda a: a.family_split,
        "by_layouts": _layout,
        "by_bin": lambda a: a.length_bin,
    }
    out = {}
    for m, got in _by_model(answers, model_order(answers, models)).items():
        entry = {"overall": stats_json(aggregate(got))}
        for part, key in breakdowns.items():
            values = bin_order(got, bins) if part == "by_bin" else _values(got, key)
            entry[part] = {v: stats_json(aggregate([a for a in got if key(a) == v])) for v in values}
        out[m] = entry
    return {"models": out, "floor": next((m for m, got in _by_model(answers, []).items() if is_random_row(got)), None)}


def part(answers: list[EvalAnswer], view: ReportView, pictures: Pictures) -> ReportPart:
    """The kind's part of the report: the section, results.json's "grid" (the section's numbers and the pictures'
    files) and the pictures drawn; nothing but the pictures without grid episodes (a PDDL-only report is as it was)."""
    blocks = section(answers, view.digits, view.models, view.bins, pictures)
    if not blocks:
        return ReportPart(pictures=tuple(pictures.images))
    numbers = {**results(answers, view.models, view.bins), "pictures": [f for f, _ in pictures.images]}
    return ReportPart(tuple(blocks), numbers, tuple(pictures.images))
