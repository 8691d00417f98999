"""The PDDL kind's solve: one problem's plans as Solution records, every failure as a rejection."""

from __future__ import annotations

import shutil

import pytest
from support.paths import REPO

from pipeline.kinds import kind
from pipeline.records import Problem, Reason, Solution
from pipeline.sampling.draws import DraftSpec, DrawSpec, draw
from pipeline.schema.planner import Planner
from pipeline.schema.solve import Solve

SETTINGS = {  # as the solve stage hands them over: ctx.cfg's blocks, the schema's dataclasses
    "solve": Solve(
        ff=True, variants=2, variant_modes=["wastar", "gbfs-add", "gbfs-cg"], eliminate=False, unit_costs=False
    ),
    "planner": Planner(mode="ff", timeout=30.0, memory_mb=2048),
}


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """A pddl folder as sample_problems writes it, with one labelled bw_classic problem."""
    folder = tmp_path_factory.mktemp("pddl")
    (folder / "domains" / "bw").mkdir(parents=True)
    (folder / "problems").mkdir()
    shutil.copy(REPO / "domains" / "bw_classic" / "domain.pddl", folder / "domains" / "bw" / "domain.pddl")
    return folder


@pytest.fixture(scope="module")
def problem(files) -> Problem:
    domain = str(REPO / "domains" / "bw_classic" / "domain.pddl")
    d = draw(DrawSpec(DraftSpec("bw_classic", domain, 0, 7, 6, "reorder", 400, 30), "bw-optimal", 10, "ff", 10, 2048))
    (files / "problems" / "p.pddl").write_text(d.problem)
    return Problem(
        id="p",
        family="bw",
        family_split="seen",
        split="train",
        task_kind="pddl",
        task_type=d.task_type,
        size=d.size,
        reference_length=d.reference_length,
        optimal_length=d.reference_length,
        optimal=True,
        length_bin="0-10",
        labeler=d.labeler,
        reference_plan=d.plan,
        key="k",
        domain_file="domains/bw/domain.pddl",
        problem_file="problems/p.pddl",
        objects=d.objects,
        init=d.init,
        goal=d.goal,
    )


def test_reference_ff_and_variants(problem, files):
    out = kind("pddl").solve(problem, files, SETTINGS)
    assert not out.rejections
    by_kind = {}
    for s in out.records:
        assert isinstance(s, Solution) and s.problem_id == "p" and s.reference_length == problem.reference_length
        assert len(s.states) == s.length + 1 == len(s.plan) + 1
        assert s.cost == s.length  # blocksworld has no :action-costs: a step costs 1
        by_kind.setdefault(s.plan_kind, []).append(s)
    (opt,), (ff,) = by_kind["optimal"], by_kind["ff"]
    assert opt.plan == problem.reference_plan and opt.planner == problem.labeler and not opt.best_known
    assert (ff.same_as == "optimal") == (ff.plan == opt.plan)
    variants = [tuple(s.plan) for s in by_kind.get("suboptimal", [])]
    assert len(variants) == len(set(variants)) <= 2 and tuple(opt.plan) not in variants


def test_a_reference_not_proved_optimal_is_the_best_known_suboptimal_plan(problem, files):
    p = problem.replace(optimal=False, optimal_length=None)
    out = kind("pddl").solve(
        p, files, {**SETTINGS, "solve": Solve(ff=True, variants=0, variant_modes=[], eliminate=False, unit_costs=False)}
    )
    (ref,) = [s for s in out.records if s.plan == p.reference_plan and s.plan_kind != "ff"]
    assert ref.plan_kind == "suboptimal" and ref.best_known


def test_failures_are_rejections_with_reasons(problem, files):
    broken = problem.replace(reference_plan=problem.reference_plan[1:])
    # pyperplan cannot even start within a millisecond: both of its calls time out.
    settings = {
        "solve": Solve(ff=True, variants=1, variant_modes=["pyperplan"], eliminate=False, unit_costs=False),
        "planner": Planner(mode="pyperplan", timeout=0.001, memory_mb=2048),
    }
    out = kind("pddl").solve(broken, files, settings)
    assert out.records == []
    reasons = [(r.reason, r.info["plan_kind"]) for r in out.rejections]
    assert reasons == [(Reason.INVALID_REFERENCE, "optimal"), (Reason.TIMEOUT, "ff"), (Reason.TIMEOUT, "suboptimal")]
    assert all(r.problem_id == "p" and r.family == "bw" and r.detail for r in out.rejections)
    assert out.rejections[1].detail.startswith("pyperplan: no plan within")


@pytest.fixture
def no_planner(monkeypatch):
    """A planner session (the only way solve starts a planner process) fails the test if one is opened."""
    import pipeline.kinds.pddl.solve as solve_module
    from pipeline import planners

    def refuse(*args, **kwargs):
        raise AssertionError("a planner session was opened")

    monkeypatch.setattr(solve_module, "Session", refuse)
    monkeypatch.setattr(planners, "Session", refuse)


def test_without_ff_and_variants_only_the_labelled_plan_and_no_planner(problem, files, no_planner):
    settings = {
        **SETTINGS,
        "solve": Solve(ff=False, variants=0, variant_modes=["wastar"], eliminate=False, unit_costs=False),
    }
    out = kind("pddl").solve(problem, files, settings)
    assert not out.rejections
    (opt,) = out.records
    assert opt.plan_kind == "optimal" and opt.plan == problem.reference_plan and opt.planner == problem.labeler
    assert len(opt.states) == len(opt.plan) + 1
    # a labelled plan that fails is still a rejection, not a silent nothing
    out = kind("pddl").solve(problem.replace(reference_plan=problem.reference_plan[1:]), files, settings)
    assert out.records == [] and [r.reason for r in out.rejections] == [Reason.INVALID_REFERENCE]


def test_without_ff_the_variants_still_come_from_the_planner(problem, files):
    settings = {
        **SETTINGS,
        "solve": Solve(
            ff=False, variants=1, variant_modes=["wastar", "gbfs-add", "gbfs-cg"], eliminate=False, unit_costs=False
        ),
    }
    out = kind("pddl").solve(problem, files, settings)
    kinds = [s.plan_kind for s in out.records]
    assert "ff" not in kinds and kinds[0] == "optimal" and kinds.count("suboptimal") <= 1
    assert not [r for r in out.rejections if r.info.get("plan_kind") == "ff"]
