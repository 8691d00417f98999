"""solve for scene queries: the expert plays the query closed loop on the agent's own map; every call is kept.

The expert (:func:`pipeline.kinds.scene.policies.expert`) decides from what its prompt shows: the agent's scene
graph, the robot's cell, the rooms searched, the frontiers left, the history; the oracle planner of evaluate knows
the whole map instead. Each of the expert's planner calls is kept with what it saw (that view) and what it decided
(the command and the facts its reasoning states), each room label question with the classes asked about and the
label the labeller row (the prior) gave: make_cot builds and checks each record from these alone. A share of the
queries (``scene.object_map_share``) is played on the flat object map instead (:func:`teacher_graph`). A query the
expert does not finish within the limits is rejected with the reason, never looped on.
"""

from __future__ import annotations

import time
from dataclasses import replace

from pipeline.io import content_hash
from pipeline.kinds.scene.commands import OBJECT_MAP, ORION
from pipeline.kinds.scene.episode import SceneEpisode
from pipeline.kinds.scene.graph import SceneGraph
from pipeline.kinds.scene.policies import SEARCH_RATIO, PlannerView
from pipeline.kinds.scene.schema import Scene
from pipeline.records import Problem, Reason, Rejection, Solution
from pipeline.work import Outcome

TEACHER = "expert"


def play(problem: Problem, scene: Scene, row: str = TEACHER):
    """The row's episode played to its end: (the episode, every call as data)."""
    import random

    episode = SceneEpisode(problem.data, {"scene": scene, "format": "paper"})
    calls = []
    rng = random.Random(0)
    while episode.messages() is not None:
        asked = episode.pending
        view = None if asked is not None else episode.view()
        text = episode.reference_answer(row, rng).output
        if asked is not None:
            calls.append({"kind": "label", "classes": list(asked), "label": episode.last_label})
        else:
            calls.append(
                {
                    "kind": "planner",
                    "view": view_data(view, scene),
                    "command": episode.last_decision.command.text(),
                    "facts": episode.last_decision.facts,
                    "truth": episode.last_truth,
                }
            )
        episode.feed(text)
    return episode, calls


def view_data(view, scene: Scene) -> dict:
    keep = scene.history
    return {
        "query": view.query,
        "graph": view.graph.to_json("node_link"),
        "history": view.history[-keep:] if keep else [],
        "feedback": view.feedback,
        "searched": sorted(view.searched),
        "explored_all": bool(view.explored_all),
        "frontiers": int(view.frontiers),
        "agent": list(view.agent) if view.agent is not None else None,
        "graph_kind": view.graph_kind,
        "search_ratio": float(view.search_ratio),
    }


def view_of(data: dict):
    return PlannerView(
        query=data["query"],
        graph=SceneGraph.from_json(data["graph"]),
        history=list(data["history"]),
        feedback=data["feedback"],
        searched=set(data["searched"]),
        explored_all=data["explored_all"],
        allowed=OBJECT_MAP if data.get("graph_kind") == "objects" else ORION,
        graph_kind=data.get("graph_kind", "rooms"),
        agent=tuple(data["agent"]) if data.get("agent") is not None else None,
        frontiers=int(data.get("frontiers", 0)),
        search_ratio=float(data.get("search_ratio", SEARCH_RATIO)),
    )


def teacher_graph(problem: Problem, scene: Scene) -> str:
    """The map the teacher plays a query on: ``scene.graph``, or for a ``scene.object_map_share`` of the queries
    (drawn by the problem's id) the flat object map, so that one model learns to plan on both (the paper's
    Object-Map-Search is the same planner given a flat map)."""
    if scene.object_map_share > 0 and scene.graph != "objects":
        draw = int(content_hash(["object map share", problem.id])[:8], 16) / 0xFFFFFFFF
        if draw < scene.object_map_share:
            return "objects"
    return scene.graph


def solve_query(problem: Problem, scene: Scene) -> Outcome:
    t0 = time.perf_counter()
    scene = replace(scene, graph=teacher_graph(problem, scene))
    episode, calls = play(problem, scene)
    if not episode.success:
        return Outcome.reject(
            Rejection(
                Reason.UNSOLVED,
                f"the expert did not finish: {episode.score().reason}",
                family=problem.family,
                problem_id=problem.id,
            )
        )
    plan = list(episode.history)
    return Outcome.keep(
        Solution(
            problem.id,
            problem.family,
            problem.split,
            problem.length_bin,
            problem.reference_length,
            "oracle",
            plan,
            len(plan),
            [],
            "scene-expert",
            round(time.perf_counter() - t0, 4),
            data={"calls": calls, "steps": int(episode.robot.steps)},
        )
    )
