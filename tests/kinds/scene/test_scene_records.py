"""make_cot for scene queries: one checked row a call, a false claim rejected, the plan style, preference pairs."""

from __future__ import annotations

import copy

from kinds.scene.small_houses import SMALL

from pipeline.kinds.groups import group_config
from pipeline.kinds.scene.records import preference_pairs, turn_records
from pipeline.kinds.scene.scenarios import make_scene_episode
from pipeline.kinds.scene.solve import solve_query
from pipeline.records import CotRecord, Problem

SCENE = group_config("scene")


def _problem(seed=1, scenario="B"):
    spec = make_scene_episode(seed, 14, scenario, **SMALL)
    return Problem(
        id=f"p{seed}{scenario}",
        family="scene_house",
        family_split="seen",
        split="train",
        task_kind="scene",
        task_type=scenario,
        size=14,
        reference_length=spec["shortest"],
        optimal_length=None,
        optimal=False,
        length_bin=scenario,
        labeler="oracle",
        reference_plan=[],
        key="k",
        data=spec,
    )


def _solution(problem):
    outcome = solve_query(problem, SCENE)
    assert outcome.records, outcome.rejections
    return outcome.records[0]


def test_every_call_of_the_expert_is_a_checked_row_in_both_formats():
    problem = _problem()
    solution = _solution(problem)
    calls = solution.data["calls"]
    for fmt in ("paper", "compact"):
        rows, rejected = turn_records(problem, solution, "template", {"scene": SCENE, "format": fmt})
        assert not rejected and len(rows) == len(calls)
        planner = [(i, m, a) for i, m, a in rows if calls[i]["kind"] == "planner"]
        assert planner and all(a.splitlines()[-1] == f"Command: {calls[i]['command']}" for i, _, a in planner)
        assert all(m[-1]["role"] == "user" for _, m, _ in rows)
    assert solution.plan == [c["command"] for c in calls if c["kind"] == "planner"]


def test_a_false_claim_is_rejected_and_the_plan_style_keeps_only_the_command():
    problem = _problem()
    solution = _solution(problem)
    broken = copy.deepcopy(solution)
    i = next(k for k, c in enumerate(broken.data["calls"]) if c["kind"] == "planner")
    broken.data["calls"][i]["facts"]["searched"] = ["kitchen-7"]  # a room the graph does not have
    rows, rejected = turn_records(problem, broken, "template", {"scene": SCENE, "format": "paper"})
    assert len(rejected) == 1 and rejected[0].info["call"] == i and i not in [r[0] for r in rows]
    plain, _ = turn_records(problem, solution, "plan", {"scene": SCENE, "format": "paper"})
    assert all(a.startswith(("Command: ", "Label: ")) and "\n" not in a for _, _, a in plain)


def test_preference_pairs_reject_a_worse_command_for_the_same_prompt():
    problem = _problem(seed=2, scenario="prebuilt")
    solution = _solution(problem)
    settings = {"scene": SCENE, "format": "paper", "pairs_per_problem": 2, "seed": 0}
    rows, _ = turn_records(problem, solution, "template", settings)
    records = [
        CotRecord(
            problem_id=problem.id,
            family=problem.family,
            split=problem.split,
            length_bin=problem.length_bin,
            style="template",
            plan_kind="oracle",
            reference_length=problem.reference_length,
            plan=solution.plan,
            length=solution.length,
            verified=True,
            messages=[*m, {"role": "assistant", "content": a}],
            turn=i,
        )
        for i, m, a in rows
    ]
    pairs, _ = preference_pairs(problem, records, settings)
    assert pairs
    for pair in pairs:
        assert pair.chosen[0]["content"] != pair.rejected[0]["content"]
        assert pair.rejected[0]["content"].splitlines()[-1].startswith("Command: ")
        assert pair.prompt[-1]["role"] == "user" and pair.rejected_kind
