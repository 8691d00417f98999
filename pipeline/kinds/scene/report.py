"""The scene-graph object search section (OrionNav, issue 16): per-scenario tables with 95% confidence intervals.

One answer is one episode (one query) of one row: its ``metrics`` carry what the closed loop measured
(``scenario``, ``success``, ``calls``, ``errors``, ``steps``, ``path_length``, the mapping scores, ...; see the
scene task kind's episode). Every number here is computed from those episodes and nowhere else: success rates
with Wilson intervals (scipy's binomtest), means with Student-t intervals. The paper's own figures (Table II and
the dynamic comparison of its section V-C) are shown in a table of their own, marked as the paper's: they were
measured on a real quadruped in office buildings, so they are context, not a like-for-like comparison.
Answers that are not scene episodes (PDDL, grid) are ignored: a run without scene episodes has no such section.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field

from scipy import stats as sps

from pipeline.kinds import ReportPart, ReportView
from pipeline.kinds.scene.failures import FAILURE_CAUSES
from pipeline.records import EvalAnswer
from pipeline.report.document import MISSING, Block, GroupLabel, Heading, Image, Row, Table, Text, fmt
from pipeline.report.episodes import Pictures, model_order
from pipeline.report.paired import control_blocks
from pipeline.report.stats import CONFIDENCE, rate_cell, wilson

CAUSES = tuple(FAILURE_CAUSES)  # the report's column order

# What marks a scene episode's metrics: grid episodes have "calls" too, but no "scenario".
SCENE_KEYS = ("scenario", "calls")
TOP_REASONS = 3  # error reasons shown per row, the most frequent first
SECTION = "Scene-graph object search (OrionNav)"
SCENARIOS = {  # the paper's Table I/II scenarios, and the two settings of its section V-C
    "A": "Table II, short-range object retrieval (the target in the start room, within the first scan)",
    "B": "Table II, long-range object retrieval (the target in another room)",
    "C": "Table II, room navigation (find a room of a type)",
    "prebuilt": "section V-C, pre-built map (the whole house mapped, the target placed after; a door may lock)",
    "scratch": "section V-C, map built from scratch (the same kind of target, no map at the start)",
}
ROW_NOTES = {  # what the rows of eval.models are, for the ones the scene kind knows by label
    "planner": "the oracle with the true map (to the nearest instance)",
    "expert": "the teacher of the training records (decides from its prompt alone)",
    "frontier_search": "the paper's Frontier-Search (exploration only, no labels; its map checked for the target "
    "once the exploration has finished, within the step budget)",
    "goto_if_seen": "a control: explore until the target is mapped, then go to it (ours)",
    "random_valid": "a control: a random valid command each call, random room labels (ours)",
    "object_map_rule": "a scripted rule on the flat object map: search_object by the near priors (ours)",
    "object_map_search": "the paper's Object-Map-Search: the same planner on a flat object map (scene.graph=objects)",
}
CONTROLS = {"random_valid": "random valid commands", "goto_if_seen": "explore until the target is mapped, then go"}
HEADER = [
    "model",
    "episodes",
    "successes",
    "success rate [95% Wilson CI]",
    "SPL",
    "planner calls / query",
    "path length (cells)",
    "steps",
    "minutes (time model)",
    "LLM tokens / query (prompt + completion)",
    "errors / query",
    "top error reasons (per query)",
]
MAP_HEADER = [
    "model",
    "episodes",
    "association precision",
    "association recall",
    "objects ARI",
    "connectivity ARI",
    "label accuracy",
    "prior's label accuracy",
    "rooms found",
    "true rooms",
    "label calls / query",
]


# ---------------------------------------------------------------------------------------------- which answers


def _is_scene_metrics(metrics) -> bool:
    return isinstance(metrics, dict) and all(k in metrics for k in SCENE_KEYS)


def is_scene(answer: EvalAnswer) -> bool:
    return _is_scene_metrics(answer.metrics)


def scene_answers(answers: Iterable[EvalAnswer]) -> list[EvalAnswer]:
    """The answers that are scene episodes, in their order."""
    return [a for a in answers if is_scene(a)]


def is_scene_line(data) -> bool:
    """Whether one line of evaluate's results (plain JSON) is a scene episode (the report stage makes records of
    those lines only: :meth:`pipeline.kinds.TaskKind.report_keep`)."""
    return isinstance(data, dict) and _is_scene_metrics(data.get("metrics"))


def scenario_of(answer: EvalAnswer) -> str:
    return str(answer.metrics.get("scenario"))


def scenario_order(answers: Iterable[EvalAnswer]) -> list[str]:
    """A, B, C, prebuilt, scratch (those present), then any other scenario name in sorted order."""
    present = {scenario_of(a) for a in answers}
    return [s for s in SCENARIOS if s in present] + sorted(present - set(SCENARIOS))


# -------------------------------------------------------------------------------------------------- statistics


def _number(value) -> float | None:
    """A finite number (bools are not numbers here), else None."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    return float(value) if math.isfinite(value) else None


@dataclass
class Interval:
    """A mean over the episodes that have the value, with the half-width of its 95% t interval (None with fewer
    than two values: no spread to estimate)."""

    n: int
    mean: float | None
    half: float | None

    def cell(self, digits: int) -> str:
        if self.mean is None:
            return MISSING
        if self.half is None:
            return fmt(self.mean, digits)
        return f"{fmt(self.mean, digits)} ± {fmt(self.half, digits)}"

    def to_json(self) -> dict:
        lo = None if self.half is None else self.mean - self.half
        hi = None if self.half is None else self.mean + self.half
        return {"n": self.n, "mean": self.mean, "ci": [lo, hi] if self.half is not None else None}


def t_interval(values: Iterable[float | None]) -> Interval:
    """Mean and 95% Student-t half-width of the values given (None left out, not counted as zero)."""
    kept = [v for v in values if v is not None]
    n = len(kept)
    if not n:
        return Interval(0, None, None)
    mean = sum(kept) / n
    if n < 2:
        return Interval(n, mean, None)
    sd = math.sqrt(sum((v - mean) ** 2 for v in kept) / (n - 1))
    return Interval(n, mean, float(sps.t.ppf(0.5 + CONFIDENCE / 2, n - 1)) * sd / math.sqrt(n))


@dataclass
class Stats:
    """One row's episodes of one scenario (or of all of them)."""

    episodes: int
    successes: int
    calls: Interval
    path_length: Interval
    steps: Interval
    tokens: Interval  # prompt + completion tokens per query
    errors: Counter = field(default_factory=Counter)  # reason -> count, summed over the episodes
    causes: Counter = field(default_factory=Counter)  # failure cause -> failed episodes
    spl: Interval = field(default_factory=lambda: Interval(0, None, None))
    minutes: Interval = field(default_factory=lambda: Interval(0, None, None))
    association_precision: Interval = field(default_factory=lambda: Interval(0, None, None))
    association_recall: Interval = field(default_factory=lambda: Interval(0, None, None))
    objects_ari: Interval = field(default_factory=lambda: Interval(0, None, None))
    connectivity_ari: Interval = field(default_factory=lambda: Interval(0, None, None))
    label_accuracy: Interval = field(default_factory=lambda: Interval(0, None, None))
    prior_label_accuracy: Interval = field(default_factory=lambda: Interval(0, None, None))
    rooms_found: Interval = field(default_factory=lambda: Interval(0, None, None))
    true_rooms: Interval = field(default_factory=lambda: Interval(0, None, None))
    label_calls: Interval = field(default_factory=lambda: Interval(0, None, None))

    @property
    def success_rate(self) -> float | None:
        return self.successes / self.episodes if self.episodes else None

    def per_query(self, reason_count: int) -> float | None:
        return reason_count / self.episodes if self.episodes else None


def _success(a: EvalAnswer) -> bool:
    """The episode's own verdict (metrics["success"]) where recorded, else the answer's."""
    got = a.metrics.get("success")
    return bool(got) if isinstance(got, bool) else bool(a.success)


def _errors(a: EvalAnswer) -> Counter:
    got = a.metrics.get("errors")
    if not isinstance(got, dict):
        return Counter()
    return Counter({str(k): int(v) for k, v in got.items() if _number(v) and v > 0})


def _count(value) -> float | None:
    return float(len(value)) if isinstance(value, list) else None


def aggregate(answers: list[EvalAnswer]) -> Stats:
    """The episodes' counts and means (a metric an episode lacks is left out of its mean, not counted as zero)."""
    errors: Counter = Counter()
    causes: Counter = Counter()
    for a in answers:
        errors.update(_errors(a))
        if not _success(a) and isinstance(a.metrics.get("failure_cause"), str):
            causes[a.metrics["failure_cause"]] += 1

    def metric(key: str) -> Interval:
        return t_interval(_number(a.metrics.get(key)) for a in answers)

    return Stats(
        episodes=len(answers),
        successes=sum(1 for a in answers if _success(a)),
        calls=metric("calls"),
        path_length=metric("path_length"),
        steps=metric("steps"),
        tokens=t_interval(float((a.tokens or 0) + (a.prompt_tokens or 0)) for a in answers),
        errors=errors,
        causes=causes,
        spl=metric("spl"),
        minutes=metric("minutes"),
        association_precision=metric("association_precision"),
        association_recall=metric("association_recall"),
        objects_ari=metric("objects_ari"),
        connectivity_ari=metric("connectivity_ari"),
        label_accuracy=metric("label_accuracy"),
        prior_label_accuracy=metric("prior_label_accuracy"),
        rooms_found=metric("rooms_found"),
        true_rooms=t_interval(_count(a.metrics.get("true_rooms")) for a in answers),
        label_calls=metric("label_calls"),
    )


def _by_model(answers: list[EvalAnswer], order: list[str]) -> dict[str, list[EvalAnswer]]:
    out: dict[str, list[EvalAnswer]] = {m: [] for m in order}
    for a in answers:
        out.setdefault(a.model, []).append(a)
    return {m: got for m, got in out.items() if got}


def top_errors(s: Stats, digits: int) -> str:
    if not s.errors:
        return MISSING
    top = sorted(s.errors.items(), key=lambda kv: (-kv[1], kv[0]))[:TOP_REASONS]
    return ", ".join(f"{reason} ({fmt(s.per_query(n), digits)})" for reason, n in top)


# ------------------------------------------------------------------------------------------------------ tables


def search_row(model: str, s: Stats, digits: int) -> Row:
    return Row(
        [
            model,
            fmt(s.episodes, 0),
            f"{s.successes}/{s.episodes}",
            rate_cell(s.successes, s.episodes, digits),
            s.spl.cell(digits),
            s.calls.cell(2),
            s.path_length.cell(1),
            s.steps.cell(1),
            s.minutes.cell(1),
            s.tokens.cell(0),
            fmt(s.per_query(sum(s.errors.values())), 2),
            top_errors(s, 2),
        ]
    )


def mapping_row(model: str, s: Stats, digits: int) -> Row:
    return Row(
        [
            model,
            fmt(s.episodes, 0),
            s.association_precision.cell(digits),
            s.association_recall.cell(digits),
            s.objects_ari.cell(digits),
            s.connectivity_ari.cell(digits),
            s.label_accuracy.cell(digits),
            s.prior_label_accuracy.cell(digits),
            s.rooms_found.cell(1),
            s.true_rooms.cell(1),
            s.label_calls.cell(2),
        ]
    )


SEARCH_NOTE = (
    "Success rate: successes / episodes with its 95% Wilson score interval; a ± is the half-width of the "
    "95% Student-t interval of the mean over the episodes (none with a single episode). SPL: success weighted by "
    "the shortest path's length over the path walked (0 on a failure). Minutes: the time model's (scene.time: "
    "seconds per planner or label call, per cell moved and per turn; ours), to set beside the paper's Fig. 12. "
    "Errors: the bad planner answers (unparsable, an unknown room or object, a primitive not allowed, an "
    "unreachable target) per query, each fed back to the planner and counted."
)
MAP_NOTE = (
    "Objects ARI: the adjusted Rand index of the rooms found by DBSCAN on the mapped objects' coordinates (the "
    "paper's method) against the house's true rooms, over the mapped objects; connectivity ARI: the same for "
    "the rooms found as free-space components between doors; label accuracy: the share of found rooms whose "
    "label is their true room type; the prior's: the same for the rule-based room-type prior's labels of the same "
    "rooms (the baseline of the LLM labeller); rooms found and the house's true rooms, per episode at its end. – : not "
    "measured for that row (a row without rooms or labels)."
)


def search_table(answers: list[EvalAnswer], order: list[str], digits: int, first: bool = True) -> Table:
    """``first``: the section's first such table says what its columns mean; the later ones do not repeat it."""
    rows = [search_row(m, aggregate(got), digits) for m, got in _by_model(answers, order).items()]
    return Table(list(HEADER), rows, note=SEARCH_NOTE if first else "")


def mapping_table(answers: list[EvalAnswer], order: list[str], digits: int, first: bool = True) -> Table:
    rows = [mapping_row(m, aggregate(got), digits) for m, got in _by_model(answers, order).items()]
    return Table(list(MAP_HEADER), rows, note=MAP_NOTE if first else "")


CAUSE_H = "Why the episodes failed (Fig. 7)"
CAUSE_HEADER = ["model", "episodes", "successes", *CAUSES, "localization"]
CAUSE_NOTE = (
    "Why each failed episode failed, read from its end state (the scene episode's FAILURE_CAUSES): exploration, "
    "the target never in view; perception, in view but never mapped as a true instance of its class; labelling, "
    "the room seen but no room of the graph carrying its type; navigation, the last command could not be carried "
    "out; planner, the target in the map and not reached; unfinished, Frontier-Search's exploration not done "
    "within the budget; no labels, a room query for a row without room labels. The paper's Fig. 7 counts "
    "(96 trials of OrionNav on the robot) are mapped onto ours: SLAM map and odometry errors are localization "
    "(our pose is exact: never), segmentation errors perception, the CBF collision navigation, 'the exploration "
    "failed to guide the robot' exploration; it found no planner or scene-graph failure."
)
FIG7 = {"successes": 85, "exploration": 3, "perception": 4, "navigation": 1, "planner": 0, "localization": 3}


def cause_table(answers: list[EvalAnswer], order: list[str], published: bool) -> Table:
    rows: list[Row | GroupLabel] = []
    for m, got in _by_model(answers, order).items():
        s = aggregate(got)
        rows.append(Row([m, str(s.episodes), str(s.successes), *(str(s.causes.get(c, 0)) for c in CAUSES), "0"]))
    if published:
        rows.append(GroupLabel("the paper's Fig. 7, not measured here"))
        cells = [str(FIG7.get(c, 0)) if c in FIG7 else MISSING for c in CAUSES]
        rows.append(Row(["OrionNav [paper]", "96", str(FIG7["successes"]), *cells, str(FIG7["localization"])]))
    return Table(list(CAUSE_HEADER), rows, note=CAUSE_NOTE)


def paired_tables(answers: list[EvalAnswer], order: list[str], digits: int) -> list[Block]:
    """Every row against each control row present, episode by episode."""
    groups = _by_model(answers, order)
    wins = {m: {a.problem_id: _success(a) for a in got} for m, got in groups.items()}
    return control_blocks(wins, CONTROLS, digits)


# ---------------------------------------------------------------------------------- the paper's published figures

TABLE_II = "OrionNav paper, Table II"
DYNAMIC = "OrionNav paper, section V-C and Fig. 12"


@dataclass(frozen=True)
class Published:
    """One published result: how many trials, how many succeeded, the mean planner calls where printed."""

    source: str
    scenario: str  # the scenario of ours it corresponds to
    method: str  # as the paper names it
    trials: int
    successes: int
    calls: float | None
    note: str = ""


PUBLISHED: tuple[Published, ...] = (
    Published(TABLE_II, "A", "OrionNav", 36, 32, 1.25),
    Published(TABLE_II, "B", "OrionNav", 45, 41, 2.97),
    Published(TABLE_II, "C", "OrionNav", 15, 12, 3.71),
    Published(DYNAMIC, "prebuilt, scratch", "OrionNav", 9, 9, None, "100%"),
    Published(DYNAMIC, "prebuilt, scratch", "Frontier-Search", 9, 1, None, "one of nine trials, about 3 minutes"),
    Published(DYNAMIC, "prebuilt, scratch", "Object-Map-Search", 9, 5, None, "printed as 'about 56%': 5/9 assumed"),
)
PUBLISHED_H = "The OrionNav paper's published figures (not measured here)"
PUBLISHED_NOTE = (
    "[paper]: measured by the OrionNav authors on a real quadruped in office buildings (Table II: "
    "three trials per target location; section V-C: nine trials where the object is placed after "
    "mapping, a trial over 10 minutes counted a failure). They are context for this run's MiniGrid "
    "houses, not a like-for-like comparison: other environments, perception, models and time limits. "
    "The Wilson intervals are computed here from the printed counts. Section V-C's nine trials span both of its "
    "settings (a pre-built map and a map built from scratch), this run's prebuilt and scratch."
)
PUBLISHED_HEADER = [
    "scenario",
    "method [paper]",
    "source",
    "trials",
    "successes",
    "success rate [95% Wilson CI]",
    "planner calls / query",
    "as printed",
]


def published_table(digits: int) -> Table:
    rows: list[Row | GroupLabel] = [GroupLabel("published figures of the OrionNav paper, not measured here")]
    for p in PUBLISHED:
        rows.append(
            Row(
                [
                    p.scenario,
                    f"{p.method} [paper]",
                    p.source,
                    fmt(p.trials, 0),
                    f"{p.successes}/{p.trials}",
                    rate_cell(p.successes, p.trials, digits),
                    fmt(p.calls, 2),
                    p.note or MISSING,
                ]
            )
        )
    total_trials = sum(p.trials for p in PUBLISHED if p.source == TABLE_II)
    total_success = sum(p.successes for p in PUBLISHED if p.source == TABLE_II)
    rows.append(
        Row(
            [
                "A-C",
                "OrionNav [paper]",
                f"{TABLE_II} (total)",
                fmt(total_trials, 0),
                f"{total_success}/{total_trials}",
                rate_cell(total_success, total_trials, digits),
                MISSING,
                MISSING,
            ]
        )
    )
    return Table(list(PUBLISHED_HEADER), rows, note=PUBLISHED_NOTE)


def published_json() -> list[dict]:
    out = []
    for p in PUBLISHED:
        ci = wilson(p.successes, p.trials)
        out.append(
            {
                "source": p.source,
                "scenario": p.scenario,
                "method": p.method,
                "trials": p.trials,
                "successes": p.successes,
                "success_rate": p.successes / p.trials,
                "success_ci": list(ci),
                "calls": p.calls,
                "note": p.note,
                "published": True,
            }
        )
    return out


# ----------------------------------------------------------------------------------------------------- section

INTRO = (
    'One episode is one query ("find a mug", "find a kitchen") of one row in one MiniGrid house: the agent '
    "maps what it sees (occupancy, objects associated by DBSCAN, rooms, room labels), the planner gets the "
    "scene graph, the command history and the feedback and answers one command (goto, search_room, "
    "explore_globally), which is executed, until the target is reached (checked by the environment's ground "
    "truth after a goto), the planner-call budget or the step budget runs out."
)


def _rows_sentence(order: list[str]) -> str:
    known = [f"{m}: {ROW_NOTES[m]}" for m in order if m in ROW_NOTES]
    return ("Rows: " + "; ".join(known) + "; the others are LLM planners.") if known else ""


def section(
    answers: list[EvalAnswer],
    digits: int,
    models: Iterable[str] = (),
    pictures: Pictures | None = None,
    published: bool = True,
) -> list[Block]:
    """The section's blocks; [] without scene episodes. ``models``: evaluate's row order, followed first;
    ``published``: the paper's figures shown (report.published)."""
    answers = scene_answers(answers)
    if not answers:
        return []
    order = model_order(answers, models)
    scenarios = scenario_order(answers)
    problems = len({a.problem_id for a in answers})
    said = " ".join(x for x in (INTRO, _rows_sentence(order)) if x)
    out: list[Block] = [
        Heading(SECTION),
        Text(
            f"{len(answers)} episodes: {problems} queries, {len(order)} rows, scenarios {', '.join(scenarios)}. {said}"
        ),
    ]
    for i, s in enumerate(scenarios):
        got = [a for a in answers if scenario_of(a) == s]
        title = f"Scenario {s}: {SCENARIOS[s]}" if s in SCENARIOS else f"Scenario {s}"
        out += [
            Heading(title, 3),
            search_table(got, order, digits, i == 0),
            Heading(f"Scenario {s}: mapping and room labels", 4),
            mapping_table(got, order, digits, i == 0),
        ]
    if len(scenarios) > 1:
        out += [Heading("All scene scenarios", 3), search_table(answers, order, digits, False)]
    out += paired_tables(answers, order, digits)
    out += [Heading(CAUSE_H, 3), cause_table(answers, order, published)]
    if published:
        out += [Heading(PUBLISHED_H, 3), published_table(digits)]
    if pictures is not None and (pictures.images or pictures.notes):
        out.append(Heading("Scene episodes drawn", 3))
        out += [Image(file, alt) for file, alt in pictures.images]
        out += [Text(note) for note in pictures.notes]
    return out


def stats_json(s: Stats) -> dict:
    """A Stats as results.json keeps it (full precision; error reasons all of them, the most frequent first)."""
    ci = wilson(s.successes, s.episodes)
    out = {
        "episodes": s.episodes,
        "successes": s.successes,
        "success_rate": s.success_rate,
        "success_ci": list(ci) if ci else None,
    }
    for key in (
        "calls",
        "path_length",
        "steps",
        "spl",
        "minutes",
        "tokens",
        "association_precision",
        "association_recall",
        "objects_ari",
        "connectivity_ari",
        "label_accuracy",
        "prior_label_accuracy",
        "rooms_found",
        "true_rooms",
        "label_calls",
    ):
        out[key] = getattr(s, key).to_json()
    out["errors"] = dict(sorted(s.errors.items(), key=lambda kv: (-kv[1], kv[0])))
    out["failure_causes"] = dict(sorted(s.causes.items(), key=lambda kv: (-kv[1], kv[0])))
    out["errors_per_query"] = s.per_query(sum(s.errors.values()))
    return out


def results(answers: list[EvalAnswer], models: Iterable[str] = ()) -> dict:
    """results.json's "scene": per row, its episodes overall and per scenario (the section's numbers), and the
    paper's published figures (each marked "published": true); {} without scene episodes."""
    answers = scene_answers(answers)
    if not answers:
        return {}
    scenarios = scenario_order(answers)
    out = {}
    for m, got in _by_model(answers, model_order(answers, models)).items():
        out[m] = {
            "overall": stats_json(aggregate(got)),
            "by_scenario": {
                s: stats_json(aggregate([a for a in got if scenario_of(a) == s]))
                for s in scenarios
                if any(scenario_of(a) == s for a in got)
            },
        }
    return {"models": out, "scenarios": scenarios, "confidence": CONFIDENCE, "published": published_json()}


def part(answers: list[EvalAnswer], view: ReportView, pictures: Pictures) -> ReportPart:
    """The kind's part of the report: the section, results.json's "scene" (the section's numbers, the paper's
    figures marked "published", the pictures' files) and the pictures drawn; nothing but the pictures without
    scene episodes."""
    blocks = section(answers, view.digits, view.models, pictures, view.published)
    if not blocks:
        return ReportPart(pictures=tuple(pictures.images))
    numbers = {**results(answers, view.models), "pictures": [f for f, _ in pictures.images]}
    return ReportPart(tuple(blocks), numbers, tuple(pictures.images))
