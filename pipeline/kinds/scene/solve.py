"""solve for scene queries: the expert plays the query closed loop on the agent's own map; every call is kept.

The expert (:func:`pipeline.kinds.scene.policies.expert`) reads the agent's scene graph and, to choose which
known room to search, the true house; the oracle planner of evaluate knows the whole map instead. Each of the
expert's planner calls is kept with what it saw (the query, the scene graph as JSON, the command history, the
feedback, the rooms searched) and what it decided (the command and the facts its reasoning states), each room
label question with the classes asked about and the true label: make_cot builds and checks each record from these
alone. A query the expert does not finish within the limits is rejected with the reason, never looped on.
"""

from __future__ import annotations

import time

from pipeline.kinds.scene.episode import SceneEpisode
from pipeline.kinds.scene.graph import SceneGraph
from pipeline.kinds.scene.policies import PlannerView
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
    }


def view_of(data: dict):
    return PlannerView(
        query=data["query"],
        graph=SceneGraph.from_json(data["graph"]),
        history=list(data["history"]),
        feedback=data["feedback"],
        searched=set(data["searched"]),
        explored_all=data["explored_all"],
    )


def solve_query(problem: Problem, scene: Scene) -> Outcome:
    t0 = time.perf_counter()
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
