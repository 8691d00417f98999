"""Training rows made by make_cot: chain-of-thought records (SFT) and preference pairs."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from pipeline.records.base import Record

Messages = list[dict[str, str]]


@dataclass
class CotRecord(Record):
    """One SFT row: the chat (system, user, assistant) for one plan of one problem.

    Template and symbolic answers are kept only when verified. An LLM's answer
    carries what was checked in ``checks``: ``{"passed": bool, "failed": {check:
    first problem}}`` (the check names of pipeline.cot.checks.CHECKS for
    alignment CoTs; ``plan_succeeds`` for direct answers, with the validator's
    ``score``); ``verified`` is ``checks["passed"]`` then, and under
    ``cot.checks=record`` a row that failed a check is kept too. ``paraphrase``
    says where the user prompt's request paragraph came from: ``{"source":
    original | template | llm}`` and, when an LLM rewording was asked for but
    not used, ``{"fallback": why}``.
    """

    problem_id: str
    family: str
    split: str
    length_bin: str
    style: str  # template | llm | symbolic | direct (or a task kind's own)
    plan_kind: str  # the solution's kind; "direct" for a direct answer (plan: the plan the answer states)
    reference_length: int
    plan: list[str]
    length: int
    verified: bool
    messages: Messages
    checks: dict[str, Any] = field(default_factory=dict)
    paraphrase: dict[str, Any] = field(default_factory=dict)
    turn: int | None = None  # the step of a closed-loop episode this row answers (None: a one-turn problem)


@dataclass
class PreferencePair(Record):
    """TRL's conversational preference row: prompt, chosen answer, rejected answer (checked worse)."""

    problem_id: str
    family: str
    split: str
    length_bin: str
    style: str
    rejected_kind: str  # corrupt | longer | short
    prompt: Messages
    chosen: Messages
    rejected: Messages
    detail: dict[str, Any] = field(default_factory=dict)
