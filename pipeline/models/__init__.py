"""Models that are not a stage's own code: the tiny random model, model folders, and the run's base model.

``tiny`` builds the tiny model offline; ``folder`` checks a model folder and fingerprints it
without reading weights; ``base`` is what the base_model stage records and how readers find it.
"""

from pipeline.models.tiny import build_tiny_model

__all__ = ["build_tiny_model"]
