"""gen_domains with scripted LLM answers (replay), a tiny real model, and the reference source."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from support.paths import BLOCKSWORLD, depot_folder
from support.pipeline_run import run_stage

from pipeline.errors import StageFailed
from pipeline.pddl import domain_task, load_task

BW = (BLOCKSWORLD / "domain.pddl").read_text()
# Broken: stack also demands (holding ?y), so no tower can ever be built.
BROKEN = BW.replace("(and (clear ?y) (holding ?x))", "(and (clear ?y) (holding ?x) (holding ?y))")
# Fixed, with clutter for the pruning to remove: an unused predicate and an unused action.
FIXED = BW.replace("(:predicates", "(:predicates (sparkly ?x)").replace(
    "(:action stack",
    "(:action polish\n    :parameters (?x)\n    :precondition (and (holding ?x))\n"
    "    :effect (and (sparkly ?x)))\n\n  (:action stack",
)


def _replay(tmp_path: Path, answers: list[dict]) -> Path:
    path = tmp_path / "answers.jsonl"
    path.write_text("".join(json.dumps(a) + "\n" for a in answers))
    return path


def _attempts(out: Path) -> list[dict]:
    return [json.loads(x) for x in (out / "g" / "gen_domains" / "attempts.jsonl").read_text().splitlines()]


def test_llm_loop_repairs_then_prunes(tmp_path):
    replay = _replay(
        tmp_path,
        [
            {
                "match": "### Task description",
                "answer": "Let me think about blocks. I would use predicates on and clear.",
            },
            {"match": "no PDDL domain in the answer", "answer": f"Here it is:\n```pddl\n{BROKEN}```"},
            {"match": "An error occurred during solving", "answer": f"Fixed:\n```pddl\n{FIXED}```"},
        ],
    )
    m = run_stage(
        tmp_path,
        "stage=gen_domains",
        "run=g",
        "families=[blocksworld]",
        "gen_domains.source=llm",
        f"llm.replay_file={replay}",
        "gen_domains.validation.sampled_problems=0",
        "gen_domains.quality.problems=10",
    )
    fam = m["summary"]["families"]["blocksworld"]
    assert fam["status"] == "ok" and fam["rounds"] == 3
    attempts = _attempts(tmp_path)
    assert [a["attempt"] for a in attempts] == ["generate", "repair", "repair"]
    assert attempts[0]["error"].startswith("extract: no PDDL domain")
    assert attempts[1]["error"].startswith("problem: no plan found")
    assert "An error occurred during solving planning problem" in attempts[2]["messages"][-1]["content"]
    assert attempts[2]["error"] is None
    # pruning removed the clutter and nothing that matters
    assert any("polish" in r for r in fam["pruned"]) and any("sparkly" in r for r in fam["pruned"])
    final = domain_task((tmp_path / "g" / "gen_domains" / "pddl" / "blocksworld" / "domain.pddl").read_text())
    assert set(final.schemas) == {"pick-up", "put-down", "stack", "unstack"}
    assert "sparkly" not in final.predicates
    assert fam["quality"]["soundness"] == 1.0 and fam["quality"]["completeness"] == 1.0
    assert m["summary"]["llm_usage"]["requests"] == 3
    # A rerun reuses the family's result and writes the same attempts (once lost: the stage popped
    # them out of the stored record, so the second run wrote an empty attempts.jsonl).
    replay.unlink()
    again = run_stage(
        tmp_path,
        "stage=gen_domains",
        "run=g",
        "families=[blocksworld]",
        "gen_domains.source=llm",
        f"llm.replay_file={replay}",
        "gen_domains.validation.sampled_problems=0",
        "gen_domains.quality.problems=10",
    )
    assert _attempts(tmp_path) == attempts
    assert again["counts"]["reused"] == 1 and again["counts"]["computed"] == 0


def test_a_family_that_never_validates_fails_plainly(tmp_path):
    replay = _replay(tmp_path, [{"match": "", "answer": f"```pddl\n{BROKEN}```"}])
    with pytest.raises(StageFailed, match="no family got a valid domain"):
        run_stage(
            tmp_path,
            "stage=gen_domains",
            "run=g",
            "families=[blocksworld]",
            "gen_domains.source=llm",
            f"llm.replay_file={replay}",
            "gen_domains.max_repairs=1",
            "gen_domains.validation.sampled_problems=0",
        )
    attempts = _attempts(tmp_path)
    assert len(attempts) == 2 and all(a["error"].startswith("problem:") for a in attempts)


def test_tiny_random_model_runs_to_the_end(tmp_path):
    from pipeline.models.tiny import build_tiny_model

    model = build_tiny_model(tmp_path / "tiny", [BW, "(define (domain x))", "stack unstack pick-up put-down"])
    with pytest.raises(StageFailed):
        run_stage(
            tmp_path,
            "stage=gen_domains",
            "run=g",
            "families=[blocksworld]",
            "gen_domains.source=llm",
            "llm=transformers",
            f"llm.model={model}",
            "llm.sampling.max_new_tokens=24",
            "gen_domains.max_repairs=1",
            "gen_domains.validation.sampled_problems=0",
        )
    attempts = _attempts(tmp_path)
    assert len(attempts) == 2
    assert all(a["error"] and a["completion_tokens"] > 0 for a in attempts)


def test_reference_source_copies_the_domain(tmp_path):
    m = run_stage(tmp_path, "stage=gen_domains", "run=g", "families=[bw_hard]")
    assert m["summary"]["families"]["bw_hard"]["status"] == "ok"
    out = tmp_path / "g" / "gen_domains" / "pddl" / "bw_hard" / "domain.pddl"
    assert out.read_text() == (BLOCKSWORLD.parent / "bw_hard" / "domain.pddl").read_text()


def test_later_stages_use_the_generated_domain(tmp_path):
    run_stage(tmp_path, "stage=gen_domains", "run=g", "families=[bw_classic]")
    m = run_stage(tmp_path, "stage=sample_problems", "run=g", "families=[bw_classic]", "sample.n=4")
    assert m["summary"]["families"]["bw_classic"]["domain"].endswith("gen_domains/pddl/bw_classic/domain.pddl")
    stage = tmp_path / "g" / "sample_problems"
    rec = json.loads((stage / "problems.jsonl").read_text().splitlines()[0])
    load_task(stage / "pddl" / rec["domain_file"], stage / "pddl" / rec["problem_file"])


# slow (about 50 s on 2 cores): the fast suite keeps SAM's own soundness tests (tests/learn) and this stage's others
@pytest.mark.slow
def test_learn_is_sound_and_complete_on_100_problems(tmp_path):
    m = run_stage(
        tmp_path,
        "stage=gen_domains",
        "run=g",
        "families=[bw_hard]",
        "gen_domains.source=learn",
        "gen_domains.quality.problems=100",
    )
    fam = m["summary"]["families"]["bw_hard"]
    assert fam["status"] == "ok" and fam["learned"]["demos"] == 30 and fam["learned"]["demos_source"] == "sampled"
    assert fam["quality"]["problems"] == 100
    assert fam["quality"]["soundness"] == 1.0 and fam["quality"]["completeness"] == 1.0
    learned = domain_task((tmp_path / "g" / "gen_domains" / "pddl" / "bw_hard" / "domain.pddl").read_text())
    assert set(learned.schemas) == {"pick-up", "put-down", "stack", "unstack"}


@pytest.mark.slow
def test_learn_on_typed_logistics_through_the_generic_sampler(tmp_path):
    """A folder without a generator: demos and test problems are random walks from its one example.

    Learning stays sound; walks rarely need the airplane, so load-airplane may go unobserved and the
    learned domain rejects the few reference plans that use it (pipeline.learn's own tests reach 1.0
    with a logistics generator).
    """
    folder = BLOCKSWORLD.parent.parent / "tests" / "fixtures" / "logistics_typed"
    m = run_stage(
        tmp_path,
        "stage=gen_domains",
        "run=g",
        f"families=[{folder}]",
        "gen_domains.source=learn",
        "gen_domains.demos=60",
        "gen_domains.quality.problems=100",
    )
    q = m["summary"]["families"]["logistics_typed"]["quality"]
    assert q["soundness"] == 1.0 and q["completeness"] >= 0.9


@pytest.mark.slow
def test_learn_on_an_untyped_domain_someone_else_wrote(tmp_path):
    """unified-planning's depot benchmark (untyped, type predicates): auto picks classic SAM."""
    folder = depot_folder(tmp_path)
    m = run_stage(
        tmp_path,
        "stage=gen_domains",
        "run=g",
        f"families=[{folder}]",
        "gen_domains.source=learn",
        "gen_domains.demos=80",
        "gen_domains.quality.problems=100",
    )
    fam = m["summary"]["families"]["depot"]
    assert fam["learned"]["regime"] == "exact"
    # Sound always; complete up to what the demonstrations show: walks from the small example rarely
    # lift a crate off another crate, so lift may keep a learned (pallet ?z) precondition.
    assert fam["quality"]["soundness"] == 1.0 and fam["quality"]["completeness"] >= 0.95
