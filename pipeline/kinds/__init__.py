"""Task kinds: what a family's kind supplies to the stages, found through one registry.

A family names its kind in ``family.yaml`` (``kind: pddl`` by default). The
stages keep the contract (items, cache, rejections, outputs) and ask the kind
for what depends on the task:

- ``sample_problems``: :meth:`TaskKind.sample` draws one family's problems;
- ``solve``: :meth:`TaskKind.solve`, a pure function from one problem to its
  solutions (it runs in worker processes);
- ``make_cot``: :meth:`TaskKind.prompt` (the question), :meth:`TaskKind.cot_answer`
  (a verified answer for one solution in a style), :meth:`TaskKind.cot_request`
  and :meth:`TaskKind.cot_judge` (LLM-written answers), :meth:`TaskKind.preference_pairs`;
- ``evaluate``: :meth:`TaskKind.episode`, a closed loop of prompts and answers
  that ends in a score (one turn for PDDL, many for embodied kinds), and
  :meth:`TaskKind.oracle_answer`, the reference row's answer to each turn;
- ``report``: :meth:`TaskKind.report_keep` (which of evaluate's answers are the kind's episodes) and
  :meth:`TaskKind.report_section` (the kind's tables, pictures and results.json entry, a :class:`ReportPart`).

The methods return small frozen dataclasses (:class:`Answer`, :class:`CotTurns`, :class:`Pairs`,
:class:`RowAnswer`, :class:`ReportPart`), not tuples.

``required_files`` says what a family folder of the kind must hold (PDDL:
``domain.pddl``, ``description.md`` and an example problem or a generator).

Closed-loop kinds make many records of one solution (one a turn) with
:meth:`TaskKind.cot_turns`, and may answer the ``random`` evaluation row
(:meth:`TaskKind.random_answer`, the floor a model must beat). A kind may also name scripted rows of its own
(``policies``: the scene kind's ``frontier_search``, ...), which ``eval.models`` lists like ``random`` and the
kind's episode answers (:meth:`Episode.reference_answer`). A kind with a config group of its own
(``config_group``, ``conf/<group>/`` or ``+group.key=value``; its schema ``config_schema``, registered with the
kind) has it hashed by the stages that ask it (:func:`kind_groups`), in runs that have a family of that kind
(:func:`pipeline.kinds.groups.unused_groups`); ``report_keys`` adds the kind's own keys to the report group.

A kind of your own is a subclass registered with :func:`register_kind`, in a
module named in ``plugins=[...]`` (see docs/adding-a-task-kind.md).
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar

from pipeline import schema
from pipeline.errors import ConfigError
from pipeline.records.evaluation import Score

if TYPE_CHECKING:
    import random

    from pipeline.families import Family
    from pipeline.records import CotRecord, EvalAnswer, PreferencePair, Problem, Rejection, Solution
    from pipeline.report.document import Block
    from pipeline.runner import StageContext
    from pipeline.work import Outcome

# Built-in kinds, imported when the registry is first read.
KIND_MODULES = ["pipeline.kinds.pddl", "pipeline.kinds.grid", "pipeline.kinds.scene"]

_KINDS: dict[str, TaskKind] = {}
_loaded = False


@dataclass
class Sampled:
    """One family's problems, in a stable order, and a summary for the manifest (quotas, fills, ...)."""

    problems: list[Problem]
    summary: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Answer:
    """A verified assistant answer (``text``), or why there is none (``rejection``); both: an LLM's answer that
    only the mechanical checks object to (:meth:`TaskKind.cot_judge`)."""

    text: str | None
    rejection: Rejection | None = None


@dataclass(frozen=True)
class CotTurn:
    """One record's question and verified answer: ``step`` is the turn's number in a closed loop (None: the
    problem's one record, or a record of no turn such as grid's task decomposition); ``question`` None: make_cot
    asks :meth:`TaskKind.prompt` (and may reword it)."""

    step: int | None
    question: list[dict] | None
    answer: str


@dataclass(frozen=True)
class CotTurns:
    """Every record one solution gives (:meth:`TaskKind.cot_turns`) and the turns rejected."""

    turns: list[CotTurn]
    rejections: list[Rejection] = field(default_factory=list)


@dataclass(frozen=True)
class Pairs:
    """Preference pairs of one problem (:meth:`TaskKind.preference_pairs`) and what could not be paired."""

    pairs: list[PreferencePair]
    rejections: list[Rejection] = field(default_factory=list)


@dataclass(frozen=True)
class RowAnswer:
    """A reference row's answer to an episode's current turn: the text, the finish reason (the planner's status,
    ``stop``), and why it failed (None when it did not: the episode goes on)."""

    output: str
    finish_reason: str
    reason: str | None = None


@dataclass(frozen=True)
class ReportView:
    """What a kind's report section is made with: the report's settings and evaluate's orders."""

    digits: int  # report.digits: decimals of rates and scores in the tables
    plots: bool  # report.plots: false draws nothing (and an earlier report's pictures are removed all the same)
    dpi: int  # report.dpi
    published: bool  # report.published: published figures shown beside the measured ones
    models: tuple[str, ...]  # evaluate's row order
    bins: tuple[str, ...]  # evaluate's length-bin order
    settings: Mapping[str, Any]  # the report group as configured: the kind's own keys (``report_keys``) among them


@dataclass(frozen=True)
class ReportPart:
    """A kind's part of the report: its blocks (:mod:`pipeline.report.document`, after the run-wide pictures),
    its entry in results.json (``results[<kind name>]``; None: none) and the pictures it drew into the report
    folder ((file, alt text), in order: the stage lists them)."""

    blocks: tuple[Block, ...] = ()
    results: dict | None = None
    pictures: tuple[tuple[str, str], ...] = ()


class Episode:
    """One problem being answered: a closed loop of prompts and answers that ends in a score.

    ``messages()`` is the next chat to answer (None once the episode is over), ``feed(text)``
    gives it the answer, ``score()`` scores the whole episode. PDDL episodes have one turn.
    """

    def messages(self) -> list[dict[str, str]] | None:
        raise NotImplementedError

    def feed(self, text: str) -> None:
        raise NotImplementedError

    def score(self) -> Score:
        raise NotImplementedError

    def reference_answer(self, row: str, rng: random.Random) -> RowAnswer | None:
        """The ``planner`` or ``random`` row's answer to the current turn when the episode knows it itself (a
        closed loop's oracle reads the agent's own map); None: evaluate asks the kind
        (:meth:`TaskKind.oracle_answer`, :meth:`TaskKind.random_answer`)."""
        return None


class TaskKind:
    name: ClassVar[str]
    # The kind's own top-level config group (conf/<group>/, or +group.key=value overrides), or None.
    config_group: ClassVar[str | None] = None
    # The group's schema (a dataclass, pipeline.schema): registered with the kind, checked like the built-in groups.
    config_schema: ClassVar[type | None] = None
    # Keys the kind adds to the report group (its report section's settings), a dataclass schema like config_schema.
    report_keys: ClassVar[type | None] = None
    # Scripted evaluation rows the kind's episodes answer themselves (eval.models names them like ``random``).
    policies: ClassVar[tuple[str, ...]] = ()

    # ---- sample_problems ---------------------------------------------------------------------
    def sample(self, ctx: StageContext, family: Family) -> Sampled:
        """Draw the family's problems (with ``ctx.map`` for the pure part); rejections go to ``ctx.reject``."""
        raise NotImplementedError

    # ---- solve (pure: runs in worker processes) ------------------------------------------------
    def solve(self, problem: Problem, files: Path, settings: dict) -> Outcome:
        """Every solution of one problem (``Solution`` records) and what failed (rejections)."""
        raise NotImplementedError

    # ---- make_cot and evaluate ---------------------------------------------------------------
    def prompt(self, problem: Problem, files: Path, fmt: str = "paper") -> list[dict[str, str]]:
        """The question: the system and user messages a model answers (evaluation and training alike).

        ``fmt`` is ``cot.format``: ``paper`` (the paper's prompt) or ``compact`` (a few tokens, for small
        models); a kind without a compact form raises ConfigError for it."""
        raise NotImplementedError

    def cot_answer(
        self, problem: Problem, files: Path, solution: Solution, style: str, settings: dict, rng: random.Random
    ) -> Answer:
        """A verified assistant answer for one solution in ``style`` (not ``llm``), or why there is none."""
        raise NotImplementedError

    def cot_turns(
        self, problem: Problem, files: Path, solution: Solution, style: str, settings: dict, rng: random.Random
    ) -> CotTurns:
        """Every record (question and verified answer) one solution gives, and the turns rejected.

        One-turn kinds give one, ``CotTurn(None, None, answer)``: make_cot asks :meth:`prompt` for the question
        and may reword it (the default, from :meth:`cot_answer`). A closed-loop kind gives one a turn, each with
        its step number and its own question.
        """
        got = self.cot_answer(problem, files, solution, style, settings, rng)
        if got.rejection is not None:
            return CotTurns([], [got.rejection])
        return CotTurns([CotTurn(None, None, got.text)])

    def cot_request(self, problem: Problem, files: Path, solution: Solution, description: str) -> list[dict]:
        """The chat that asks an LLM to explain the solution (``cot.style=llm``)."""
        raise NotImplementedError

    def cot_judge(self, problem: Problem, files: Path, solution: Solution, text: str) -> Answer:
        """An LLM's explanation, checked: the answer to keep, or why not (both: kept or dropped by cot.checks)."""
        raise NotImplementedError

    def preference_pairs(self, problem: Problem, files: Path, records: list[CotRecord], settings: dict) -> Pairs:
        """Pairs of a chosen (verified) and a rejected (checked worse) answer; none by default.

        ``settings`` is ``cot.preference`` plus ``seed``; choices are drawn from a generator seeded by them.
        """
        return Pairs([])

    def episode(self, problem: Problem, files: Path, settings: dict) -> Episode:
        raise NotImplementedError

    def oracle_answer(self, problem: Problem, files: Path, settings: dict, messages: list[dict[str, str]]) -> RowAnswer:
        """The reference row's answer to the episode's current turn."""
        raise NotImplementedError

    def random_answer(
        self, problem: Problem, files: Path, settings: dict, messages: list[dict[str, str]], rng: random.Random
    ) -> RowAnswer:
        """The ``random`` row's answer to the current turn (a uniformly drawn legal action), like oracle_answer."""
        raise ConfigError([f"eval.models: the random row is not defined for task kind '{self.name}'"])

    # ---- report ------------------------------------------------------------------------------------
    def report_keep(self, line: dict) -> bool:
        """Whether one line of evaluate's results (plain JSON) is an answer this kind's report section reads (one
        of its episodes, told by its ``metrics``); only the lines some kind keeps become records. None by default."""
        return False

    def report_section(self, answers: list[EvalAnswer], view: ReportView, out_dir: Path) -> ReportPart:
        """This kind's part of the report, from the answers the kinds kept (keep your own: ``report_keep``). Its
        pictures go into ``out_dir``; called with plots off and without answers of the kind too, so that it can
        remove the pictures an earlier report drew. Nothing by default."""
        return ReportPart()

    def required_files(self, family: Family) -> list[str]:
        """What a family folder of this kind lacks (empty when it has what sampling, solving and evaluation need)."""
        return []

    def check_family(self, family: Family) -> list[str]:
        """Deeper checks of a family folder before any work (say, that its examples parse); empty when fine."""
        return []


def register_kind(cls: type[TaskKind]) -> type[TaskKind]:
    """Register a kind, and its config schemas (its own group's, its report keys') with the config schema."""
    if not getattr(cls, "name", None):
        raise TypeError(f"{cls.__name__} has no kind name")
    if cls.config_schema is not None:
        if not cls.config_group:
            raise TypeError(f"{cls.__name__} has a config_schema but no config_group")
        schema.register(cls.config_group, cls.config_schema)
    if cls.report_keys is not None:
        schema.register_keys("report", cls.report_keys)
    _KINDS[cls.name] = cls()
    return cls


def kinds() -> dict[str, TaskKind]:
    global _loaded
    if not _loaded:
        _loaded = True
        for module in KIND_MODULES:
            importlib.import_module(module)
    return dict(_KINDS)


def kind(name: str) -> TaskKind:
    known = kinds()
    if name not in known:
        raise ConfigError(
            [
                (
                    f"task kind '{name}' is not registered; known: {', '.join(sorted(known))} "
                    "(a kind of your own is registered by a module named in plugins=[...])"
                )
            ]
        )
    return known[name]


def kind_groups() -> tuple[str, ...]:
    """Every registered kind's own config group, in registration order (the built-in kinds', then the plugins'):
    what the stages that ask a kind hash (:func:`pipeline.stages.with_kind_groups`)."""
    return tuple(k.config_group for k in kinds().values() if k.config_group)


def policy_rows() -> dict[str, str]:
    """Every registered kind's scripted rows: row name -> the kind that defines it."""
    return {row: name for name, k in kinds().items() for row in k.policies}
