from __future__ import annotations

import json
import random
import shutil
from pathlib import Path

import pytest
from support.paths import REPO, depot_folder
from support.pipeline_run import run_stage
from support.up_oracle import up_validate

from pipeline.errors import ConfigError
from pipeline.pddl import load_task, validate_actions
from pipeline.records import Problem, Reason, Rejection


def stage_dir(out: Path, run: str = "t") -> Path:
    return out / run / "sample_problems"


def problems(out: Path, run: str = "t") -> list[Problem]:
    path = stage_dir(out, run) / "problems.jsonl"
    return [Problem.from_json(json.loads(line)) for line in path.read_text().splitlines()]


def rejected(out: Path, run: str = "t") -> list[Rejection]:
    path = stage_dir(out, run) / "rejected.jsonl"
    return [Rejection.from_json(json.loads(line)) for line in path.read_text().splitlines()]


def task_of(out: Path, p: Problem):
    files = stage_dir(out) / "pddl"
    return load_task(files / p.domain_file, files / p.problem_file)


@pytest.fixture(scope="module")
def bw_hard(tmp_path_factory):
    out = tmp_path_factory.mktemp("bw_hard")
    manifest = run_stage(out, "stage=sample_problems", "run=t", "families=[bw_hard]", "sample.n=60")
    return out, manifest


def test_every_bin_is_filled_to_its_quota(bw_hard):
    out, manifest = bw_hard
    fam = manifest["summary"]["families"]["bw_hard"]
    assert fam["unfilled"] == {}
    assert fam["quotas"] == {
        "train": {"0-10": 33, "10-20": 11, "20-30": 5, "30+": 5},
        "eval": {"0-10": 2, "10-20": 2, "20-30": 1, "30+": 1},
    }
    assert fam["filled"] == fam["quotas"]
    recs = problems(out)
    assert len(recs) == 60 == manifest["counts"]["kept"]
    for r in recs:
        assert r.optimal is True and r.optimal_length == r.reference_length
        lo, hi = {"0-10": (0, 10), "10-20": (10, 20), "20-30": (20, 30), "30+": (30, 10**9)}[r.length_bin]
        assert lo <= r.reference_length < hi
        assert len(r.reference_plan) == r.reference_length <= 60
        assert r.task_kind == "pddl" and r.family_split == "seen" and r.labeler == "blocksworld-optimal"


def test_files_are_in_the_pddl_folder(bw_hard):
    out, _ = bw_hard
    files = stage_dir(out) / "pddl"
    for r in problems(out):
        assert r.domain_file == "domains/bw_hard/domain.pddl"
        assert (files / r.problem_file).exists() and r.problem_file.startswith("problems/bw_hard/")
    assert (files / "domains" / "bw_hard" / "domain.pddl").read_text() == (
        REPO / "domains/bw_hard/domain.pddl"
    ).read_text()


def test_reference_plans_check_out_with_unified_planning(bw_hard):
    out, _ = bw_hard
    for r in random.Random(0).sample(problems(out), 12):
        pairs = [(a.strip("()").split()[0], tuple(a.strip("()").split()[1:])) for a in r.reference_plan]
        assert up_validate(task_of(out, r).problem, pairs).success


def test_no_duplicates_and_no_problem_in_both_splits(bw_hard):
    out, _ = bw_hard
    recs = problems(out)
    assert len({r.id for r in recs}) == len(recs)
    texts = {}
    for r in recs:
        text = (stage_dir(out) / "pddl" / r.problem_file).read_text()
        body = text[text.index("(:objects") :]
        assert body not in texts, "exact duplicate"
        texts[body] = r.split
    assert {r.split for r in recs} == {"train", "eval"}


def test_rejected_draws_say_why(bw_hard):
    out, manifest = bw_hard
    rows = rejected(out)
    assert rows and all(r.detail and r.key and r.family == "bw_hard" for r in rows)
    assert {r.reason for r in rows} <= {Reason.DUPLICATE, Reason.BIN_FULL, Reason.TOO_LONG, Reason.OUTSIDE_BINS}
    assert manifest["counts"]["rejected"] == len(rows)
    by_reason = {str(k): v for k, v in manifest["counts"]["rejected_by_reason"].items()}
    assert by_reason == manifest["summary"]["families"]["bw_hard"]["dropped"]
    assert all(r.info["size"] >= 3 and isinstance(r.info["draw"], int) for r in rows)


def test_rerun_reuses_draws_and_gives_the_same_problems(bw_hard, tmp_path):
    out, first = bw_hard
    before = (stage_dir(out) / "problems.jsonl").read_text()
    draws = len((stage_dir(out) / "cache.jsonl").read_text().splitlines())
    assert draws == first["counts"]["computed"] == first["summary"]["families"]["bw_hard"]["draws"]
    again = run_stage(out, "stage=sample_problems", "run=t", "families=[bw_hard]", "sample.n=60")
    assert again["counts"]["computed"] == 0 and again["counts"]["reused"] == draws
    assert (stage_dir(out) / "problems.jsonl").read_text() == before
    assert again["counts"]["rejected_by_reason"] == first["counts"]["rejected_by_reason"]
    # Two workers draw the same problems as one.
    run_stage(tmp_path, "stage=sample_problems", "run=t", "families=[bw_hard]", "sample.n=60", "workers=2")
    assert (stage_dir(tmp_path) / "problems.jsonl").read_text() == before


def test_a_generated_domain_replaces_the_reference(tmp_path):
    """With gen_domains finished, the problems are written for its domain (here a copy of the reference one)."""
    run_stage(tmp_path, "stage=gen_domains", "run=t", "families=[bw_classic]", "gen_domains.source=reference")
    m = run_stage(tmp_path, "stage=sample_problems", "run=t", "families=[bw_classic]", "sample.n=4")
    assert m["summary"]["families"]["bw_classic"]["domain"].startswith(str(tmp_path / "t" / "gen_domains"))
    assert "gen_domains" in m["upstream"]


def test_unseen_family_is_eval_only_with_uniform_bins(tmp_path):
    folder = tmp_path / "unseen_bw"
    shutil.copytree(REPO / "domains" / "bw_classic", folder)
    yaml = (folder / "family.yaml").read_text()
    yaml = yaml[: yaml.index("length:")] + "length: {max: 20, bins: [0, 10, 20], closed: true, train_ratio: [1, 1]}\n"
    (folder / "family.yaml").write_text(yaml.replace("family_split: seen", "family_split: unseen"))
    m = run_stage(tmp_path, "stage=sample_problems", "run=t", f"families=[{folder}]", "sample.n=10")
    fam = m["summary"]["families"]["unseen_bw"]
    assert fam["quotas"]["train"] == {"0-10": 0, "10-20": 0} and fam["quotas"]["eval"] == {"0-10": 5, "10-20": 5}
    assert fam["family_split"] == "unseen"
    assert {(r.split, r.family_split) for r in problems(tmp_path)} == {("eval", "unseen")}


def test_a_folder_someone_else_wrote_by_path(tmp_path):
    folder = depot_folder(tmp_path)
    m = run_stage(
        tmp_path,
        "stage=sample_problems",
        "run=t",
        f"families=[{folder}]",
        "sample.n=8",
        "sample.bins=[0,4,8,inf]",
        "sample.train_ratio=[1,1,1]",
        "sample.generic.goal_atoms.max=4",
        "sample.max_draws_per_problem=2",
    )
    fam = m["summary"]["families"]["depot"]
    recs = problems(tmp_path)
    assert recs and fam["problems"] == len(recs)
    for r in recs:
        task = task_of(tmp_path, r)
        assert validate_actions(task.strips, r.reference_plan).success
        assert not task.strips.is_goal(task.strips.init)
        assert r.task_type == "walk" and 1 <= r.size <= 4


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


def test_unknown_labeler_is_a_clear_error(tmp_path):
    folder = depot_folder(tmp_path)
    (folder / "family.yaml").write_text("labeler: optimall\n")
    with pytest.raises(ConfigError, match="labeler 'optimall' is not a planner mode"):
        run_stage(tmp_path, "stage=sample_problems", "run=t", f"families=[{folder}]")


def _stuck_family(tmp_path: Path) -> Path:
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
    return folder


def test_unsolvable_family_is_reported_and_others_go_on(tmp_path):
    folder = _stuck_family(tmp_path)
    # bw_hard, the family that goes on: it keeps what it drew (its 20-30 bin may stay short at 2 draws a problem
    # since its near draws, goals at most 16 steps away, leave that bin to the uniform half)
    m = run_stage(
        tmp_path,
        "stage=sample_problems",
        "run=t",
        f"families=[{folder},bw_hard]",
        "sample.n=6",
        "sample.max_draws_per_problem=2",
    )
    fams = m["summary"]["families"]
    assert fams["stuck"]["problems"] == 0 and fams["stuck"]["unfilled"]
    assert fams["stuck"]["dropped"] == {"unsolvable": 12} and fams["stuck"]["draws"] == 12
    assert fams["bw_hard"]["problems"] >= 5  # every bin but at most the one left to chance
    assert m["summary"]["failed_families"] == ["stuck"]
    stuck = [r for r in rejected(tmp_path) if r.family == "stuck"]
    assert len(stuck) == 12 and all(r.reason is Reason.UNSOLVABLE and "unsolvable" in r.detail for r in stuck)


def test_every_family_failing_fails_the_stage(tmp_path):
    from pipeline.errors import StageFailed

    folder = _stuck_family(tmp_path)
    with pytest.raises(StageFailed, match="no family produced a problem.*unsolvable"):
        run_stage(
            tmp_path,
            "stage=sample_problems",
            "run=t",
            f"families=[{folder}]",
            "sample.n=2",
            "sample.max_draws_per_problem=2",
        )


def test_bw_classic_keeps_a_plan_of_20_steps_and_labels_by_the_papers_intervals(tmp_path):
    """Roughly normal over 0-20 with 20 allowed: the closed last bin [18, 20] takes a problem of length 20."""
    m = run_stage(
        tmp_path,
        "stage=sample_problems",
        "run=t",
        "families=[bw_classic]",
        "sample.n=40",
        "+sample.counts.bw_classic={train: 40, eval: 0}",
    )
    fam = m["summary"]["families"]["bw_classic"]
    assert fam["unfilled"] == {} and fam["quotas"]["train"]["18-20"] == 1 and fam["quotas"]["train"]["10-12"] == 8
    recs = problems(tmp_path)
    assert len(recs) == 40 and {r.split for r in recs} == {"train"}
    assert {r.length_bin for r in recs} == {"0-10", "10-20"}
    assert all(r.length_bin == ("0-10" if r.reference_length < 10 else "10-20") for r in recs)
    assert all(2 <= r.reference_length <= 20 for r in recs)
    assert not [x for x in rejected(tmp_path) if x.reason == Reason.TOO_LONG and x.info["reference_length"] == 20]


def test_sample_counts_give_a_family_its_own_train_and_eval_counts(tmp_path):
    m = run_stage(
        tmp_path,
        "stage=sample_problems",
        "run=t",
        "families=[bw_hard]",
        "sample.n=50",
        "+sample.counts.bw_hard={train: 6, eval: 2}",
    )
    fam = m["summary"]["families"]["bw_hard"]
    assert sum(fam["quotas"]["train"].values()) == 6 and sum(fam["quotas"]["eval"].values()) == 2
    assert fam["problems"] == 8
    with pytest.raises(ConfigError, match="sample.counts.prepare_experiment.train=3: an unseen family"):
        run_stage(
            tmp_path,
            "stage=sample_problems",
            "run=u",
            "families=[prepare_experiment]",
            "+sample.counts.prepare_experiment={train: 3, eval: 2}",
        )


def test_sample_families_sizes_and_length_replace_the_folders_for_the_run(tmp_path):
    from support.small_bw import SAMPLE

    m = run_stage(tmp_path, "stage=sample_problems", "run=t", *SAMPLE)
    recs = problems(tmp_path)
    assert len(recs) == 12 and {p.size for p in recs} == {3}  # family.yaml says 3-8 blocks
    assert all(len(p.objects) == 3 and p.reference_length <= 8 for p in recs)
    assert {p.length_bin for p in recs} == {"0-10"}  # the labels given, not family.yaml's
    summary = m["summary"]["families"]["bw_classic"]
    assert summary["quotas"] == {"train": {"0-8": 8}, "eval": {"0-8": 4}} and summary["unfilled"] == {}
    p = recs[0]
    text = (stage_dir(tmp_path) / "pddl" / p.problem_file).read_text()
    assert len(task_of(tmp_path, p).strips.objects) == 3 and "b4" not in text


def test_a_bad_sample_families_entry_is_refused_naming_the_key(tmp_path):
    with pytest.raises(ConfigError) as err:
        run_stage(
            tmp_path,
            "stage=sample_problems",
            "run=t",
            "families=[bw_classic]",
            "+sample.families.bw_classic={sizes: {min: 4, max: 2}, sizez: 1}",
        )
    assert err.value.problems == [
        "sample.families.bw_classic.sizez: unknown key; known: sizes, length, generator_args",
        "sample.families.bw_classic.sizes={'min': 4, 'max': 2}: expected {min: N, max: M} with 1 <= N <= M",
    ]
    assert not stage_dir(tmp_path).exists()
