"""One query played closed loop, OrionNav's Algorithm 1: the planner is called until the task is done.

Every call the episode perceives (:func:`pipeline.kinds.scene.state.perceive`: object map -> rooms -> labels ->
scene graph) and asks the row its next command with the planner prompt (the query, the graph, the rooms searched,
the frontiers left, the command history and the feedback, :mod:`pipeline.kinds.scene.prompts`). The answer is
parsed strictly and checked against the graph (:mod:`pipeline.kinds.scene.commands`); a syntax error, an unknown
room or object, or an unreachable target is the next call's feedback and a counted error, never a crash. A command
that runs (:func:`pipeline.kinds.scene.executor.execute`) and is a ``goto`` is followed by the environment's
ground-truth check of the task: for an object query the object gone to must be a true instance of the target class
(its map cells within a cell of the true object's) and the robot must see that object from within
``scene.visibility`` cells; for a room query the robot must stand in a true room of that type. Otherwise the
feedback is "Task has not been accomplished.". The episode ends on success, ``scene.max_calls`` planner calls or
its step budget (``scene.step_budget`` times the spec's ``oracle_steps`` and a scan, at least ``scene.min_steps``
and at most ``scene.max_steps``). A 360° scan comes first when the graph is empty.

With ``scene.labeler=llm`` a room whose objects have no label yet is a question of its own first (the paper's LLM
labeller: the cluster's object labels and the candidate room types); an answer that names no candidate is a
counted error and the prior's label is used. ``prior`` labels by room-type object frequencies without a call.

The reference rows answer through :meth:`SceneEpisode.reference_answer` (:mod:`pipeline.kinds.scene.policies`):
``planner`` is the oracle with the true map (the whole house mapped and every room truly labelled before its first
call; it goes to the nearest instance), ``expert`` the teacher whose calls make the training records (its own
map, decisions from its prompt alone, labels from the prior labeller), ``frontier_search`` the paper's baseline
(exploration only, no labels; its object map is checked for the target when its time is up), and the controls
``goto_if_seen``, ``random_valid`` (random valid commands, random room labels) and the scripted
``object_map_rule`` (on the flat object map). Each failed episode is given a cause
(:data:`pipeline.kinds.scene.failures.FAILURE_CAUSES`, Fig. 7's categories in our terms).
"""

from __future__ import annotations

import math
import random
from collections import Counter

import numpy as np

import pipeline.kinds.scene.policies as policies
from pipeline.io import content_hash
from pipeline.kinds import Episode, RowAnswer, Score
from pipeline.kinds.scene.answers import answer_text
from pipeline.kinds.scene.commands import OBJECT_MAP, ORION, CommandError, diagnose, parse_answer
from pipeline.kinds.scene.executor import execute
from pipeline.kinds.scene.frontiers import find_frontiers
from pipeline.kinds.scene.labels import label_accuracy, label_answer, label_prompt, prior_label, read_label, true_label
from pipeline.kinds.scene.mapping import UNKNOWN, association_scores
from pipeline.kinds.scene.policies import PlannerView
from pipeline.kinds.scene.prompts import view_prompt
from pipeline.kinds.scene.robot import Robot
from pipeline.kinds.scene.rooms import ari, connectivity_regions, object_regions
from pipeline.kinds.scene.scenarios import room_of, target_cells, target_goals
from pipeline.kinds.scene.state import perceive, region_key
from pipeline.worlds.vocabulary import ROOM_TYPES

NOT_DONE = "Task has not been accomplished."
EXECUTION_FAILED = "execution failed"  # an error counted when the robot could not carry a checked command out
POLICIES = ("expert", "frontier_search", "goto_if_seen", "object_map_rule", "random_valid")
ROW_GRAPH = {"object_map_rule": "objects", "planner": "rooms"}  # the rest plan on scene.graph
SCAN = 4  # env steps of a 360° scan: four quarter turns
NO_LABELS = ("planner", "frontier_search", "object_map_rule")  # rows asked no room label (true rooms, or none)


def candidate_rooms() -> list[str]:
    return list(ROOM_TYPES)


class SceneEpisode(Episode):
    def __init__(self, spec: dict, settings: dict):
        self.spec, self.scene = spec, settings["scene"]
        self.fmt = str(settings.get("format", "paper"))
        self.query = spec["query"]
        seed = int(settings.get("seed", 0))
        self.rng = random.Random(content_hash(["scene episode", seed, spec.get("seed"), self.query]))
        self.robot = Robot(spec, self.scene, seed)
        if self.query["scenario"] == "prebuilt":  # mapped beforehand without the target; then the house changes
            self.robot.prebuilt_map()
            self.robot.apply(spec.get("dynamic") or {})
        oracle = spec.get("oracle_steps")
        # the oracle's steps times the budget, and the 360° scan Algorithm 1 starts with (the oracle has a map)
        budget = self.scene.max_steps if oracle is None else math.ceil(self.scene.step_budget * int(oracle)) + SCAN
        self.max_steps = min(self.scene.max_steps, max(self.scene.min_steps, budget))
        self.robot.limit = self.max_steps
        self.labeler, self.graph_kind = self.scene.labeler, self.scene.graph
        self.labels: dict[tuple[str, ...], str] = {}
        self.history: list[str] = []
        self.feedbacks: list[str | None] = []
        self.feedback: str | None = None
        self.calls = self.label_calls = 0
        self.last_error: str | None = None
        self.errors: Counter = Counter()
        self.searched: set[str] = set()
        self.success = self.over = False
        self.row: str | None = None  # a reference row's name once it answers
        self.pending: tuple[str, ...] | None = None  # the label question asked
        self._state = None
        self.scanned = False
        self.last_label: str | None = None  # what a reference row answered last (solve keeps it)
        self.last_decision = None
        self.last_truth: dict | None = None

    # ---- what the agent knows ------------------------------------------------------------------------------
    def state(self):
        if self._state is None:
            truth = self.spec if self.row == "planner" else None  # the oracle's map has the true rooms
            self._state = perceive(self.robot, self.scene, self.labels, truth)
        return self._state

    def _changed(self) -> None:
        self._state = None

    def _graph_kind(self) -> str:
        return ROW_GRAPH.get(self.row or "", self.graph_kind)

    def _unlabelled(self):
        """The first region whose objects have no label yet (llm labeller), as (key, classes)."""
        if self.labeler != "llm" or self._graph_kind() == "objects" or self.row in NO_LABELS:
            return None  # no labels to ask: a flat object map, the oracle's true rooms, a row that reads none
        for region in self.state().regions:
            key = region_key(region, self.robot.objects)
            if key and key not in self.labels:
                return key
        return None

    def _label_prior(self) -> None:
        """scene.labeler=prior (and the reference rows that are not the oracle): every region labelled by the prior."""
        for region in self.state().regions:
            key = region_key(region, self.robot.objects)
            if key and key not in self.labels:
                self.labels[key] = prior_label(list(key), candidate_rooms())
                self._changed()

    def view(self):
        keep = self.scene.history  # what the prompt shows is all a decision may rest on
        objects = self._graph_kind() == "objects"
        frontiers = len(self._frontiers())
        return PlannerView(
            query=self.query,
            graph=self.state().graph,
            history=self.history[-keep:] if keep else [],
            feedback=self.feedback,
            searched=set(self.searched),
            explored_all=frontiers == 0,
            allowed=OBJECT_MAP if objects else ORION,
            graph_kind=self._graph_kind(),
            agent=tuple(self.robot.agent),
            frontiers=frontiers,
            search_ratio=self.scene.search_ratio,
        )

    def _frontiers(self) -> list:
        return find_frontiers(self.robot.occupancy(), self.robot.agent)

    def target_cells(self) -> list[tuple[int, int]]:
        """The true target object's cells (every instance of its class, the hidden one included); none for rooms."""
        return target_cells(self.spec)

    # ---- the loop -------------------------------------------------------------------------------------------
    def messages(self):
        if self.over:
            return None
        if not self.scanned:
            self.scanned = True
            if not self.robot.objects.instances():
                self.robot.scan()  # Algorithm 1 starts with a 360° scan when the scene graph is empty
                self._changed()
        if self.labeler == "prior" and self.row != "frontier_search":
            self._label_prior()
        key = self._unlabelled()
        if key is not None:
            self.pending = key
            return label_prompt(list(key), candidate_rooms(), self.fmt)
        self.pending = None
        return view_prompt(self.view(), self.fmt, self.scene.graph_style)

    def feed(self, text: str) -> None:
        text = text or ""
        if self.pending is not None:
            self._labelled(text)
            return
        self.calls += 1
        self.feedback, error = self._command(text)
        self.last_error = error
        if error is not None:
            self.errors[error] += 1
        self.feedbacks.append(self.feedback)
        self._changed()
        if self.row == "frontier_search":  # no planner: it explores until no frontier is left, or its time is up
            done = not self._frontiers()
            if done or self.robot.steps >= self.max_steps or error == EXECUTION_FAILED:
                self.over = True  # the map is then checked for the target, if the exploration finished in time
                self.success = done and self.query["kind"] == "object" and self.target_mapped()
            return
        if self.success or self.calls >= self.scene.max_calls or self.robot.steps >= self.max_steps:
            self.over = True

    def _labelled(self, text: str) -> None:
        key, self.pending = self.pending, None
        # asked before a row without rooms (object_map_search) said what it is: no call of that row's
        self.label_calls += self._graph_kind() == "rooms"
        label, _ = read_label(text, candidate_rooms())
        if label is None:
            self.errors["room label"] += 1
            label = prior_label(list(key), candidate_rooms())
        self.labels[key] = label
        self._changed()

    def allowed(self) -> tuple[str, ...]:
        if self._graph_kind() == "objects":
            return ("goto", "search_object", "explore_globally")
        return ("goto", "search_room", "explore_globally")

    def _command(self, text: str) -> tuple[str | None, str | None]:
        """Parse, check and run one answer: (the feedback for the next call, None when the task is done; the error
        counted, None when the command ran)."""
        try:
            _, command = parse_answer(text)
        except CommandError as exc:
            self.history.append("(unparsable)")
            return str(exc), exc.reason
        self.history.append(command.text())
        state = self.state()
        problem = diagnose(command, state.graph, self.allowed())
        if problem is not None:
            return problem[1], problem[0]
        # the object gone to, as the map held it when the planner named it (the walk's frames may change the map)
        named = state.objects.get(command.args[-1]) if command.name == "goto" else None
        named = (named.cls, set(named.cells)) if named is not None else None
        log = execute(command, state, self.robot, self.rng)
        self._changed()
        if log is not None:  # the robot's log: no path, a blocked door, ...
            return log, EXECUTION_FAILED
        if command.name in ("search_room", "search_object"):
            self.searched.add(command.args[0])
        if command.name == "goto" and self._reached(named):
            self.success = True
            return None, None
        return NOT_DONE, None

    def _true_cells(self, cells) -> list[tuple[int, int]]:
        """The true target cells a map instance's cells stand for (within a cell of theirs)."""
        cells = [tuple(c) for c in cells]
        return [t for t in self.target_cells() if any(max(abs(t[0] - c[0]), abs(t[1] - c[1])) <= 1 for c in cells)]

    def _reached(self, named: tuple[str, set] | None) -> bool:
        """The task's ground-truth check after a goto (the module's docstring); ``named``: the (class, cells) of the
        map object the goto named (None: a room)."""
        if self.query["kind"] == "room":
            return self.robot.target_visible(self.query, self.scene.visibility)
        if named is None or named[0] != self.query["target"]:
            return False
        return any(self.robot.sees(t, self.scene.visibility) for t in self._true_cells(named[1]))

    def target_mapped(self) -> bool:
        """Whether the object map holds a true instance of the target (Frontier-Search's check afterwards)."""
        return any(i.cls == self.query["target"] and self._true_cells(i.cells) for i in self.robot.objects.instances())

    # ---- the reference rows -------------------------------------------------------------------------------
    def truth(self) -> dict:
        """What the teacher and the oracle may read of the true house (policies.py documents each key)."""
        q = self.query
        if q["kind"] == "room":
            target_rooms = [int(r["id"]) for r in self.spec["rooms"] if r["type"] == q["target"]]
        else:
            target_rooms = sorted({room_of(self.spec, c) for c in self.target_cells()} - {None})
        state = self.state()
        room_of_region = {}
        for rid in state.graph.rooms():
            region = state.regions[state.graph.region_index(rid)]
            votes = Counter(room_of(self.spec, c) for c in region.cells)
            votes.pop(None, None)
            room_of_region[rid] = votes.most_common(1)[0][0] if votes else None
        return {
            "target_rooms": target_rooms,
            "room_of_region": room_of_region,
            "full_graph": state.graph,
            "distance": self._distances(state) if self.row == "planner" else {},  # only the oracle reads it
            "rng": self.rng,
        }

    def _distances(self, state) -> dict[str, int]:
        """{target instance id: moves from the agent to a free cell next to it} on the robot's map (the oracle's is
        the true one)."""
        import networkx as nx

        from pipeline.kinds.scene.navigation import approach_cells, free_graph

        occ = self.robot.occupancy()
        lengths = nx.single_source_shortest_path_length(free_graph(occ, self.robot.agent), self.robot.agent)
        out = {}
        for node in state.graph.find(self.query["target"]) if self.query["kind"] == "object" else []:
            instance = state.objects.get(node)
            reach = [lengths[c] for c in approach_cells(occ, instance.cells) if c in lengths] if instance else []
            if reach:
                out[node] = min(reach)
        return out

    def reference_answer(self, row: str, rng):
        if self.row is None:
            self.row = row
            if row == "planner":  # the oracle knows the true map: the whole house mapped, rooms truly labelled
                self.robot.prebuilt_map()
                self._changed()
        if self.pending is not None:  # a label question: the oracle and the teacher answer the truth
            label = None
            # (the oracle's map was completed after the question was asked: its region may be gone, then the prior)
            region = next((r for r in self.state().regions if region_key(r, self.robot.objects) == self.pending), None)
            if row == "planner" and region is not None:  # the others label as the labeller row (the prior) would
                label = true_label(region, self.robot.objects.instances(), self.spec)
            elif row == "random_valid":
                label = self.rng.choice(candidate_rooms())
            self.last_label = label or prior_label(list(self.pending), candidate_rooms())
            return RowAnswer(label_answer(self.last_label, self.fmt), "stop")
        if row != "planner" and row not in POLICIES:
            return None
        view, truth = self.view(), self.truth()
        decision = policies.oracle(view, truth) if row == "planner" else getattr(policies, row)(view, truth)
        self.last_decision = decision
        self.last_truth = {k: v for k, v in truth.items() if k not in ("full_graph", "rng")}
        return RowAnswer(answer_text(decision, self.fmt), "stop")

    # ---- the score -------------------------------------------------------------------------------------------
    def mapping_scores(self) -> dict:
        instances = self.robot.objects.instances()
        rooms = self.scene.rooms
        out = {"objects_ari": None, "connectivity_ari": None, "label_accuracy": None}
        known = {(int(c), int(r)) for r, c in zip(*np.nonzero(self.robot.occupancy() != UNKNOWN), strict=False)}
        out.update(association_scores(instances, self.spec, known))
        if len(instances) >= 2:
            by_objects = object_regions(instances, eps=rooms.eps, min_samples=rooms.min_samples)
            by_doors = connectivity_regions(self.robot.occupancy(), self.robot.doors(), instances)
            out["objects_ari"] = round(float(ari(by_objects, instances, self.spec)), 4)
            out["connectivity_ari"] = round(float(ari(by_doors, instances, self.spec)), 4)
        state = self.state()
        pairs = [
            (label, true_label(region, instances, self.spec))
            for label, region in zip(state.labels, state.regions, strict=False)
        ]
        pairs = [(p, t) for p, t in pairs if t is not None and p != "room"]
        if pairs and self._graph_kind() == "rooms":
            out["label_accuracy"] = round(float(label_accuracy(pairs)), 4)
        # The rule-based prior on the same rooms: the baseline the labels are compared with.
        prior = [
            (prior_label(list(region_key(region, self.robot.objects)), candidate_rooms()), t)
            for region in state.regions
            if region_key(region, self.robot.objects) and (t := true_label(region, instances, self.spec)) is not None
        ]
        out["prior_label_accuracy"] = round(float(label_accuracy(prior)), 4) if prior else None
        return out

    def failure_cause(self) -> str:
        """Why the episode failed (a key of :data:`pipeline.kinds.scene.failures.FAILURE_CAUSES`), read from the end
        state."""
        if self.row == "frontier_search" and self.query["kind"] == "room":
            return "no labels"
        last = self.feedbacks[-1] if self.feedbacks else None
        ran_out = "step budget" in (last or "")  # the budget, not the way, ended the last command
        if self.last_error == EXECUTION_FAILED and not ran_out and not self.history[-1].startswith("explore"):
            return "navigation"
        if self.query["kind"] == "room":
            if self.state().graph.rooms_labelled(self.query["target"]):
                return "planner"
            # the target rooms' interior cells: the room query's goals
            return "labelling" if target_goals(self.spec) & self.robot.viewed else "exploration"
        if self.target_mapped():
            return "unfinished" if self.row == "frontier_search" else "planner"
        return "perception" if set(self.target_cells()) & self.robot.viewed else "exploration"

    def score(self) -> Score:
        r = self.robot
        state = self.state()
        if self.success:
            reason = None
        elif self.row == "frontier_search" and self.query["kind"] == "room":
            reason = "Frontier-Search has no room labels to answer a room query"
        elif r.steps >= self.max_steps:
            reason = f"out of env steps ({r.steps} of a budget of {self.max_steps})"
        elif self.calls >= self.scene.max_calls:
            reason = f"not found in {self.calls} planner calls"
        else:
            reason = "the episode ended before the task was done"
        shortest = self.spec.get("shortest")
        spl = 0.0
        if self.success and shortest is not None:
            spl = float(shortest) / max(int(r.path_length), int(shortest), 1)
        t = self.scene.time
        seconds = (self.calls + self.label_calls) * t.call_s + r.path_length * t.move_s
        seconds += (r.steps - r.path_length) * t.turn_s
        occ = r.occupancy()
        chars = {-1: "?", 0: ".", 1: "#"}
        metrics = {
            "scenario": self.query["scenario"],
            "query": self.query["instruction"],
            "query_kind": self.query["kind"],
            "target": self.query["target"],
            "success": bool(self.success),
            "calls": self.calls,
            "label_calls": self.label_calls,
            "errors": dict(self.errors),
            "commands": list(self.history),
            "feedback": list(self.feedbacks),
            "steps": int(r.steps),
            "step_budget": int(self.max_steps),
            "path_length": int(r.path_length),
            "shortest": shortest,
            "oracle_steps": self.spec.get("oracle_steps"),
            "spl": round(spl, 4),
            "minutes": round(seconds / 60.0, 3),
            "failure_cause": None if self.success else self.failure_cause(),
            "rooms_found": len(state.regions),
            **self.mapping_scores(),
            "size": list(self.spec["size"]),
            "occupancy": ["".join(chars[int(v)] for v in row) for row in occ],
            "regions": [sorted([list(c) for c in reg.cells]) for reg in state.regions],
            "region_labels": list(state.labels),
            "true_rooms": [{"type": x["type"], "box": list(x["box"])} for x in self.spec["rooms"]],
            "frontiers": [[round(f.centroid[0], 1), round(f.centroid[1], 1)] for f in r.frontiers],
            "trajectory": [list(c) for c in r.trajectory],
            "targets": [list(c) for c in self.target_cells()],
            "split": self.spec.get("layout_split"),
        }
        done = 1.0 if self.success else 0.0
        return Score(
            plan=list(self.history),
            valid=not self.errors,
            goal_reached=self.success,
            success=self.success,
            goal_fraction=done,
            progress_score=done,
            goal_progress_score=done,
            scored_against="goal",
            first_invalid_step=next((i for i, f in enumerate(self.feedbacks) if f not in (None, NOT_DONE)), None),
            reason=reason,
            metrics=metrics,
        )
