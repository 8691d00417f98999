"""The pipeline's validator against unified-planning's sequential plan validator."""

from __future__ import annotations

import random

import pytest
from support.paths import BLOCKSWORLD, fixture_pair
from support.up_oracle import up_validate
from unified_planning.io import PDDLWriter
from unified_planning.test.examples import get_example_problems

from pipeline.pddl import load_task, parse_task, validate_actions, validate_plan_text

P03_PLAN = [
    "(unstack d c)",
    "(put-down d)",
    "(unstack c b)",
    "(put-down c)",
    "(unstack f e)",
    "(stack f c)",
    "(unstack b a)",
    "(stack b e)",
    "(pick-up a)",
    "(stack a f)",
    "(pick-up d)",
    "(stack d b)",
]


@pytest.fixture(scope="module")
def p03():
    return load_task(BLOCKSWORLD / "domain.pddl", BLOCKSWORLD / "problems" / "p03.pddl")


def _as_pairs(actions):
    out = []
    for a in actions:
        name, *args = a.strip("()").split()
        out.append((name, tuple(args)))
    return out


def _agree(task, actions):
    ours = validate_actions(task.strips, actions)
    ref = up_validate(task.problem, _as_pairs(actions))
    assert ours.success == ref.success, actions
    assert ours.valid == ref.valid, actions
    assert ours.first_invalid_step == ref.first_invalid_step, actions
    return ours


def test_valid_plan(p03):
    v = _agree(p03, P03_PLAN)
    assert v.success and v.goal_fraction == 1.0 and v.progress_score == 1.0 and v.reason is None


@pytest.mark.parametrize("where", [0, 5, 11])
def test_bad_step_at_start_middle_end(p03, where):
    plan = list(P03_PLAN)
    plan[where] = "(stack a a)" if where else "(pick-up a)"
    v = _agree(p03, plan)
    assert v.first_invalid_step == where and not v.valid
    assert v.unmet_preconditions and "unmet precondition" in v.reason
    assert v.steps_applied == where


def test_goal_not_reached(p03):
    v = _agree(p03, P03_PLAN[:-2])
    assert v.valid and not v.goal_reached and v.first_invalid_step is None
    assert v.reason.startswith("goal not reached") and "(on d b)" in v.unsatisfied_goals


def test_empty_plan(p03):
    v = _agree(p03, [])
    assert v.valid and not v.success and v.plan_length == 0


@pytest.mark.parametrize(
    "line, expected",
    [
        ("(fly a)", "unknown action 'fly'"),
        ("(pick-up zz)", "unknown object 'zz'"),
        ("(stack a)", "takes 2 argument(s)"),
        ("lorem ipsum:", "cannot read"),
    ],
)
def test_unknown_names_are_invalid_steps_not_exceptions(p03, line, expected):
    v = validate_plan_text(p03.strips, f"(unstack d c)\n{line}\n(put-down d)")
    assert v.first_invalid_step == 1 and expected in v.reason and not v.success


def test_wrong_type_is_an_invalid_step():
    task = load_task(*fixture_pair("logistics_typed"))
    v = validate_plan_text(task.strips, "(load-truck tru1 obj11 pos1)")
    assert v.first_invalid_step == 0 and "of type" in v.reason


def test_progress_score_is_jaccard_over_goal_predicates(p03):
    # After (unstack d c) (put-down d): on-atoms {b a, c b, f e}; goal {a f, f c, d b, b e}.
    v = validate_plan_text(p03.strips, "(unstack d c)\n(put-down d)\n(pick-up zz)")
    assert v.first_invalid_step == 2
    assert v.progress_score == 0.0 and v.goal_fraction == 0.0
    # Six steps in, (f on c) holds: compare with the Jaccard computed from the final state.
    plan = P03_PLAN[:6]
    v = validate_actions(p03.strips, plan)
    on_atoms = {a for a in v.final_state if a.startswith("(on ")}
    goal = {"(on a f)", "(on f c)", "(on d b)", "(on b e)"}
    assert v.progress_score == pytest.approx(len(on_atoms & goal) / len(on_atoms | goal))
    assert v.goal_fraction == pytest.approx(len(on_atoms & goal) / 4)


def test_negative_goals_count_in_scores():
    task = load_task(*fixture_pair("keys_neg"))
    plan = ["(move c1 c2)", "(take k1 c2)", "(unlock k1 c2 c3)", "(move c2 c3)", "(move c3 c4)"]
    v = _agree(task, plan)
    # Goal set: robot-at c4, not locked c3, not key-at k1 c2, not visited c1 (all hold).
    # State set adds visited c2, c3, c4 (atoms of a goal predicate the goal does not ask for):
    # eq. 10 is 4/7 although the plan succeeds, as the paper's state-equality view implies.
    assert v.success and v.goal_fraction == 1.0
    assert v.progress_score == pytest.approx(4 / 7)
    v = _agree(task, plan + ["(move c4 c3)", "(move c3 c2)", "(move c2 c1)"])
    # (not (visited c1)) is now false and (robot-at c4) no longer holds.
    assert not v.success and v.goal_fraction == 0.5
    assert "(not (visited c1))" in v.unsatisfied_goals


def test_equality_precondition_is_checked():
    task = load_task(*fixture_pair("keys_neg"))
    v = _agree(task, ["(move c1 c1)"])
    assert v.first_invalid_step == 0 and "(not (= c1 c1))" in v.reason


def _random_plans(task, n, rng):
    """Random walks, some cut or corrupted by swapping in an arbitrary ground action."""
    strips = task.strips
    everything = strips.ground_actions()
    plans = []
    for _ in range(n):
        walk, _ = strips.random_walk(strips.init, rng.randint(0, 12), rng)
        plan = [a.text for a in walk]
        if plan and rng.random() < 0.5:
            plan[rng.randrange(len(plan))] = rng.choice(everything).text
        plans.append(plan)
    return plans


UP_EXAMPLES = [
    "basic",
    "basic_with_object_constant",
    "robot_no_negative_preconditions",
    "robot_loader",
    "robot_loader_mod",
    "robot_loader_adv",
    "hierarchical_blocks_world",
    "hierarchical_blocks_world_object_as_root",
    "hierarchical_blocks_world_with_object",
]


@pytest.mark.parametrize("name", UP_EXAMPLES)
def test_agrees_with_unified_planning_on_its_own_examples(name):
    """Domains written by unified-planning's authors, exported to PDDL and read back by us."""
    example = get_example_problems()[name]
    writer = PDDLWriter(example.problem)
    task = parse_task(writer.get_domain(), writer.get_problem(), f"{name}-domain", f"{name}-problem")
    for plan in example.valid_plans:
        actions = [
            "(" + " ".join([a.action.name] + [str(p) for p in a.actual_parameters]).lower() + ")" for a in plan.actions
        ]
        assert validate_actions(task.strips, actions).success, (name, actions)
    rng = random.Random(0)
    for plan in _random_plans(task, 40, rng):
        _agree(task, plan)


@pytest.mark.parametrize("name", ["logistics_typed", "gripper_upper", "keys_neg"])
def test_agrees_with_unified_planning_on_random_plans(name):
    task = load_task(*fixture_pair(name))
    rng = random.Random(1)
    for plan in _random_plans(task, 60, rng):
        _agree(task, plan)
