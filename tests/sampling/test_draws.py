"""One draw: pure in its spec, cached as a Draw record, labelled by the labeller or its fallback."""

from __future__ import annotations

import shutil

from support.paths import REPO

from pipeline.records import Reason
from pipeline.records.draw import Draw
from pipeline.sampling.draws import DraftSpec, DrawSpec, draw, make_draft, run_draw
from pipeline.work import Outcome

BW = str(REPO / "domains" / "bw_classic" / "domain.pddl")


def spec(
    index: int = 0,
    size: int = 5,
    labeler: str = "bw-optimal",
    optimal_timeout: float = 10,
    family: str = "bw_classic",
    domain: str = BW,
    task_type: str = "reorder",
) -> DrawSpec:
    draft = DraftSpec(family, domain, 0, index, size, task_type, max_walk=400, pre_walk=30)
    return DrawSpec(draft, labeler, optimal_timeout, "ff", 10.0, 2048)


def test_a_draw_is_pure_and_survives_the_cache():
    a, b = run_draw(spec()), run_draw(spec())
    assert a.to_json() == b.to_json()
    d = a.records[0]
    assert isinstance(d, Draw) and d.labelled and d.optimal and d.labeler == "blocksworld-optimal"
    assert d.reference_length == len(d.plan) > 0 and d.size == 5 and d.task_type == "reorder"
    back = Outcome.from_json(a.to_json())
    assert back.records[0] == d and back.reused
    assert run_draw(spec(index=1)).records[0].renaming_key != d.renaming_key


def test_make_draft_is_the_generating_half_alone():
    s = spec(index=3)
    assert make_draft(s.draft).problem == draw(s).problem


def test_out_of_budget_labels_fall_back_to_a_best_known_plan():
    # pyperplan cannot start within a millisecond; the fallback (ff) finds a plan, not proved optimal.
    d = draw(spec(labeler="pyperplan-optimal", optimal_timeout=0.001))
    assert d.labelled and not d.optimal and d.plan
    assert d.labeler.startswith("fast-downward:ff (optimal search out of budget: timeout")


def test_a_failed_draw_says_why(tmp_path):
    folder = tmp_path / "stuck"
    (folder / "problems").mkdir(parents=True)
    (folder / "domain.pddl").write_text(
        "(define (domain stuck) (:predicates (p ?x) (q ?x))"
        " (:action a :parameters (?x) :precondition (p ?x) :effect (not (p ?x))))"
    )
    (folder / "problems" / "p.pddl").write_text(
        "(define (problem s) (:domain stuck) (:objects o) (:init (p o)) (:goal (q o)))"
    )
    (folder / "description.md").write_text("Nothing reaches q.\n")
    (folder / "family.yaml").write_text("generator: support.stuck_family:generate\nsizes: {min: 1, max: 1}\n")
    d = draw(spec(family=str(folder), domain=str(folder / "domain.pddl"), labeler="optimal", size=1))
    assert d.failure is Reason.UNSOLVABLE and "unsolvable" in d.detail and d.reference_length is None
    # Without the generator, a walk from the example makes no goal atom true: the draft is trivial.
    walk = tmp_path / "walk"
    shutil.copytree(folder, walk)
    (walk / "family.yaml").unlink()
    d = draw(spec(family=str(walk), domain=str(walk / "domain.pddl"), labeler="optimal", size=1))
    assert d.failure is Reason.DRAW_FAILED and d.detail.startswith("trivial")
    assert Draw.from_json(d.to_json()).failure is Reason.DRAW_FAILED
