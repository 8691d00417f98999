"""The grid navigation kind's config schema: its own group ``grid`` (conf/grid/default.yaml) and its key in the
report group (``report.grid_episodes``), registered by the kind (:mod:`pipeline.kinds.grid`)."""

from __future__ import annotations

from dataclasses import dataclass, field

from pipeline.schema.fields import choices, odd_view, rule
from pipeline.schema.perception import Noise  # grid.perception=noisy: the shared rates, per object cell in view

BoardMap = choices("BoardMap", ("explored", "full"))
Keep = choices("Keep", ("relevant", "all"))
Part = choices("Part", ("extraction", "direction", "prediction", "selection"))
Subgoals = choices("Subgoals", ("truth", "model"))
Unexplored = choices("Unexplored", ("all", "edge", "none"))
PerceptionKind = choices("PerceptionKind", ("gt", "noisy"))


@dataclass
class Board:
    scale: int = field(metadata=rule(min=1))
    dilation: int = field(metadata=rule(min=0))
    map: BoardMap
    keep: Keep


@dataclass
class Rules:
    max_steps: int = field(metadata=rule(min=1))
    max_failures: int = field(metadata=rule(min=1))
    history: int = field(metadata=rule(min=0))


@dataclass
class Grid:
    look_around: bool  # a full turn in place before the first turn
    view_size: int = field(metadata=rule(min=3, check=odd_view))
    board: Board
    rules: Rules
    parts: list[Part]
    unexplored: Unexplored  # the unexplored cells the prompt lists: all, those next to the known floor, none
    decomposition: bool
    subgoals: Subgoals
    perception: PerceptionKind  # gt (MiniGrid's own view) | noisy (missed, confused and ghost objects)
    noise: Noise


@dataclass
class GridReport:
    """The grid kind's keys in the report group (conf/report/default.yaml)."""

    grid_episodes: int = field(metadata=rule(min=0))  # grid episodes drawn (pipeline.kinds.grid.report_plot)
