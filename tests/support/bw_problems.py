"""Small bw_classic problems as sample_problems writes them (records, and the files they name), for the tests
of the compact format and the PDDL kind's prompts and answers."""

from __future__ import annotations

import shutil
from pathlib import Path

from pipeline.families import load_family
from pipeline.records import Problem, Solution
from pipeline.sampling.draws import DraftSpec, DrawSpec, draw


def bw_classic_problems(folder: Path, sizes=(3, 4, 5)) -> list[Problem]:
    """One labelled problem per (size, task type) under ``folder`` (domains/bw_classic/, problems/)."""
    fam = load_family("bw_classic")
    (folder / "domains" / "bw_classic").mkdir(parents=True, exist_ok=True)
    (folder / "problems").mkdir(exist_ok=True)
    shutil.copy(fam.domain_file, folder / "domains" / "bw_classic" / "domain.pddl")
    out = []
    for size in sizes:
        for i, task_type in enumerate(fam.task_types):
            d = draw(
                DrawSpec(
                    DraftSpec("bw_classic", str(fam.domain_file), 0, 10 * size + i, size, task_type, 400, 30),
                    fam.labeler,
                    10.0,
                    "ff",
                    10.0,
                    2048,
                )
            )
            assert d.labelled and d.plan, d.detail
            pid = f"bw_classic-{size}-{task_type}"
            (folder / "problems" / f"{pid}.pddl").write_text(d.problem)
            out.append(
                Problem(
                    id=pid,
                    family="bw_classic",
                    family_split="seen",
                    split="train",
                    task_kind="pddl",
                    task_type=d.task_type,
                    size=d.size,
                    reference_length=d.reference_length,
                    optimal_length=d.reference_length,
                    optimal=d.optimal,
                    length_bin="0-10",
                    labeler=d.labeler,
                    reference_plan=d.plan,
                    key=pid,
                    domain_file="domains/bw_classic/domain.pddl",
                    problem_file=f"problems/{pid}.pddl",
                    objects=d.objects,
                    init=d.init,
                    goal=d.goal,
                    target=d.target,
                )
            )
    return out


def solution_of(problem: Problem, plan: list[str] | None = None, states: list[list[str]] | None = None) -> Solution:
    """The labelled plan (or ``plan``) as solve's Solution record; ``states`` only where a style reads them."""
    plan = list(problem.reference_plan if plan is None else plan)
    return Solution(
        problem_id=problem.id,
        family=problem.family,
        split=problem.split,
        length_bin=problem.length_bin,
        reference_length=problem.reference_length,
        plan_kind="optimal",
        plan=plan,
        length=len(plan),
        states=states or [],
        planner=problem.labeler,
        seconds=0.0,
    )
