"""A benchmark as users bring it: a plain PDDL folder (IPC, PlanBench) read, labelled and evaluated on."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from support.pipeline_run import config, run_stage

from pipeline.benchmark_folder import LabelJob, folder_tasks, label_problem
from pipeline.errors import ConfigError, InputFileError
from pipeline.stages.benchmark import Benchmark
from pipeline.stages.evaluate import Evaluate

FOLDERS = Path(__file__).resolve().parents[1] / "fixtures" / "benchmark_folders"
IPC, PLANBENCH = FOLDERS / "ipc_blocks", FOLDERS / "planbench"
LABELS = {"mode": "optimal", "timeout": 10.0, "fallback_mode": "ff", "fallback_timeout": 10.0, "bins": [0, 10, 20]}


def problems_folder(root: Path) -> Path:
    """domain.pddl with the problems under problems/ (the layout of a family folder)."""
    folder = root / "bw"
    (folder / "problems").mkdir(parents=True)
    shutil.copy(IPC / "domain.pddl", folder)
    for p in sorted(IPC.glob("prob*.pddl")):
        shutil.copy(p, folder / "problems")
    return folder


def per_problem_folder(root: Path) -> Path:
    """IPC's domain-per-problem layouts side by side: domain_pNN.pddl, domain-pNN.pddl and pNN-domain.pddl."""
    folder = root / "per_problem"
    folder.mkdir()
    domain = (IPC / "domain.pddl").read_text()
    problems = sorted(IPC.glob("prob*.pddl"))
    for name, domain_name, problem in zip(
        ("p01.pddl", "p02.pddl", "p03-airport1-p1.pddl"),
        ("domain_p01.pddl", "domain-p02.pddl", "p03-domain.pddl"),
        problems,
        strict=True,
    ):
        shutil.copy(problem, folder / name)
        (folder / domain_name).write_text(domain)
    return folder


def test_one_domain_for_every_problem_in_each_layout(tmp_path):
    ipc = folder_tasks(IPC)
    assert [(t.id, t.domain_file, t.problem_file) for t in ipc] == [
        ("probBLOCKS-4-0", "domain.pddl", "probBLOCKS-4-0.pddl"),
        ("probBLOCKS-4-1", "domain.pddl", "probBLOCKS-4-1.pddl"),
        ("probBLOCKS-5-0", "domain.pddl", "probBLOCKS-5-0.pddl"),
    ]
    assert {t.family for t in ipc} == {"blocks"}  # the domain's own name
    nested = folder_tasks(problems_folder(tmp_path))
    assert [t.problem_file for t in nested] == [f"problems/{t.problem_file}" for t in ipc]
    assert [t.key for t in nested] == [t.key for t in ipc]  # the same files: the same content keys
    planbench = folder_tasks(PLANBENCH)
    assert [t.id for t in planbench] == ["instance-1", "instance-2", "instance-3"]
    assert {(t.family, t.domain_file) for t in planbench} == {("blocksworld-4ops", "generated_domain.pddl")}


def test_a_domain_is_known_by_its_content_not_its_name(tmp_path):
    folder = tmp_path / "renamed"
    shutil.copytree(IPC, folder)
    (folder / "domain.pddl").rename(folder / "bw-4ops.pddl")
    assert {t.domain_file for t in folder_tasks(folder)} == {"bw-4ops.pddl"}


def test_a_domain_per_problem_is_paired_by_its_name(tmp_path):
    tasks = folder_tasks(per_problem_folder(tmp_path))
    assert {t.problem_file: t.domain_file for t in tasks} == {
        "p01.pddl": "domain_p01.pddl",
        "p02.pddl": "domain-p02.pddl",
        "p03-airport1-p1.pddl": "p03-domain.pddl",
    }


def test_problems_of_the_same_name_in_two_subfolders_get_ids_by_path(tmp_path):
    folder = tmp_path / "two"
    for sub in ("a", "b"):
        (folder / sub).mkdir(parents=True)
        shutil.copy(IPC / "probBLOCKS-4-0.pddl", folder / sub / "p.pddl")
    shutil.copy(IPC / "domain.pddl", folder)
    assert [t.id for t in folder_tasks(folder)] == ["a-p", "b-p"]


@pytest.mark.parametrize(
    ("setup", "message"),
    [
        (lambda f: (f / "domain.pddl").unlink(), r"ipc_blocks: no domain file among its 3 problem file\(s\)"),
        (lambda f: (f / "notes.pddl").write_text("just some notes\n"), r"notes.pddl:1: neither a domain nor a problem"),
        (
            lambda f: (f / "probBLOCKS-4-1.pddl").write_text(
                (f / "probBLOCKS-4-1.pddl").read_text().replace("(:domain BLOCKS)", "(:domain logistics)")
            ),
            r"probBLOCKS-4-1.pddl:2: \(:domain logistics\) names another domain than .*domain.pddl defines \(blocks\)",
        ),
        (
            lambda f: [p.unlink() for p in f.glob("prob*.pddl")],
            r"ipc_blocks: a domain \(domain.pddl\) but no problem file",
        ),
        (
            lambda f: (
                shutil.copy(f / "domain.pddl", f / "b-domain.pddl"),
                (f / "domain.pddl").rename(f / "a-domain.pddl"),
            ),
            r"probBLOCKS-4-0.pddl: which domain\? .* holds several \(a-domain.pddl, b-domain.pddl\)",
        ),
    ],
    ids=["no domain", "neither", "mismatch", "no problem", "two domains"],
)
def test_a_bad_folder_is_one_line_naming_the_file(tmp_path, setup, message):
    folder = tmp_path / "ipc_blocks"
    shutil.copytree(IPC, folder)
    setup(folder)
    with pytest.raises(InputFileError, match=message) as err:
        folder_tasks(folder)
    assert "\n" not in str(err.value)


def test_an_empty_folder_and_a_missing_one_are_refused(tmp_path):
    with pytest.raises(InputFileError, match=r"no \.pddl file in it"):
        folder_tasks(tmp_path)
    with pytest.raises(InputFileError, match="no such folder"):
        folder_tasks(tmp_path / "nowhere")


def test_a_problem_that_does_not_parse_names_its_file_and_line(tmp_path):
    folder = tmp_path / "broken"
    shutil.copytree(IPC, folder)
    path = folder / "probBLOCKS-4-1.pddl"
    path.write_text(path.read_text().replace("(ON A D)", "(ON A D E)"))
    task = next(t for t in folder_tasks(folder) if t.problem_file == path.name)
    with pytest.raises(InputFileError, match=r"probBLOCKS-4-1.pddl:\d+") as err:
        label_problem(LabelJob(str(folder), task, LABELS, 1024))
    assert "\n" not in str(err.value)


def test_evaluate_hashes_the_label_settings_only_for_a_plain_folder(tmp_path):
    plain = config(tmp_path, "stage=evaluate", f"eval.benchmark={IPC}")
    assert "eval.labels" not in Evaluate().config_ignored(plain)
    assert "eval.labels" in Evaluate().config_ignored(config(tmp_path, "stage=evaluate"))


def test_benchmark_hashes_the_import_keys_only_when_it_imports(tmp_path):
    # drawing the sets: a run drawn before the keys existed is still complete
    drawn = Benchmark().config_ignored(config(tmp_path, "stage=benchmark"))
    assert {"benchmark.folder", "benchmark.labels"} <= set(drawn)
    imported = Benchmark().config_ignored(config(tmp_path, "stage=benchmark", f"benchmark.folder={IPC}"))
    assert "benchmark.labels" not in imported and {"benchmark.sets", "sample.seed"} <= set(imported)


def test_eval_labels_follow_benchmark_labels_unless_set(tmp_path):
    cfg = config(tmp_path, "stage=evaluate", "benchmark.labels.timeout=3", "eval.labels.fallback_mode=lama")
    assert cfg.eval.labels.timeout == 3 and cfg.eval.labels.fallback_mode == "lama"
    assert cfg.benchmark.labels.fallback_mode == "ff"


def test_evaluate_refuses_a_bad_plain_folder_before_it_runs(tmp_path):
    folder = tmp_path / "bad"
    shutil.copytree(IPC, folder)
    (folder / "domain.pddl").unlink()
    with pytest.raises(ConfigError, match=r"eval.benchmark=.*bad: no domain file among its 3"):
        run_stage(tmp_path, "stage=evaluate", "run=x", "eval.models=[planner]", f"eval.benchmark={folder}")
    with pytest.raises(ConfigError, match=r"benchmark.folder=.*bad: no domain file among its 3"):
        run_stage(tmp_path, "stage=benchmark", "run=x", f"benchmark.folder={folder}")


@pytest.mark.slow
def test_evaluate_on_a_plain_folder_scores_the_planner_and_labels_once(tmp_path):
    folder = problems_folder(tmp_path)
    args = ("stage=evaluate", "run=byob", "eval.models=[planner]", f"eval.benchmark={folder}")
    m = run_stage(tmp_path, *args)
    assert m["summary"]["problems"] == 3 and m["summary"]["references"] == {"optimal": 3}
    assert "sample_problems" not in m["upstream"]
    summary = json.loads((tmp_path / "byob" / "evaluate" / "summary.json").read_text())
    assert summary["models"]["planner"]["overall"]["success_rate"] == 1.0
    assert summary["families"] == {"blocks": "unseen"}
    results = [json.loads(x) for x in (tmp_path / "byob" / "evaluate" / "results.jsonl").read_text().splitlines()]
    # optimal lengths of IPC 2000's blocks 4-0, 4-1 and 5-0
    assert {r["problem_id"]: r["reference_length"] for r in results} == {
        "probBLOCKS-4-0": 6,
        "probBLOCKS-4-1": 10,
        "probBLOCKS-5-0": 12,
    }
    # a rerun labels nothing again and answers nothing again
    again = run_stage(tmp_path, *args, "force=false")
    assert again["counts"]["computed"] == 0
    # eval.limit applies before labelling: the problems it leaves out cost no planner call
    first = run_stage(
        tmp_path, "stage=evaluate", "run=one", "eval.models=[planner]", f"eval.benchmark={IPC}", "eval.limit=1"
    )
    assert first["summary"]["problems"] == 1 and first["counts"]["computed"] == 2  # one label, one answer


@pytest.mark.slow
def test_no_plan_in_time_gives_the_best_known_and_none_says_so(tmp_path):
    folder = tmp_path / "bw"
    shutil.copytree(PLANBENCH, folder)
    # instance-4 cannot be solved: a block on itself
    (folder / "instance-4.pddl").write_text((folder / "instance-2.pddl").read_text().replace("(on c a)", "(on a a)"))
    tasks = {t.id: t for t in folder_tasks(folder)}
    quick = {**LABELS, "timeout": 0.001}  # the optimal search has no time (cut in its translation): ff's plan is kept
    best = label_problem(LabelJob(str(folder), tasks["instance-1"], quick, 1024)).records[0]
    assert best.data["reference"] == "best-known" and not best.optimal and best.optimal_length is None
    assert best.reference_length >= 6 and best.labeler.startswith("fast-downward:ff (optimal search: ")
    none = label_problem(LabelJob(str(folder), tasks["instance-4"], LABELS, 1024)).records[0]
    assert none.data["reference"] == "none" and none.reference_length == 0 and none.length_bin == "unlabelled"
    assert none.labeler.startswith("none (")


@pytest.mark.slow
def test_stage_benchmark_imports_a_planbench_folder_for_any_run(tmp_path):
    m = run_stage(tmp_path, "stage=benchmark", "run=pb", f"benchmark.folder={PLANBENCH}")
    assert m["summary"]["problems"] == 3 and m["summary"]["references"] == {"optimal": 3}
    bench = tmp_path / "pb" / "benchmark"
    records = [json.loads(x) for x in (bench / "problems.jsonl").read_text().splitlines()]
    assert {r["problem_file"] for r in records} == {f"problems/blocksworld-4ops/instance-{i}.pddl" for i in (1, 2, 3)}
    assert (bench / "pddl" / "domains" / "blocksworld-4ops" / "generated_domain.pddl").read_text() == (
        PLANBENCH / "generated_domain.pddl"
    ).read_text()
    assert {r["data"]["source"] for r in records} == {f"instance-{i}.pddl" for i in (1, 2, 3)}
    assert sorted(r["reference_length"] for r in records) == [2, 6, 8]
    again = run_stage(tmp_path, "stage=benchmark", "run=pb", f"benchmark.folder={PLANBENCH}", "force=true")
    assert again["counts"]["computed"] == 3  # force redoes the labels ...
    e = run_stage(tmp_path, "stage=evaluate", "run=other", "eval.models=[planner]", f"eval.benchmark={bench}")
    assert e["summary"]["models"]["planner"]["success_rate"] == 1.0  # ... and the folder evaluates as any benchmark


def test_the_cost_estimate_counts_a_plain_folders_problems(tmp_path):
    cfg = config(tmp_path, "stage=evaluate", "eval.models=[sft,planner]", f"eval.benchmark={IPC}")
    assert [(r.row, r.generations) for r in Evaluate().cost(cfg)] == [("sft", 3)]
    limited = config(tmp_path, "stage=evaluate", "eval.models=[sft]", f"eval.benchmark={IPC}", "eval.limit=2")
    assert [r.generations for r in Evaluate().cost(limited)] == [2]


def test_domain_pddl_is_the_folders_domain_beside_another(tmp_path):
    # IPC's schedule and miconic-fulladl keep orig-domain.pddl beside the domain.pddl the track ran.
    folder = tmp_path / "ipc_blocks"
    shutil.copytree(IPC, folder)
    shutil.copy(folder / "domain.pddl", folder / "orig-domain.pddl")
    assert {t.domain_file for t in folder_tasks(folder)} == {"domain.pddl"}
