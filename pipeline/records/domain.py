"""gen_domains' records: every LLM attempt, and the result per family."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from pipeline.records.base import Record


@dataclass
class DomainAttempt(Record):
    """One LLM round for one family's domain: the request, the answer and what was wrong with it."""

    family: str
    round: int
    attempt: str  # generate | repair
    messages: list[dict[str, str]]
    answer: str
    finish_reason: str
    prompt_tokens: int
    completion_tokens: int
    error: str | None = None


@dataclass
class DomainResult(Record):
    """One family's domain: where it came from, whether it validated, and how good it is (its LLM rounds
    are DomainAttempt records of their own)."""

    family: str
    source: str  # reference | llm | learn
    status: str  # ok | failed
    domain: str | None = None
    rounds: int | None = None
    reason: str | None = None
    pruned: list[str] | None = None
    quality: dict[str, Any] | None = None
    learned: dict[str, Any] | None = None  # source=learn: demos, regime, demos_source
