"""Synthetic scene-graph search episodes for the report tests: 3 rows x 7 queries, metrics written by hand.

A 9x5 house of two rooms (a kitchen west of col 4, a bedroom east of it, a door at (4, 2)). The counts are
chosen so the expected figures are easy to check: in scenario A, sft succeeds in 3 of 4 episodes with 1, 1, 2, 4
planner calls; frontier_search in 1 of 4; the planner (the oracle) in all.
"""

from __future__ import annotations

from pipeline.records import EvalAnswer

OCCUPANCY = [
    "#########",
    "#..m#...#",
    "#.......#",
    "#.t.#.??#",
    "#########",
]  # 'm', 't' are not occupancy codes: _occupancy() turns them into '#'
TRUE_ROOMS = [{"type": "kitchen", "box": [0, 0, 4, 4]}, {"type": "bedroom", "box": [4, 0, 8, 4]}]
REGIONS = [[[1, 1], [2, 1], [1, 2], [2, 2], [3, 2], [1, 3], [3, 3]], [[5, 1], [6, 1], [7, 1], [5, 2], [6, 2]]]
TRAJECTORY = [[1, 2], [2, 2], [3, 2], [4, 2], [5, 2], [6, 2]]
FRONTIERS = [[6.5, 3.0]]
PROBLEMS = {  # query id -> (scenario, query, kind, target)
    "a1": ("A", "find a mug", "object", "mug"),
    "a2": ("A", "find a table", "object", "table"),
    "a3": ("A", "find a mug", "object", "mug"),
    "a4": ("A", "find a plant", "object", "plant"),
    "b1": ("B", "find a bed", "object", "bed"),
    "b2": ("B", "find a lamp", "object", "lamp"),
    "c1": ("C", "find a bedroom", "room", "bedroom"),
}
# row -> query -> (success, calls, steps, path length, completion tokens, prompt tokens, errors,
#                  objects ARI, connectivity ARI, label accuracy, rooms found)
EPISODES = {
    "planner": {
        "a1": (True, 1, 4, 3, 0, 0, {}, 1.0, 1.0, 1.0, 2),
        "a2": (True, 1, 2, 2, 0, 0, {}, 1.0, 1.0, 1.0, 2),
        "a3": (True, 1, 6, 5, 0, 0, {}, 1.0, 1.0, 1.0, 2),
        "a4": (True, 1, 3, 3, 0, 0, {}, 1.0, 1.0, 1.0, 2),
        "b1": (True, 1, 10, 9, 0, 0, {}, 1.0, 1.0, 1.0, 2),
        "b2": (True, 1, 12, 11, 0, 0, {}, 1.0, 1.0, 1.0, 2),
        "c1": (True, 1, 8, 7, 0, 0, {}, 1.0, 1.0, 1.0, 2),
    },
    "sft": {
        "a1": (True, 1, 5, 4, 20, 200, {}, 1.0, 1.0, 1.0, 1),
        "a2": (True, 1, 3, 3, 20, 220, {}, 1.0, 0.5, 1.0, 1),
        "a3": (True, 2, 9, 8, 40, 400, {"syntax": 1}, 0.5, 0.5, 0.5, 2),
        "a4": (False, 4, 30, 25, 80, 800, {"syntax": 2, "unknown room": 1, "unreachable": 1}, 0.0, 1.0, 0.5, 2),
        "b1": (True, 3, 20, 18, 60, 600, {}, 1.0, 1.0, 1.0, 2),
        "b2": (False, 5, 40, 33, 100, 1000, {"unknown object": 2}, None, None, None, 0),
        "c1": (True, 2, 14, 12, 40, 400, {}, 1.0, 1.0, 1.0, 2),
    },
    "frontier_search": {
        "a1": (True, 2, 8, 7, 0, 0, {}, 1.0, 1.0, None, 1),
        "a2": (False, 6, 40, 35, 0, 0, {}, 1.0, 1.0, None, 2),
        "a3": (False, 6, 40, 36, 0, 0, {}, 1.0, 1.0, None, 2),
        "a4": (False, 6, 40, 37, 0, 0, {}, 1.0, 1.0, None, 2),
        "b1": (False, 6, 40, 38, 0, 0, {}, 1.0, 1.0, None, 2),
        "b2": (True, 3, 25, 22, 0, 0, {}, 1.0, 1.0, None, 2),
        "c1": (False, 6, 40, 39, 0, 0, {}, 1.0, 1.0, None, 2),
    },
}
KINDS = {"planner": ("planner", "plain"), "sft": ("stage", "plain"), "frontier_search": ("planner", "plain")}


def _occupancy() -> list[str]:
    return [r.replace("m", "#").replace("t", "#") for r in OCCUPANCY]


def metrics(model: str, pid: str) -> dict:
    scenario, query, kind, target = PROBLEMS[pid]
    success, calls, steps, path, _, _, errors, obj_ari, con_ari, label_acc, found = EPISODES[model][pid]
    return {
        "scenario": scenario,
        "query": query,
        "query_kind": kind,
        "target": target,
        "success": success,
        "calls": calls,
        "label_calls": found,
        "errors": dict(errors),
        "commands": ["explore_globally()"] * (calls - 1) + ["goto(kitchen-1, mug-1)"],
        "feedback": [],
        "steps": steps,
        "path_length": path,
        "objects_ari": obj_ari,
        "connectivity_ari": con_ari,
        "label_accuracy": label_acc,
        "rooms_found": found,
        "size": [9, 5],
        "occupancy": _occupancy(),
        "regions": [list(r) for r in REGIONS],
        "region_labels": ["kitchen", None],
        "true_rooms": [dict(r) for r in TRUE_ROOMS],
        "frontiers": [list(f) for f in FRONTIERS],
        "trajectory": [list(c) for c in TRAJECTORY],
        "targets": [[3, 1]],
    }


def answer(model: str, pid: str, **override) -> EvalAnswer:
    m = metrics(model, pid)
    m.update(override)
    success, *_ = EPISODES[model][pid]
    _, _, _, _, tokens, prompt, *_ = EPISODES[model][pid]
    kind, baseline = KINDS[model]
    return EvalAnswer(
        plan=[],
        valid=True,
        goal_reached=success,
        success=success,
        goal_fraction=float(success),
        progress_score=float(success),
        goal_progress_score=float(success),
        scored_against="goal",
        first_invalid_step=None,
        reason=None,
        metrics=m,
        problem_id=pid,
        family="scene_house",
        family_split="seen",
        task_type=f"scenario {m['scenario']}",
        length_bin="1-8",
        reference_length=4,
        model=model,
        model_kind=kind,
        baseline=baseline,
        sample=0,
        output="Reasoning: ...\nCommand: explore_globally()",
        tokens=tokens,
        prompt_tokens=prompt,
        finish_reason="stop",
    )


def answers() -> list[EvalAnswer]:
    return [answer(model, pid) for model in EPISODES for pid in PROBLEMS]
