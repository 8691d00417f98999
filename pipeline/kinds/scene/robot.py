"""The robot of the scene kind: a MiniGrid agent with its own maps, A* navigation and frontier exploration.

OrionNav's "Safe Robot Controller" (§IV-C) on the shared MiniGrid houses. The env is the spec's
(:func:`pipeline.worlds.houses.make_env`); every observation (each turn and each step) updates the agent's
:class:`~pipeline.worlds.semantic_map.SemanticMap` (scale 1) and the scene kind's
:class:`~pipeline.kinds.scene.mapping.ObjectMap`, from the egocentric view only. Navigation is A* on the
map's occupancy (:mod:`navigation`), replanned whenever a newly seen cell blocks the rest of the path;
a closed door on the way is toggled open (a quadruped pushes it), a locked one is a wall. Exploration is
frontier-based (:mod:`frontiers`) for a time box in env steps. Every MiniGrid action is one env step
(``steps``: turns, toggles and moves); ``path_length`` counts the cells moved.

``scene``: the run's ``scene`` config (conf/scene, typed: :class:`pipeline.kinds.scene.schema.Scene`); the robot
reads ``view_size`` (MiniGrid's ``agent_view_size``), ``explore_steps`` (explore_globally()'s time box in env
steps), ``frontier_score`` and ``alpha`` (the frontier rule, :data:`frontiers.SCORES`), ``visibility`` (the
ground-truth check's radius in cells, :meth:`Robot.target_visible`) and ``mapping.eps`` (the ObjectMap's DBSCAN
eps by size class); ``seed``: the exploration's random goals when no ``rng`` is given.

Scenario prebuilt: the spec's ``dynamic.hidden`` object is not in the house at the start (scenarios.py leaves it
out of ``house.objects``); :meth:`prebuilt_map` maps the whole house as it is, :meth:`apply` then places
the object and locks ``dynamic.lock_door``, so the map is stale until the agent sees those cells again.
"""

from __future__ import annotations

import random
from collections.abc import Callable
from dataclasses import asdict

import numpy as np

from pipeline.kinds.scene.frontiers import Blacklist, choose, find_frontiers, random_free_goal
from pipeline.kinds.scene.mapping import (
    FREE,
    UNKNOWN,
    Detection,
    ObjectMap,
    detections,
    door_mask,
    free_view_cells,
    occupancy,
    size_class,
    view_cells,
)
from pipeline.kinds.scene.navigation import approach_cells, astar, free_graph
from pipeline.kinds.scene.schema import Scene
from pipeline.worlds import vocabulary as vocab
from pipeline.worlds.board import OBSTACLE_NAME
from pipeline.worlds.houses import make_env
from pipeline.worlds.moves import face
from pipeline.worlds.perception import noisy_detections
from pipeline.worlds.semantic_map import SemanticMap, full_map, name_of, object_name

Cell = tuple[int, int]  # MiniGrid's (col, row)
_ARRIVED, _STOPPED, _TIMEOUT = "arrived", "stopped", "time box over"


def _line(a: Cell, b: Cell) -> list[Cell]:
    """The cells strictly between two cells on Bresenham's line (what a sight line from ``a`` to ``b`` crosses)."""
    (x0, y0), (x1, y1) = a, b
    dx, dy = abs(x1 - x0), -abs(y1 - y0)
    sx, sy = (1 if x1 > x0 else -1), (1 if y1 > y0 else -1)
    err, out = dx + dy, []
    while (x0, y0) != (x1, y1):
        e2 = 2 * err
        if e2 >= dy:
            err += dy
            x0 += sx
        if e2 <= dx:
            err += dx
            y0 += sy
        out.append((x0, y0))
    return out[:-1]


class Robot:
    """One agent in one house (see the module's docstring for ``scene`` and ``seed``)."""

    def __init__(self, spec: dict, scene: Scene, seed: int = 0):
        self.spec, self.scene = spec, scene
        self.view_size = scene.view_size
        self.env = make_env(spec, agent_view_size=self.view_size)
        self.grid_env = self.env.unwrapped
        house = spec.get("seed")  # the layout's seed resets the env; ``seed`` (the episode's) draws the robot's own
        obs, _ = self.env.reset(seed=house if isinstance(house, int) and house >= 0 else None)
        self.smap = SemanticMap(self.grid_env.width, self.grid_env.height, 1)
        self.objects = ObjectMap(asdict(scene.mapping.eps), forget_after=scene.mapping.forget_after)
        self.steps = 0  # env steps: every MiniGrid action
        self.path_length = 0  # cells moved
        self.trajectory: list[Cell] = [self.agent]
        self.frontiers: list = []  # the frontiers last computed by explore()
        self.blacklist = Blacklist()
        self.rng = random.Random(f"explore/{seed}/{house}")
        # scene.perception=noisy: the object map is built from a noisy detector's frames (its own seeded draws).
        self.noise_rng = random.Random(f"perception/{seed}/{house}") if scene.perception == "noisy" else None
        self.classes = sorted({*vocab.FURNITURE, *vocab.SMALL_OBJECTS})
        self.limit: int | None = None  # the episode's step budget: no action runs past it (None: no limit)
        self.viewed: set[Cell] = set()  # every cell a frame has shown (what a failure's cause is read from)
        self._occ: np.ndarray | None = None
        self._observe(obs)

    # ---- what the robot knows ----------------------------------------------------------------------------
    @property
    def agent(self) -> Cell:
        pos = self.grid_env.agent_pos
        return int(pos[0]), int(pos[1])

    @property
    def blacklisted(self) -> int:
        """Frontiers blacklisted so far (no path found to them)."""
        return len(self.blacklist)

    def map_changed(self) -> None:
        """Drop what was derived from the semantic map: call after writing into ``smap`` directly."""
        self._occ = None

    def occupancy(self) -> np.ndarray:
        """The map's occupancy grid ``[row, col]`` (mapping.occupancy of the semantic map; cached per observation)."""
        if self._occ is None:
            self._occ = occupancy(self.smap)
        return self._occ

    def doors(self) -> np.ndarray:
        """The map's door cells ``[row, col]`` (any state)."""
        return door_mask(self.smap)

    def _observe(self, obs) -> None:
        image, pos, heading = obs["image"], self.grid_env.agent_pos, self.grid_env.agent_dir
        self.smap.update(image, pos, heading, self.view_size)
        seen = view_cells(image, pos, heading, self.view_size, size=(self.grid_env.width, self.grid_env.height))
        self.viewed.update((int(c), int(r)) for c, r in seen)
        found = detections(image, pos, heading, self.view_size)
        if self.noise_rng is not None:
            free = free_view_cells(image, pos, heading, self.view_size)
            agent = (int(pos[0]), int(pos[1]))
            found = noisy_detections(
                found,
                free,
                agent,
                self.view_size - 1,
                self.scene.noise,
                self.classes,
                size_class,
                self.noise_rng,
                Detection,
            )
        self.objects.observe(found, seen, self.steps)
        self._occ = None

    def _capped(self, end: int | None) -> int | None:
        """An env step limit, capped at the episode's budget ``limit``."""
        if self.limit is None:
            return end
        return self.limit if end is None else min(end, self.limit)

    def _act(self, action) -> None:
        obs, *_ = self.env.step(action)  # MiniGrid's own terminated/truncated are not the episode's end
        self.steps += 1
        self._observe(obs)

    def _class_at(self, cell: Cell) -> str | None:
        """The semantic map's class at a cell (None: floor, unseen, or an obstacle)."""
        r, c = cell[1], cell[0]
        for i, name in enumerate(self.smap.classes):
            if self.smap.channels[i, r, c]:
                return name
        return None

    # ---- moving ------------------------------------------------------------------------------------------
    def scan(self, limit: int | None = None, stop: Callable[[], bool] | None = None) -> None:
        """A 360° scan: four quarter turns, each observed (fewer when the env step ``limit`` comes first or
        ``stop()`` turns true)."""
        from minigrid.core.actions import Actions

        limit = self._capped(limit)
        for _ in range(4):
            if (limit is not None and self.steps >= limit) or (stop is not None and stop()):
                return
            self._act(Actions.left)

    def _step_to(self, cell: Cell, limit: int | None = None) -> str:
        """Move onto a 4-neighbour: face it (observing each turn), toggle it when the map shows a closed door, step.
        "moved"; "blocked" when the cell turns out blocked (seen occupied on the way, or the env refused the move);
        _TIMEOUT when the env step ``limit`` came first."""
        from minigrid.core.actions import Actions

        def act(action) -> bool:
            if limit is not None and self.steps >= limit:
                return False
            self._act(action)
            return True

        here = self.agent
        # moves.face works on board cells (row, col): only the differences matter
        for action in face(self.grid_env.agent_dir, (here[1], here[0]), (cell[1], cell[0])):
            if not act(action):
                return _TIMEOUT
        if self.occupancy()[cell[1], cell[0]] != FREE:
            return "blocked"
        name = self._class_at(cell)
        if name is not None and name.endswith("closed door"):
            if not act(Actions.toggle):
                return _TIMEOUT
            if self.occupancy()[cell[1], cell[0]] != FREE or not (self._class_at(cell) or "").endswith("open door"):
                return "blocked"
        if not act(Actions.forward):
            return _TIMEOUT
        if self.agent != cell:
            return "blocked"
        self.path_length += 1
        self.trajectory.append(cell)
        return "moved"

    def _follow(self, path: list[Cell], stop: Callable[[], bool] | None, limit: int | None) -> str | None:
        """Walk a path from the agent's cell: _ARRIVED, _STOPPED, _TIMEOUT, or None when it got blocked."""

        if not path or path[0] != self.agent:
            raise ValueError(f"a path starts at the agent's cell {list(self.agent)}, got {path[:1]}")
        for k, cell in enumerate(path[1:], start=1):
            if stop is not None and stop():
                return _STOPPED
            if limit is not None and self.steps >= limit:
                return _TIMEOUT
            occ = self.occupancy()
            if any(occ[c[1], c[0]] != FREE for c in path[k:]):
                return None  # a newly seen cell blocks the rest of the path
            moved = self._step_to(cell, limit)
            if moved != "moved":
                return _TIMEOUT if moved == _TIMEOUT else None
        return _ARRIVED

    def _travel(
        self, goals: set[Cell], label: str, stop=None, limit: int | None = None, path: list[Cell] | None = None
    ) -> tuple[str, str | None]:
        """Go to any of ``goals``, replanning when blocked: (status, log line or None)."""
        goals = {(int(c), int(r)) for c, r in goals}
        for _ in range(4 * self.grid_env.width * self.grid_env.height):  # each replan follows a newly seen blocker
            if self.agent in goals:
                return _ARRIVED, None
            if path is None:
                path = astar(self.occupancy(), self.agent, goals)
            if path is None:
                return "no path", f"no path to {label}"
            status = self._follow(path, stop, limit)
            if status is not None:
                return status, None
            path = None
        return "no path", f"no path to {label}: the way kept being blocked"

    def walk(self, path: list[Cell]) -> str | None:
        """Walk a path (from the agent's cell), replanning to its last cell when a newly seen cell blocks it; None
        when the agent got there, else the log line."""
        path = [(int(c), int(r)) for c, r in path]
        if not path:
            return "no path to walk: the path is empty"
        end = path[-1]
        return self._travel({end}, f"cell {list(end)}", path=path)[1]

    def goto(self, goals, label: str | None = None, max_steps: int | None = None) -> str | None:
        """Go to any of ``goals`` (cells) by A* on the map; None when arrived, else the log line ("no path to ...").
        ``max_steps``: give up after that many env steps ("did not reach ... within N steps")."""
        goals = {(int(c), int(r)) for c, r in goals}
        label = label or (
            "the cells " + ", ".join(str(list(c)) for c in sorted(goals)[:4]) + (" ..." if len(goals) > 4 else "")
        )
        if not goals:
            return f"no path to {label}: no cell to go to"
        limit = self._capped(None if max_steps is None else self.steps + int(max_steps))
        status, log = self._travel(goals, label, limit=limit)
        if status == _TIMEOUT:
            if max_steps is None:
                return f"did not reach {label}: the step budget ({self.limit}) ran out"
            return f"did not reach {label} within {max_steps} steps"
        return log

    def reachable(self, occ: np.ndarray | None = None) -> set[Cell]:
        """The free cells of the map (``occ``, default the occupancy) connected to the agent's."""
        import networkx as nx

        occ = self.occupancy() if occ is None else occ
        return set(nx.node_connected_component(free_graph(occ, self.agent), self.agent))

    def explore(
        self, budget_steps: int | None = None, rng: random.Random | None = None, until: Callable[[], bool] | None = None
    ) -> str | None:
        """Frontier exploration for a time box of ``budget_steps`` env steps (default ``explore_steps``).

        Each round: find the frontiers, choose one by the score rule (blacklisted ones skipped), A* to a free cell
        next to it, walk, and scan 360° on arrival; the walk ends early once the frontier's cells are all seen
        (its information is in: the next choice is made from there). A frontier with no path is blacklisted;
        with no frontier left, a random goal in the explored free space reachable from the agent (the paper's
        change to m-explore). ``until()`` true ends it early (the Frontier-Search baseline: the target seen); it is
        asked before every move and every scan turn.
        None when the time box ran; a log line when there was nothing at all to do."""
        rng = rng or self.rng
        budget = self.scene.explore_steps if budget_steps is None else int(budget_steps)
        end = self._capped(self.steps + budget)
        rule, alpha = self.scene.frontier_score, self.scene.alpha
        idle = 0  # rounds without an env step (blacklisting): bounded, so a map with nothing to do returns
        while self.steps < end and idle < 1000:
            if until is not None and until():
                return None
            before = self.steps
            occ = self.occupancy()
            self.frontiers = find_frontiers(occ, self.agent)
            frontier = choose(self.frontiers, rule, alpha, self.blacklist)
            if frontier is None:
                goal = random_free_goal(occ, self.reachable(occ), rng, exclude={self.agent})
                if goal is None:
                    return "nothing to explore (no frontier left and no free cell to go to)"
                self._travel({goal}, f"cell {list(goal)}", stop=until, limit=end)
            else:
                cells = list(frontier.cells)

                def revealed(cells=cells) -> bool:
                    o = self.occupancy()
                    return (until is not None and until()) or all(o[r, c] != UNKNOWN for c, r in cells)

                status, _ = self._travel(approach_cells(occ, frontier.cells), "frontier", stop=revealed, limit=end)
                if status == "no path":
                    self.blacklist.add(frontier)
                elif status == _ARRIVED:
                    self.scan(limit=end, stop=until)
            idle = idle + 1 if self.steps == before else 0
        return None

    # ---- the pre-built map -------------------------------------------------------------------------------
    def prebuilt_map(self) -> None:
        """Map the whole house from the full grid as it is now (scenario prebuilt's map made before the task, the
        oracle's true map): the semantic map becomes the full map and a fresh ObjectMap holds every object cell as
        detected (what a noisy first frame made up is gone)."""
        grid = self.grid_env.grid
        self.smap = full_map(self.grid_env, 1)
        self.objects = ObjectMap(asdict(self.scene.mapping.eps), forget_after=self.scene.mapping.forget_after)
        codes = grid.encode()  # [col, row, 3]
        dets, seen = [], set()
        for col in range(grid.width):
            for row in range(grid.height):
                seen.add((col, row))
                name = name_of(tuple(int(v) for v in codes[col, row]))
                if name is not None and name != OBSTACLE_NAME and not name.endswith(" door"):
                    dets.append(Detection(name, (col, row)))
        self.objects.observe(dets, seen, self.steps)
        self._occ = None

    def apply(self, dynamic: dict | None = None) -> None:
        """Change the house after mapping (scenario prebuilt): place ``dynamic["hidden"]`` ({"type", "color",
        "pos"}) and lock the door at ``dynamic["lock_door"]``; nothing is observed, so the map is stale until seen.
        ``dynamic`` defaults to the spec's."""
        from pipeline.worlds.objects import make_object

        dynamic = (self.spec.get("dynamic") or {}) if dynamic is None else dynamic
        grid = self.grid_env.grid
        hidden = dynamic.get("hidden")
        if hidden:
            try:
                col, row = (int(v) for v in hidden["pos"])
                obj = make_object(hidden["type"], hidden["color"])
            except (KeyError, TypeError, ValueError) as e:
                raise ValueError(f"dynamic.hidden {hidden!r}: expected {{type, color, pos: [col, row]}} ({e})") from e
            if (col, row) == self.agent or grid.get(col, row) is not None:
                raise ValueError(f"dynamic.hidden at {[col, row]}: the cell is not empty floor")
            grid.set(col, row, obj)
        door = dynamic.get("lock_door")
        if door:
            col, row = (int(v) for v in door)
            obj = grid.get(col, row)
            if obj is None or obj.type != "door":
                raise ValueError(f"dynamic.lock_door {list(door)}: no door in that cell")
            if (col, row) == self.agent:
                raise ValueError(f"dynamic.lock_door {list(door)}: the agent stands in that door")
            obj.is_open, obj.is_locked = False, True

    # ---- the environment's ground truth --------------------------------------------------------------------
    def target_visible(self, query: dict, radius: int | None = None) -> bool:
        """Whether the task is done here, by the env's full state (the paper's visual agent): an object of the target
        class within ``radius`` cells (Chebyshev; default ``visibility``) with a clear sight line (no wall or closed
        door between), or for a room query the agent inside a true room of that type."""
        target = query["target"]
        col, row = self.agent
        if query.get("kind") == "room":
            return any(
                r["type"] == target and r["box"][0] < col < r["box"][2] and r["box"][1] < row < r["box"][3]
                for r in self.spec["rooms"]
            )
        radius = self.scene.visibility if radius is None else int(radius)
        grid = self.grid_env.grid
        for c in range(max(0, col - radius), min(grid.width, col + radius + 1)):
            for r in range(max(0, row - radius), min(grid.height, row + radius + 1)):
                if object_name(grid.get(c, r)) == target and self.sees((c, r), radius):
                    return True
        return False

    def sees(self, cell: Cell, radius: int | None = None) -> bool:
        """Whether ``cell`` is within ``radius`` cells of the agent (Chebyshev; default ``visibility``) with a clear
        sight line (no wall or closed door between), by the env's full state."""
        radius = self.scene.visibility if radius is None else int(radius)
        here, grid = self.agent, self.grid_env.grid
        if max(abs(cell[0] - here[0]), abs(cell[1] - here[1])) > radius:
            return False
        return all(grid.get(*p) is None or grid.get(*p).see_behind() for p in _line(here, tuple(cell)))
