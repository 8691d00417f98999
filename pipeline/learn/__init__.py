"""Learning action models from demonstrations (SAM) and scoring domains against a reference."""

from pipeline.learn.quality import domain_quality
from pipeline.learn.sam import (
    Demo,
    LearnedModel,
    Signature,
    demos_from_problems,
    family_demos,
    family_problems,
    learn_from_demos,
    learn_model,
    make_demos,
    read_demos,
    walk_demos,
    write_demos,
)

__all__ = [
    "Demo",
    "LearnedModel",
    "Signature",
    "demos_from_problems",
    "domain_quality",
    "family_demos",
    "family_problems",
    "learn_from_demos",
    "learn_model",
    "make_demos",
    "read_demos",
    "walk_demos",
    "write_demos",
]
