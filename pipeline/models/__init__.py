"""Model helpers that are not a stage: today, a tiny random model for tests and smoke runs."""

from pipeline.models.tiny import build_tiny_model

__all__ = ["build_tiny_model"]
