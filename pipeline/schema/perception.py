"""The perception noise rates both embodied kinds share (pipeline/worlds/perception.py): chances per object seen,
per frame. A kind's own block extends them (conf/grid ``noise``; conf/scene ``noise`` adds its own rates)."""

from __future__ import annotations

from dataclasses import dataclass

from pipeline.schema.fields import probability


@dataclass
class Noise:
    miss_near: float = probability()  # missed next to the agent ...
    miss_far: float = probability()  # ... growing linearly to this at the view's edge
    confusion: float = probability()  # seen as another class
    false_positive: float = probability()  # a free cell in view shows an object that is not there
