"""cot: make_cot's chain-of-thought records and training datasets (conf/cot/default.yaml)."""

from __future__ import annotations

from dataclasses import dataclass, field

from pipeline.cot.preference import KINDS
from pipeline.records.solution import PLAN_KINDS
from pipeline.schema.fields import choices, rule

Style = choices("Style", ("template", "llm", "symbolic", "direct", "plan"))
Format = choices("Format", ("paper", "compact"))
Paraphrase = choices("Paraphrase", ("none", "template", "llm"))
Checks = choices("Checks", ("filter", "record"))
ExampleSource = choices("ExampleSource", ("none", "template"))
PlanKind = choices("PlanKind", PLAN_KINDS)
RejectedKind = choices("RejectedKind", KINDS)


PerProblem = choices("PerProblem", ("all", "one"))


@dataclass
class Template:
    alternatives: int = field(metadata=rule(min=0))
    backtrack: float = field(metadata=rule(min=0, max=1, expect="a share from 0 to 1"))


@dataclass
class Example:
    source: ExampleSource
    steps: int = field(metadata=rule(min=1))


@dataclass
class LLMAnswers:
    # Answers are cached per record, whatever the chunk they came in.
    chunk: int = field(metadata=rule(min=1, speed=True))


@dataclass
class Preference:
    mix: dict[RejectedKind, float] = field(metadata=rule(min=0))
    pairs_per_problem: int = field(metadata=rule(min=0))


@dataclass
class Cot:
    format: Format  # the prompt and answer format: the paper's B.2.3 prompt, or compact (pipeline.cot.compact)
    style: Style
    plans: list[PlanKind] = field(metadata=rule(min_len=1))
    per_problem: PerProblem
    seed: int
    paraphrase: Paraphrase
    checks: Checks
    example: Example
    template: Template
    llm: LLMAnswers
    preference: Preference
    tokenizer: str | None = field(metadata=rule(min_len=1, expect="a tokenizer folder"))
    card_samples: int = field(metadata=rule(min=0))
