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
    forget_after: int = field(metadata=rule(min=1))  # frames in a row without it before a mapped cell is dropped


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
class TimeModel:
    """What an episode would take on a robot (ours, for Fig. 12's minutes): seconds per planner call, per cell
    moved and per other env step (a quarter turn or a door push)."""

    call_s: float = field(metadata=rule(min=0.0))
    move_s: float = field(metadata=rule(min=0.0))
    turn_s: float = field(metadata=rule(min=0.0))


@dataclass
class Scene:
    view_size: int = field(metadata=rule(min=3, check=odd_view))
    mapping: Mapping
    rooms: Rooms
    labeler: Labeler
    graph: GraphKind
    object_map_share: float = probability()  # the training queries the teacher plays on the flat object map
    graph_style: GraphStyle
    explore_steps: int = field(metadata=rule(min=1))
    frontier_score: FrontierScore
    alpha: float = field(metadata=rule(min=0.0))
    visibility: int = field(metadata=rule(min=0))
    max_calls: int = field(metadata=rule(min=1))
    max_steps: int = field(metadata=rule(min=1))
    step_budget: float = field(metadata=rule(min=1.0))  # env steps per query: this many times the oracle's
    min_steps: int = field(metadata=rule(min=1))  # ... but at least this many
    search_ratio: float = field(metadata=rule(min=0.0))  # the expert searches a room this much likelier than average
    history: int = field(metadata=rule(min=0))
    perception: ScenePerception  # gt (every visible object cell, its true class) | noisy (a detector's errors)
    noise: SceneNoise
    time: TimeModel


@dataclass
class SceneReport:
    """The scene kind's keys in the report group (conf/report/default.yaml)."""

    scene_episodes: int = field(metadata=rule(min=0))  # scene episodes drawn (pipeline.kinds.scene.report_plot)
