"""The scene-graph object search kind's config schema: its own group ``scene`` (conf/scene/default.yaml) and its
key in the report group (``report.scene_episodes``), registered by the kind (:mod:`pipeline.kinds.scene`)."""

from __future__ import annotations

from dataclasses import dataclass, field

from pipeline.schema.fields import choices, odd_view, probability, rule
from pipeline.schema.perception import Noise

RoomMethod = choices("RoomMethod", ("objects", "connectivity"))
Labeler = choices("Labeler", ("llm", "prior"))
GraphKind = choices("GraphKind", ("rooms", "objects"))
GraphStyle = choices("GraphStyle", ("nested", "node_link"))
FrontierScore = choices("FrontierScore", ("intent", "printed", "mexplore"))
ScenePerception = choices("ScenePerception", ("gt", "noisy"))


@dataclass
class Eps:
    large: float = field(metadata=rule(min=0.01))
    small: float = field(metadata=rule(min=0.01))
    other: float = field(metadata=rule(min=0.01))


@dataclass
class Mapping:
    eps: Eps


@dataclass
class Rooms:
    method: RoomMethod
    eps: float = field(metadata=rule(min=0.01))
    min_samples: int = field(metadata=rule(min=1))


@dataclass
class SceneNoise(Noise):
    """scene.perception=noisy's detector (pipeline.worlds.perception.noisy_detections): the shared rates, per
    detection, and the scene kind's own."""

    small_miss: float = probability()  # added for small objects
    jitter: float = probability()  # moved to a neighbouring free cell


@dataclass
class Scene:
    view_size: int = field(metadata=rule(min=3, check=odd_view))
    mapping: Mapping
    rooms: Rooms
    labeler: Labeler
    graph: GraphKind
    graph_style: GraphStyle
    explore_steps: int = field(metadata=rule(min=1))
    frontier_score: FrontierScore
    alpha: float = field(metadata=rule(min=0.0))
    visibility: int = field(metadata=rule(min=0))
    max_calls: int = field(metadata=rule(min=1))
    max_steps: int = field(metadata=rule(min=1))
    history: int = field(metadata=rule(min=0))
    perception: ScenePerception  # gt (every visible object cell, its true class) | noisy (a detector's errors)
    noise: SceneNoise


@dataclass
class SceneReport:
    """The scene kind's keys in the report group (conf/report/default.yaml)."""

    scene_episodes: int = field(metadata=rule(min=0))  # scene episodes drawn (pipeline.kinds.scene.report_plot)
