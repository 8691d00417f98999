"""cot.per_problem=one: one training example per problem, its plan drawn among the allowed kinds (B.3.1)."""

from __future__ import annotations

from collections import Counter

from pipeline.records import Solution
from pipeline.stages.make_cot import one_plan_per_problem


def sol(pid: str, kind: str, plan: list[str]) -> Solution:
    return Solution(pid, "bw", "train", "0-10", 2, kind, plan, len(plan), [], "fd", 0.0)


OPT, LONG, OTHER = ["(a)", "(b)"], ["(a)", "(c)", "(b)"], ["(d)", "(a)", "(b)", "(e)"]


def solutions(n: int) -> list[Solution]:
    out = []
    for i in range(n):
        out += [
            sol(f"p{i}", "optimal", OPT),
            sol(f"p{i}", "ff", OPT),
            sol(f"p{i}", "suboptimal", LONG),
            sol(f"p{i}", "suboptimal", OTHER),
        ]
    return out


def test_one_plan_per_problem_draws_among_distinct_plans_of_the_allowed_kinds():
    chosen = one_plan_per_problem(solutions(200), ["optimal", "ff", "suboptimal"], seed=0)
    assert [s.problem_id for s in chosen] == [f"p{i}" for i in range(200)]  # one each, in order
    counts = Counter(tuple(s.plan) for s in chosen)
    # Three distinct plans (the FF plan is the optimal one): each drawn about a third of the time.
    assert set(counts) == {tuple(OPT), tuple(LONG), tuple(OTHER)}
    assert all(40 < c < 95 for c in counts.values()), counts
    only_optimal = one_plan_per_problem(solutions(5), ["optimal"], seed=0)
    assert {s.plan_kind for s in only_optimal} == {"optimal"}


def test_the_draw_depends_on_the_seed_not_on_the_order_of_the_solutions():
    sols = solutions(50)
    a = {s.problem_id: s.plan for s in one_plan_per_problem(sols, ["optimal", "suboptimal"], seed=0)}
    b = {s.problem_id: s.plan for s in one_plan_per_problem(sols[::-1], ["optimal", "suboptimal"], seed=0)}
    c = {s.problem_id: s.plan for s in one_plan_per_problem(sols, ["optimal", "suboptimal"], seed=1)}
    assert a == b and a != c
