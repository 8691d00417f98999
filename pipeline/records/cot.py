"""Training rows made by make_cot: chain-of-thought records (SFT) and preference pairs."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from pipeline.records.base import Record

Messages = list[dict[str, str]]


@dataclass
class CotRecord(Record):
    """One verified SFT row: the chat (system, user, assistant) for one plan of one problem."""

    problem_id: str
    family: str
    split: str
    length_bin: str
    style: str  # template | llm | symbolic (or a task kind's own)
    plan_kind: str
    reference_length: int
    plan: list[str]
    length: int
    verified: bool
    messages: Messages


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
