from __future__ import annotations

import json
import random
from pathlib import Path

import datasets
import pytest

from pipeline.errors import MissingUpstreamError
from pipeline.pddl import load_task
from support.pipeline_run import run_stage
from support.up_oracle import up_validate


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    out = tmp_path_factory.mktemp("solve")
    run_stage(out, "stage=sample_problems", "run=t", "families=[bw_hard,bw_align]", "sample.n=20")
    manifest = run_stage(out, "stage=solve", "run=t", "workers=2")
    return out, manifest


def solutions(out: Path) -> list[dict]:
    return [json.loads(x) for x in (out / "t" / "solve" / "solutions.jsonl").read_text().splitlines()]


def test_every_problem_has_optimal_and_ff_plans_and_variants(solved):
    out, manifest = solved
    sols = solutions(out)
    by_problem: dict[str, list[dict]] = {}
    for s in sols:
        by_problem.setdefault(s["problem_id"], []).append(s)
    assert len(by_problem) == 40
    for pid, plans in by_problem.items():
        kinds = [p["kind"] for p in plans]
        assert kinds.count("optimal") == 1 and kinds.count("ff") == 1, pid
        optimal = next(p for p in plans if p["kind"] == "optimal")
        assert all(p["length"] >= optimal["length"] for p in plans)
        assert optimal["length"] == optimal["optimal_length"]
        variants = [tuple(p["plan"]) for p in plans if p["kind"] == "suboptimal"]
        assert len(variants) == len(set(variants)) <= 2
        assert tuple(optimal["plan"]) not in variants
    assert manifest["counts"]["records"] == len(sols)


def test_traces_and_plans_check_out_with_unified_planning(solved):
    out, _ = solved
    stage = out / "t" / "sample_problems"
    problems = {json.loads(x)["id"]: json.loads(x) for x in (stage / "problems.jsonl").read_text().splitlines()}
    sample = random.Random(0).sample(solutions(out), 15)
    for s in sample:
        p = problems[s["problem_id"]]
        task = load_task(stage / p["domain_file"], stage / p["problem_file"])
        pairs = [(a.strip("()").split()[0], tuple(a.strip("()").split()[1:])) for a in s["plan"]]
        assert up_validate(task.problem, pairs).success
        assert len(s["states"]) == s["length"] + 1
        assert s["states"][0] == task.strips.state_strings(task.strips.init)
        # each recorded state follows from the previous one by the recorded action
        strips = task.strips
        for action, before, after in zip(s["plan"], s["states"], s["states"][1:]):
            name, *args = action.strip("()").split()
            a = strips.instantiate(name, tuple(args))
            state = strips.mask(tuple([x.strip("()").split()[0], tuple(x.strip("()").split()[1:])]) for x in before)
            assert strips.state_strings(a.apply(state)) == after


def test_solutions_load_with_datasets(solved):
    out, _ = solved
    ds = datasets.load_dataset("json", data_files=str(out / "t" / "solve" / "solutions.jsonl"), split="train")
    assert len(ds) == len(solutions(out))
    assert {"problem_id", "family", "kind", "plan", "length", "states"} <= set(ds.column_names)


def test_rerun_is_cached(solved):
    out, _ = solved
    again = run_stage(out, "stage=solve", "run=t")
    assert again["counts"]["problems_computed"] == 0
    assert again["counts"]["records"] == len(solutions(out))


def test_solve_needs_sample_problems(tmp_path):
    with pytest.raises(MissingUpstreamError, match="stage=sample_problems run=t"):
        run_stage(tmp_path, "stage=solve", "run=t")
