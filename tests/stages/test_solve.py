from __future__ import annotations

import json
import os
import random
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import datasets
import pytest
from support.paths import REPO
from support.pipeline_run import run_stage
from support.up_oracle import up_validate

from pipeline.errors import MissingUpstreamError
from pipeline.pddl import load_task
from pipeline.records import Problem, Reason, Rejection, Solution


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    out = tmp_path_factory.mktemp("solve")
    # 8 a family: enough for the plan kinds and variants, small enough for the fast suite (20 took 50 s)
    run_stage(out, "stage=sample_problems", "run=t", "families=[bw_hard,bw_align]", "sample.n=8")
    # planner.timeout 5: a variant search that finds nothing (wastar on a bw_align problem) gives up in 5 s, not 30
    manifest = run_stage(out, "stage=solve", "run=t", "workers=2", "planner.timeout=5")
    return out, manifest


def solutions(out: Path) -> list[Solution]:
    return [
        Solution.from_json(json.loads(x)) for x in (out / "t" / "solve" / "solutions.jsonl").read_text().splitlines()
    ]


def test_every_problem_has_optimal_and_ff_plans_and_variants(solved):
    out, manifest = solved
    sols = solutions(out)
    by_problem: dict[str, list[Solution]] = {}
    for s in sols:
        by_problem.setdefault(s.problem_id, []).append(s)
    assert len(by_problem) == 16
    for pid, plans in by_problem.items():
        kinds = [p.plan_kind for p in plans]
        assert kinds.count("optimal") == 1 and kinds.count("ff") == 1, pid
        optimal = next(p for p in plans if p.plan_kind == "optimal")
        assert all(p.length >= optimal.length for p in plans)
        assert optimal.length == optimal.reference_length
        variants = [tuple(p.plan) for p in plans if p.plan_kind == "suboptimal"]
        assert len(variants) == len(set(variants)) <= 2
        assert tuple(optimal.plan) not in variants
        ff = next(p for p in plans if p.plan_kind == "ff")
        assert (ff.same_as == "optimal") == (ff.plan == optimal.plan)
        # The defaults: LAMA's first plan, shortened by action elimination.
        assert ff.planner == "fast-downward:lama-first" and ff.length <= ff.length_raw
    assert manifest["counts"]["kept"] == len(sols) and manifest["counts"]["computed"] == 16
    assert manifest["summary"]["plans"]["optimal"] == 16


def test_traces_and_plans_check_out_with_unified_planning(solved):
    out, _ = solved
    stage = out / "t" / "sample_problems"
    problems = {
        p["id"]: Problem.from_json(p) for p in map(json.loads, (stage / "problems.jsonl").read_text().splitlines())
    }
    files = stage / "pddl"
    for s in random.Random(0).sample(solutions(out), 15):
        p = problems[s.problem_id]
        task = load_task(files / p.domain_file, files / p.problem_file)
        pairs = [(a.strip("()").split()[0], tuple(a.strip("()").split()[1:])) for a in s.plan]
        assert up_validate(task.problem, pairs).success
        assert len(s.states) == s.length + 1
        assert s.states[0] == task.strips.state_strings(task.strips.init)
        # each recorded state follows from the previous one by the recorded action
        strips = task.strips
        for action, before, after in zip(s.plan, s.states, s.states[1:], strict=False):
            name, *args = action.strip("()").split()
            a = strips.instantiate(name, tuple(args))
            state = strips.mask((x.strip("()").split()[0], tuple(x.strip("()").split()[1:])) for x in before)
            assert strips.state_strings(a.apply(state)) == after


def test_solutions_load_with_datasets(solved):
    out, _ = solved
    ds = datasets.load_dataset("json", data_files=str(out / "t" / "solve" / "solutions.jsonl"), split="train")
    assert len(ds) == len(solutions(out))
    assert {"problem_id", "family", "plan_kind", "plan", "length", "states", "reference_length"} <= set(ds.column_names)


def test_rerun_is_cached(solved):
    out, first = solved
    again = run_stage(out, "stage=solve", "run=t", "planner.timeout=5")
    assert again["counts"]["computed"] == 0 and again["counts"]["reused"] == 16
    assert again["counts"]["kept"] == len(solutions(out)) == first["counts"]["kept"]


def test_solve_needs_sample_problems(tmp_path):
    with pytest.raises(MissingUpstreamError, match="stage=sample_problems run=t"):
        run_stage(tmp_path, "stage=solve", "run=t")


def test_planner_failures_and_unsolved_problems_are_rejected(tmp_path):
    """A labelled plan that no longer replays, and planners with no time: every failure is a rejection."""
    run_stage(tmp_path, "stage=sample_problems", "run=t", "families=[bw_classic]", "sample.n=3")
    problems_file = tmp_path / "t" / "sample_problems" / "problems.jsonl"
    rows = [json.loads(x) for x in problems_file.read_text().splitlines()]
    rows[0]["reference_plan"] = rows[0]["reference_plan"][1:]  # no longer applies
    problems_file.write_text("".join(json.dumps(r) + "\n" for r in rows))
    # pyperplan cannot even start within a millisecond: every planner call times out.
    m = run_stage(
        tmp_path,
        "stage=solve",
        "run=t",
        "planner.mode=pyperplan",
        "planner.timeout=0.001",
        "solve.variant_modes=[pyperplan]",
    )
    rejected = [
        Rejection.from_json(json.loads(x))
        for x in (tmp_path / "t" / "solve" / "rejected.jsonl").read_text().splitlines()
    ]
    first = [r for r in rejected if r.problem_id == rows[0]["id"]]
    assert {r.reason for r in first} >= {Reason.INVALID_REFERENCE, Reason.UNSOLVED}
    assert {r.info["plan_kind"] for r in first if r.reason is Reason.TIMEOUT} == {"ff", "suboptimal"}
    assert all(r.family == "bw_classic" and r.key for r in rejected)
    assert m["counts"]["rejected_by_reason"]["unsolved"] == 1
    assert m["counts"]["kept"] == 2  # the other problems keep their labelled plans


def _plans(path: Path) -> list[dict]:
    """solutions.jsonl without the timings, which differ between any two runs."""
    return [{k: v for k, v in json.loads(x).items() if k != "seconds"} for x in path.read_text().splitlines()]


def _complete_lines(path: Path) -> int:
    lines = path.read_bytes().split(b"\n") if path.exists() else []
    return sum(1 for line in lines[:-1] if line.strip())  # the text after the last newline may be cut short


# slow (about 65 s on 2 cores): the fast suite keeps test_runner's interrupted-run resume; this is the real SIGKILL
@pytest.mark.slow
def test_a_killed_solve_resumes_without_losing_or_repeating_a_record(solved, tmp_path):
    """SIGKILL `python -m pipeline stage=solve` once its cache has a few problems; the rerun (with one
    worker, not two) reuses them, computes the rest, and writes the uninterrupted run's solutions."""
    out, first = solved
    shutil.copytree(out / "t" / "sample_problems", tmp_path / "k" / "sample_problems")
    cache = tmp_path / "k" / "solve" / "cache.jsonl"
    cmd = [sys.executable, "-m", "pipeline", "stage=solve", "run=k", f"outputs_dir={tmp_path}", "workers=2"]
    cmd.append("planner.timeout=5")  # as the fixture's run
    proc = subprocess.Popen(cmd, cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while _complete_lines(cache) < 3 and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
        assert proc.poll() is None, "solve finished before it could be killed"
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
    assert not (tmp_path / "k" / "solve" / "manifest.json").exists()
    done = _complete_lines(cache)
    assert 3 <= done < 16
    again = run_stage(tmp_path, "stage=solve", "run=k", "workers=1", "planner.timeout=5")
    assert again["counts"]["reused"] == done and again["counts"]["computed"] == 16 - done
    assert _plans(tmp_path / "k" / "solve" / "solutions.jsonl") == _plans(out / "t" / "solve" / "solutions.jsonl")
    keys = [json.loads(x)["key"] for x in cache.read_text().splitlines()]
    assert len(keys) == len(set(keys)) == 16
    assert again["counts"]["kept"] == first["counts"]["kept"]
    assert not list((tmp_path / "k" / "solve").glob(".*.tmp"))  # the killed run's half-written solutions


def test_one_and_two_workers_write_the_same_solutions(tmp_path):
    run_stage(tmp_path, "stage=sample_problems", "run=a", "families=[bw_classic]", "sample.n=6")
    shutil.copytree(tmp_path / "a" / "sample_problems", tmp_path / "b" / "sample_problems")
    run_stage(tmp_path, "stage=solve", "run=a", "workers=1")
    run_stage(tmp_path, "stage=solve", "run=b", "workers=2")
    one, two = (_plans(tmp_path / run / "solve" / "solutions.jsonl") for run in ("a", "b"))
    assert one == two and len(one) >= 12


def test_solve_ff_false_and_no_variants_writes_the_labelled_plans_without_a_planner(tmp_path, monkeypatch):
    from support.small_bw import NO_PLANNER, SAMPLE

    import pipeline.kinds.pddl.solve as solve_module

    run_stage(tmp_path, "stage=sample_problems", "run=t", *SAMPLE)

    def refuse(*args, **kwargs):
        raise AssertionError("a planner session was opened")

    monkeypatch.setattr(solve_module, "Session", refuse)  # workers=1: solve runs in this process
    manifest = run_stage(tmp_path, "stage=solve", "run=t", *SAMPLE, *NO_PLANNER)
    run = tmp_path / "t"
    problems = {
        p["id"]: p for p in map(json.loads, (run / "sample_problems" / "problems.jsonl").read_text().splitlines())
    }
    solutions = [json.loads(x) for x in (run / "solve" / "solutions.jsonl").read_text().splitlines()]
    assert manifest["counts"]["kept"] == len(solutions) == len(problems) == 12
    assert {s["problem_id"] for s in solutions} == set(problems)
    for s in solutions:
        p = problems[s["problem_id"]]
        assert s["plan_kind"] == "optimal" and s["plan"] == p["reference_plan"] and s["planner"] == p["labeler"]


def test_solve_eliminate_records_the_raw_length_of_every_planner_plan(tmp_path):
    run_stage(tmp_path, "stage=sample_problems", "run=t", "families=[bw_classic]", "sample.n=3")
    run_stage(tmp_path, "stage=solve", "run=t", "solve.eliminate=true")
    stage = tmp_path / "t" / "sample_problems"
    problems = {
        p["id"]: Problem.from_json(p) for p in map(json.loads, (stage / "problems.jsonl").read_text().splitlines())
    }
    sols = solutions(tmp_path)
    planned = [s for s in sols if s.plan_kind != "optimal" and not s.best_known]
    assert planned and all(s.length_raw is not None and s.length <= s.length_raw for s in planned)
    assert all(s.length_raw is None for s in sols if s not in planned)  # the labelled plans are left as labelled
    for s in planned:
        p = problems[s.problem_id]
        task = load_task(stage / "pddl" / p.domain_file, stage / "pddl" / p.problem_file)
        pairs = [(a.strip("()").split()[0], tuple(a.strip("()").split()[1:])) for a in s.plan]
        assert up_validate(task.problem, pairs).success and len(s.states) == s.length + 1
