"""benchmark: fixed test sets drawn once by seed on the reference domains, evaluated with eval.benchmark."""

from __future__ import annotations

import hashlib
import json
import shutil
from collections import Counter
from pathlib import Path

import pytest
from support.pipeline_run import run_stage

from pipeline.errors import ConfigError
from pipeline.records import Problem

REPO = Path(__file__).resolve().parents[2]


def sets(unseen: Path) -> tuple[str, ...]:
    """Small sets: bw_classic by its family.yaml, bw_hard per task type, an unseen family (a bw_classic copy:
    the household planners label too slowly for a unit test)."""
    return (
        "~benchmark.sets",
        (
            "+benchmark.sets={bw_classic: {n: 4, per_task_type: null, lengths: family},"
            " bw_hard: {n: null, per_task_type: {stack: 2, unstack: 1}, lengths: uniform},"
            f" {unseen}: {{n: 2, per_task_type: null, lengths: uniform}}}}"
        ),
    )


def unseen_family(root: Path) -> Path:
    folder = root / "unseen_bw"
    shutil.copytree(REPO / "domains" / "bw_classic", folder)
    text = (folder / "family.yaml").read_text().replace("family_split: seen", "family_split: unseen")
    (folder / "family.yaml").write_text(text)
    return folder


def files(folder: Path) -> dict[str, str]:
    """Every file of a benchmark (problems.jsonl and pddl/) -> its content hash."""
    paths = [folder / "problems.jsonl", *sorted((folder / "pddl").rglob("*.pddl"))]
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest() for p in paths}


def problems(folder: Path) -> list[Problem]:
    return [Problem.from_json(json.loads(x)) for x in (folder / "problems.jsonl").read_text().splitlines()]


@pytest.fixture(scope="module")
def bench(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    unseen = unseen_family(out)
    manifest = run_stage(out, "stage=benchmark", "run=ref", "gen_domains.source=reference", *sets(unseen))
    return out, manifest, sets(unseen)


def test_counts_per_family_and_task_type_all_for_evaluation(bench):
    out, manifest, _ = bench
    recs = problems(out / "ref" / "benchmark")
    assert Counter((p.family, p.task_type) for p in recs if p.family == "bw_hard") == {
        ("bw_hard", "stack"): 2,
        ("bw_hard", "unstack"): 1,
    }
    assert Counter(p.family for p in recs) == {"bw_classic": 4, "bw_hard": 3, "unseen_bw": 2}
    assert {p.split for p in recs} == {"eval"} and len({p.id for p in recs}) == len(recs)
    assert {p.family_split for p in recs if p.family == "unseen_bw"} == {"unseen"}
    drawn = manifest["summary"]["sets"]
    assert drawn["bw_hard"]["task_types"]["stack"]["quotas"] == {"eval": {"0-10": 1, "10-20": 1, "20-30": 0, "30+": 0}}
    assert manifest["summary"]["short_sets"] == []
    # uniform over the benchmark's bins; bw_classic as its family.yaml (labels 0-10 / 10-20, lengths up to 20)
    assert {p.length_bin for p in recs if p.family == "bw_hard" and p.task_type == "stack"} == {"0-10", "10-20"}
    assert all(p.length_bin in ("0-10", "10-20") and p.reference_length <= 20 for p in recs if p.family == "bw_classic")


def test_the_same_benchmark_whatever_gen_domains_made(bench, tmp_path):
    out, _, small = bench
    reference = files(out / "ref" / "benchmark")
    # Another run whose gen_domains wrote a different domain, which sample_problems uses ...
    run_stage(tmp_path, "stage=gen_domains", "run=gen", "families=[bw_classic]", "gen_domains.source=reference")
    generated = tmp_path / "gen" / "gen_domains" / "pddl" / "bw_classic" / "domain.pddl"
    generated.write_text("; a run's own domain, not the reference\n" + generated.read_text())
    m = run_stage(tmp_path, "stage=sample_problems", "run=gen", "families=[bw_classic]", "sample.n=3")
    assert m["summary"]["families"]["bw_classic"]["domain"] == str(generated)
    # ... and gen_domains.source=learn: the benchmark is the same files, byte for byte.
    run_stage(tmp_path, "stage=benchmark", "run=gen", "gen_domains.source=learn", *small)
    assert files(tmp_path / "gen" / "benchmark") == reference
    domain = (tmp_path / "gen" / "benchmark" / "pddl" / "domains" / "bw_classic" / "domain.pddl").read_text()
    assert domain == (Path(__file__).parents[2] / "domains" / "bw_classic" / "domain.pddl").read_text()


def test_the_seed_changes_the_draws(bench, tmp_path):
    out, _, _ = bench
    one = ("~benchmark.sets", "+benchmark.sets={bw_classic: {n: 4, per_task_type: null, lengths: family}}")
    run_stage(tmp_path, "stage=benchmark", "run=s", "benchmark.seed=1", *one)
    drawn = {p.id for p in problems(tmp_path / "s" / "benchmark")}
    assert drawn and drawn != {p.id for p in problems(out / "ref" / "benchmark") if p.family == "bw_classic"}


def test_a_set_is_checked(tmp_path):
    with pytest.raises(ConfigError) as err:
        run_stage(
            tmp_path,
            "stage=benchmark",
            "run=x",
            "~benchmark.sets",
            "+benchmark.sets={bw_hard: {n: 3, per_task_type: {fly: 2}, lengths: uniform},"
            " bw_align: {n: null, per_task_type: {fly: 1}, lengths: uniform}}",
        )
    text = str(err.value)
    assert "benchmark.sets.bw_hard: give exactly one of n and per_task_type" in text
    assert "benchmark.sets.bw_align.per_task_type: unknown task type(s) fly" in text


def test_evaluate_reads_the_benchmark_of_another_run(bench, tmp_path):
    out, _, _ = bench
    folder = out / "ref" / "benchmark"
    # No sample_problems in this run: every problem comes from the benchmark folder, all evaluated.
    m = run_stage(tmp_path, "stage=evaluate", "run=e", "eval.models=[planner]", f"eval.benchmark={folder}")
    results = [json.loads(x) for x in (tmp_path / "e" / "evaluate" / "results.jsonl").read_text().splitlines()]
    assert sorted(r["problem_id"] for r in results) == sorted(p.id for p in problems(folder))
    assert "sample_problems" not in m["upstream"]
    summary = json.loads((tmp_path / "e" / "evaluate" / "summary.json").read_text())
    assert summary["families"] == {"bw_classic": "seen", "bw_hard": "seen", "unseen_bw": "unseen"}
    # the same problems copied elsewhere: the answers are reused (keyed by content, not by path)
    copy = tmp_path / "copy"
    shutil.copytree(folder, copy)
    again = run_stage(tmp_path, "stage=evaluate", "run=e", "eval.models=[planner]", f"eval.benchmark={copy}")
    assert again["counts"]["computed"] == 0 and again["counts"]["reused"] == len(results)
    # a problem file changed in place: that answer is asked again
    p = problems(copy)[0]
    path = copy / "pddl" / p.problem_file
    path.write_text(path.read_text() + "\n; edited\n")
    third = run_stage(
        tmp_path, "stage=evaluate", "run=e", "eval.models=[planner]", f"eval.benchmark={copy}", "force=false"
    )
    assert third["counts"]["computed"] == 1


def test_evaluate_on_the_runs_own_benchmark_hashes_it_and_refuses_a_folder_that_is_none(bench, tmp_path):
    out, _, _ = bench
    own = out / "ref" / "benchmark"
    m = run_stage(out, "stage=evaluate", "run=ref", "eval.models=[planner]", f"eval.benchmark={own}", "eval.limit=1")
    assert "benchmark" in m["upstream"] and m["summary"]["problems"] == 3  # eval.limit per family
    with pytest.raises(ConfigError, match="eval.benchmark=.*expected a benchmark folder with problems.jsonl"):
        run_stage(tmp_path, "stage=evaluate", "run=x", "eval.models=[planner]", f"eval.benchmark={tmp_path}")


def test_eval_extract_is_handed_to_the_episode_and_keys_the_answers(bench, tmp_path, monkeypatch):
    from pipeline.kinds.pddl import PddlKind

    out, _, _ = bench
    folder = out / "ref" / "benchmark"
    seen: list = []
    episode = PddlKind.episode
    monkeypatch.setattr(
        PddlKind,
        "episode",
        lambda self, p, f, params: seen.append(params.get("extract")) or episode(self, p, f, params),
    )
    args = ("stage=evaluate", "run=x", "eval.models=[planner]", f"eval.benchmark={folder}", "eval.limit=1")
    first = run_stage(tmp_path, *args)
    assert first["counts"]["computed"] == 3 and set(seen) == {"lenient"}
    strict = run_stage(tmp_path, *args, "eval.extract=strict")
    assert strict["counts"]["computed"] == 3 and seen[-1] == "strict"  # scored answers: not reused across readers
    with pytest.raises(ConfigError, match="eval.extract='loose'"):
        run_stage(tmp_path, *args, "eval.extract=loose")
