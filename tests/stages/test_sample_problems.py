from __future__ import annotations

import json
import random
import shutil
from pathlib import Path

import pytest

from support.paths import REPO, depot_folder
from pipeline.errors import ConfigError
from pipeline.pddl import load_task, validate_actions
from support.pipeline_run import run_stage
from support.up_oracle import up_validate


def problems(tmp_path: Path, run: str = "t") -> list[dict]:
    path = tmp_path / run / "sample_problems" / "problems.jsonl"
    return [json.loads(line) for line in path.read_text().splitlines()]


@pytest.fixture(scope="module")
def bw_hard(tmp_path_factory):
    out = tmp_path_factory.mktemp("bw_hard")
    manifest = run_stage(out, "stage=sample_problems", "run=t", "families=[bw_hard]", "sample.n=60")
    return out, manifest


def test_every_bin_is_filled_to_its_quota(bw_hard):
    out, manifest = bw_hard
    fam = manifest["summary"]["families"]["bw_hard"]
    assert fam["unfilled"] == {}
    assert fam["quotas"] == {"train": {"0-10": 33, "10-20": 11, "20-30": 5, "30+": 5},
                             "eval": {"0-10": 2, "10-20": 2, "20-30": 1, "30+": 1}}  # fmt: skip
    assert fam["filled"] == fam["quotas"]
    recs = problems(out)
    assert len(recs) == 60
    for r in recs:
        assert r["optimal"] is True
        lo, hi = {"0-10": (0, 10), "10-20": (10, 20), "20-30": (20, 30), "30+": (30, 10**9)}[r["length_bin"]]
        assert lo <= r["optimal_length"] < hi
        assert len(r["reference_plan"]) == r["optimal_length"] <= 60


def test_records_have_the_interface_fields_and_files(bw_hard):
    out, _ = bw_hard
    stage = out / "t" / "sample_problems"
    for r in problems(out):
        for key in ("id", "family", "problem_file", "optimal_length", "optimal", "length_bin", "split",
                    "domain_file", "objects", "init", "goal"):  # fmt: skip
            assert key in r
        assert (stage / r["problem_file"]).exists() and (stage / r["domain_file"]).exists()


def test_reference_plans_check_out_with_unified_planning(bw_hard):
    out, _ = bw_hard
    stage = out / "t" / "sample_problems"
    for r in random.Random(0).sample(problems(out), 12):
        task = load_task(stage / r["domain_file"], stage / r["problem_file"])
        pairs = [(a.strip("()").split()[0], tuple(a.strip("()").split()[1:])) for a in r["reference_plan"]]
        assert up_validate(task.problem, pairs).success


def test_no_duplicates_and_no_problem_in_both_splits(bw_hard):
    out, _ = bw_hard
    recs = problems(out)
    assert len({r["id"] for r in recs}) == len(recs)
    texts = {}
    for r in recs:
        text = (out / "t" / "sample_problems" / r["problem_file"]).read_text()
        body = text[text.index("(:objects"):]
        assert body not in texts, "exact duplicate"
        texts[body] = r["split"]
    assert {r["split"] for r in recs} == {"train", "eval"}


def test_rejected_draws_say_why(bw_hard):
    out, manifest = bw_hard
    rejected = [json.loads(x) for x in (out / "t" / "sample_problems" / "rejected.jsonl").read_text().splitlines()]
    assert rejected and all(r["reason"] for r in rejected)
    assert manifest["counts"]["rejected"] == len(rejected)


def test_rerun_reuses_draws_and_gives_the_same_problems(bw_hard, tmp_path):
    out, first = bw_hard
    before = (out / "t" / "sample_problems" / "problems.jsonl").read_text()
    again = run_stage(out, "stage=sample_problems", "run=t", "families=[bw_hard]", "sample.n=60")
    assert again["counts"]["draws_computed"] == 0 and again["counts"]["draws_reused"] > 0
    assert (out / "t" / "sample_problems" / "problems.jsonl").read_text() == before
    # Two workers draw the same problems as one.
    run_stage(tmp_path, "stage=sample_problems", "run=t", "families=[bw_hard]", "sample.n=60", "workers=2")
    assert (tmp_path / "t" / "sample_problems" / "problems.jsonl").read_text() == before


def test_unseen_family_is_eval_only_with_uniform_bins(tmp_path):
    folder = tmp_path / "unseen_bw"
    shutil.copytree(REPO / "domains" / "bw_classic", folder)
    (folder / "family.yaml").write_text((folder / "family.yaml").read_text().replace("family_split: seen", "family_split: unseen"))
    m = run_stage(tmp_path, "stage=sample_problems", "run=t", f"families=[{folder}]", "sample.n=10")
    fam = m["summary"]["families"]["unseen_bw"]
    assert fam["quotas"]["train"] == {"0-10": 0, "10-20": 0} and fam["quotas"]["eval"] == {"0-10": 5, "10-20": 5}
    assert {r["split"] for r in problems(tmp_path)} == {"eval"}


def test_a_folder_someone_else_wrote_by_path(tmp_path):
    folder = depot_folder(tmp_path)
    m = run_stage(tmp_path, "stage=sample_problems", "run=t", f"families=[{folder}]", "sample.n=8",
                  "sample.bins=[0,4,8,inf]", "sample.train_ratio=[1,1,1]", "sample.generic.goal_atoms.max=4",
                  "sample.max_draws_per_problem=4")  # fmt: skip
    fam = m["summary"]["families"]["depot"]
    recs = problems(tmp_path)
    assert recs and fam["problems"] == len(recs)
    stage = tmp_path / "t" / "sample_problems"
    for r in recs:
        task = load_task(stage / r["domain_file"], stage / r["problem_file"])
        assert validate_actions(task.strips, r["reference_plan"]).success
        assert not task.strips.is_goal(task.strips.init)


def test_missing_example_problem_is_a_clear_error(tmp_path):
    folder = depot_folder(tmp_path)
    shutil.rmtree(folder / "problems")
    with pytest.raises(ConfigError, match=r"problems/\*\.pddl"):
        run_stage(tmp_path, "stage=sample_problems", "run=t", f"families=[{folder}]")


def test_example_that_does_not_parse_is_a_clear_error(tmp_path):
    folder = depot_folder(tmp_path)
    p = folder / "problems" / "p1.pddl"
    p.write_text(p.read_text().replace("(:init", "(:init (", 1))
    with pytest.raises(ConfigError, match=r"p1\.pddl:\d+:\d+"):
        run_stage(tmp_path, "stage=sample_problems", "run=t", f"families=[{folder}]")


def test_unsolvable_family_is_reported_and_others_go_on(tmp_path):
    folder = tmp_path / "stuck"
    (folder / "problems").mkdir(parents=True)
    (folder / "domain.pddl").write_text(
        "(define (domain stuck) (:predicates (p ?x) (q ?x))"
        " (:action a :parameters (?x) :precondition (p ?x) :effect (not (p ?x))))")
    (folder / "problems" / "p.pddl").write_text(
        "(define (problem s) (:domain stuck) (:objects o) (:init (p o)) (:goal (q o)))")
    (folder / "description.md").write_text("Nothing reaches q.\n")
    (folder / "family.yaml").write_text("generator: support.stuck_family:generate\nsizes: {min: 1, max: 1}\n")
    m = run_stage(tmp_path, "stage=sample_problems", "run=t", f"families=[{folder},bw_classic]", "sample.n=6",
                  "sample.max_draws_per_problem=2")  # fmt: skip
    fams = m["summary"]["families"]
    assert fams["stuck"]["problems"] == 0 and fams["stuck"]["unfilled"]
    assert "unsolvable" in fams["stuck"]["dropped"]
    assert fams["bw_classic"]["problems"] == 6
    assert m["summary"]["failed_families"] == ["stuck"]
