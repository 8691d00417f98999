"""The plain-problem reader (pipeline/pddl/plain_problem.py) against unified-planning's reader: the same Problem,
the same grounded task, the same errors; and a problem outside its subset is left to the library."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
import unified_planning
from support.paths import BLOCKSWORLD, FIXTURES, REPO
from support.plain_reader import assert_same, outcome, pairs, plain

from pipeline.generators.blocksworld import random_problem
from pipeline.pddl.parse import read_text

IPC = Path(os.environ.get("IPC_DIR", "/work/ipc"))
UP_PDDL = Path(unified_planning.__file__).parent / "test" / "pddl"
BW = (BLOCKSWORLD / "domain.pddl").read_text()
REPO_PAIRS = pairs(sorted(p for p in [*FIXTURES.iterdir(), *(REPO / "domains").iterdir()] if p.is_dir()))
# The default run compares the first problem of each domain; the slow run, every problem.
FIRST = [pair for i, pair in enumerate(REPO_PAIRS) if pair[0] not in {d for d, _ in REPO_PAIRS[:i]}]


def _compare(pair: tuple[Path, Path]) -> None:
    domain, problem = map(read_text, pair)
    if "domains" in pair[1].relative_to(REPO).parts:  # the families' problems are all in the plain subset
        assert plain(domain, problem)
    assert_same(domain, problem, tuple(map(str, pair)), ground=len(problem) < 4000)


@pytest.mark.parametrize("pair", FIRST, ids=lambda p: str(p[1].relative_to(REPO)))
def test_a_problem_of_every_repo_domain_reads_as_the_library_reads_it(pair):
    _compare(pair)


@pytest.mark.slow
def test_every_repo_problem_reads_as_the_library_reads_it():
    assert len(REPO_PAIRS) >= 50
    read = 0
    for pair in REPO_PAIRS:
        _compare(pair)
        read += plain(*map(read_text, pair))
    # what the comparison is worth: most take the plain path (the ADL and derived ones do not)
    assert read >= len(REPO_PAIRS) - 10


def test_a_big_generated_problem_reads_as_the_library_reads_it():
    problem = random_problem(80, seed=3)
    assert plain(BW, problem)
    assert_same(BW, problem, ground=False)


TYPED = """(define (domain t) (:requirements :typing :action-costs) (:types place truck - object)
 (:constants depot - place)
 (:predicates (at ?t - truck ?p - place) (road ?a ?b - place) (ready))
 (:functions (total-cost) - number (len ?a ?b - place) - number)
 (:action drive :parameters (?t - truck ?a ?b - place)
  :precondition (and (at ?t ?a) (road ?a ?b) (not (ready)))
  :effect (and (not (at ?t ?a)) (at ?t ?b) (increase (total-cost) (len ?a ?b)))))"""

TYPED_PROBLEM = """(define (problem p) (:domain t)
 (:objects a b - place t1 t2 - truck)
 (:init (at t1 a) (at t2 depot) (road a b) (road b depot) (= (len a b) 3) (= (len b depot) 1/2) (= (total-cost) 0))
 (:goal (and (at t1 depot) (not (at t2 depot))))
 (:metric minimize (total-cost)))"""


@pytest.mark.parametrize(
    "problem",
    [
        TYPED_PROBLEM,
        TYPED_PROBLEM.replace("(:metric minimize (total-cost))", ""),  # costs then a numeric effect
        TYPED_PROBLEM.replace("(= (total-cost) 0)", ""),  # a final-state metric, not action costs
        TYPED_PROBLEM.replace("(and (at t1 depot) (not (at t2 depot)))", "(at t1 depot)"),  # a bare atom
        TYPED_PROBLEM.replace("(and (at t1 depot) (not (at t2 depot)))", "(and)"),
        TYPED_PROBLEM.replace("(:init", "(:init (ready)"),
        TYPED_PROBLEM.replace("(:domain t)", "(:domain t) (:requirements :typing)"),
    ],
)
def test_the_subset_reads_as_the_library_reads_it(problem):
    assert plain(TYPED, problem)
    assert_same(TYPED, problem)


@pytest.mark.parametrize(
    "change",
    [
        ("(at t1 depot)", "(forall (?t - truck) (at ?t depot))"),  # a quantified goal
        ("(at t1 depot)", "(or (at t1 depot) (at t1 b))"),
        ("(at t1 a)", "(not (at t1 b))"),  # a negative :init literal
        ("(:metric minimize (total-cost))", "(:constraints (always (at t1 a)))"),
        ("(:metric minimize (total-cost))", "(:metric minimize (+ (total-cost) (len a b)))"),
    ],
)
def test_beyond_the_subset_the_library_reads_it(change):
    problem = TYPED_PROBLEM.replace(*change)
    assert not plain(TYPED, problem)
    assert_same(TYPED, problem)


@pytest.mark.parametrize(
    "change, where",
    [
        (("(at t1 a)", "(at t9 a)"), "3:13"),  # an undeclared object
        (("(at t1 a)", "(at t1)"), "3:9"),  # a wrong arity
        # a wrong type: the library's error has no position (unified-planning's message has none), nor then ours
        (("(at t1 a)", "(at a t1)"), "1:1"),
        (("(at t1 a)", "(parked t1 a)"), "3:9"),  # an undeclared predicate
        (("t1 t2 - truck", "t1 t2 - lorry"), "2:"),  # an undeclared type
        (("t1 t2 - truck", "t1 t1 - truck"), "2:"),  # an object declared twice
        (("a b - place", "a b depot - place"), "2:"),  # an object that is a constant
        (("(= (len a b) 3)", "(= (len a b) three)"), "3:"),
        (("(at t1 depot)", "(at t1 nowhere)"), "4:"),
        (("(:goal", "(:goals"), "4:"),
    ],
)
def test_errors_are_the_library_s_with_their_position(change, where):
    problem = TYPED_PROBLEM.replace(*change)
    assert not plain(TYPED, problem)
    message = outcome(TYPED, problem, ("d.pddl", "p.pddl"), False)
    assert isinstance(message, str) and f"p.pddl:{where}" in message, message
    assert_same(TYPED, problem, ("d.pddl", "p.pddl"))


def test_an_untyped_object_needs_the_object_type():
    # the domain has types and no use for "object": the library's reader refuses an untyped object, and so is it left
    problem = TYPED_PROBLEM.replace("t1 t2 - truck", "t1 t2 - truck extra")
    assert not plain(TYPED, problem)
    assert_same(TYPED, problem)


def _sample(folder: Path) -> list[tuple[Path, Path]]:
    """Each IPC domain folder's first problem in name order (folder_tasks' order), with its domain."""
    found = []
    for sub in sorted(p for p in folder.iterdir() if p.is_dir()):
        found += pairs([sub])[:1]
    return found


@pytest.mark.slow
@pytest.mark.skipif(not IPC.is_dir(), reason=f"no IPC collection at {IPC} (set IPC_DIR)")
def test_a_problem_of_every_ipc_domain_reads_as_the_library_reads_it():
    sample = _sample(IPC)
    assert len(sample) > 50
    disagree = []
    for domain, problem in sample:
        try:
            assert_same(read_text(domain), read_text(problem), (str(domain), str(problem)), ground=False)
        except AssertionError:
            disagree.append(str(problem))
    assert not disagree


@pytest.mark.slow
def test_unified_planning_s_own_problems_read_as_the_library_reads_them():
    found = [
        (d / "domain.pddl", d / "problem.pddl") for d in sorted(UP_PDDL.iterdir()) if (d / "problem.pddl").exists()
    ]
    assert len(found) > 5
    for domain, problem in found:
        assert_same(read_text(domain), read_text(problem), (str(domain), str(problem)), ground=False)
