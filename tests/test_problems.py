"""Problem records become grounded tasks; a record the domain cannot hold is a clear error naming it."""

from __future__ import annotations

import shutil

import pytest

from pipeline.errors import InputFileError
from pipeline.families import DOMAINS_DIR
from pipeline.problems import problem_task
from pipeline.records import Problem


def _problem(goal: list[str]) -> Problem:
    return Problem(
        id="bw-x",
        family="blocksworld",
        family_split="seen",
        split="eval",
        task_kind="pddl",
        task_type="",
        size=2,
        reference_length=1,
        optimal_length=1,
        optimal=True,
        length_bin="0-10",
        labeler="optimal",
        reference_plan=[],
        key="k",
        domain_file="domains/bw/domain.pddl",
        problem_file="problems/bw/p01.pddl",
        objects={"a": "object", "b": "object"},
        init=["(clear a)", "(clear b)", "(on-table a)", "(on-table b)", "(arm-empty)"],
        goal=goal,
    )


@pytest.fixture
def files(tmp_path):
    (tmp_path / "domains" / "bw").mkdir(parents=True)
    (tmp_path / "problems" / "bw").mkdir(parents=True)
    shutil.copy(DOMAINS_DIR / "blocksworld" / "domain.pddl", tmp_path / "domains" / "bw" / "domain.pddl")
    shutil.copy(DOMAINS_DIR / "blocksworld" / "problems" / "p01.pddl", tmp_path / "problems" / "bw" / "p01.pddl")
    return tmp_path


def test_a_record_becomes_its_task(files):
    task = problem_task(_problem(["(on a b)"]), files)
    assert not task.strips.is_goal(task.strips.init)


def test_a_goal_atom_of_the_wrong_arity_names_the_problem(files):
    with pytest.raises(InputFileError, match=r"problems.jsonl: problem bw-x: .*on takes 2 argument"):
        problem_task(_problem(["(on a b a)"]), files)
