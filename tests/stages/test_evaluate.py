"""evaluate: model rows and the planner row on the held-out problems, scored by the validator."""

from __future__ import annotations

import json
import time
from pathlib import Path

import pytest
from support.pipeline_run import run_stage

from pipeline.errors import LLMError, MissingUpstreamError
from pipeline.pddl import load_task

FAMILIES = "families=[bw_classic,prepare_experiment]"


@pytest.fixture(scope="module")
def sampled(tmp_path_factory):
    out = tmp_path_factory.mktemp("eval")
    run_stage(out, "stage=sample_problems", "run=t", FAMILIES, "sample.n=10")
    problems = [json.loads(x) for x in (out / "t" / "sample_problems" / "problems.jsonl").read_text().splitlines()]
    return out, problems


def _results(out: Path) -> list[dict]:
    return [json.loads(x) for x in (out / "t" / "evaluate" / "results.jsonl").read_text().splitlines()]


def _eval_set(problems: list[dict]) -> list[dict]:
    return [p for p in problems if p["family_split"] == "unseen" or p["split"] == "eval"]


def test_the_planner_row_succeeds_on_every_problem_it_solves(sampled):
    out, problems = sampled
    manifest = run_stage(out, "stage=evaluate", "run=t", FAMILIES, "eval.models=[planner]")
    results = _results(out)
    assert {r["problem_id"] for r in results} == {p["id"] for p in _eval_set(problems)}
    solved = [r for r in results if r["finish_reason"] == "solved"]
    assert solved and all(r["success"] for r in solved)
    summary = json.loads((out / "t" / "evaluate" / "summary.json").read_text())
    assert summary["families"] == {"bw_classic": "seen", "prepare_experiment": "unseen"}
    assert summary["models"]["planner"]["overall"]["success_rate"] == len(solved) / len(results)
    assert manifest["summary"]["models"]["planner"]["n"] == len(results)


def test_model_answers_are_scored_by_the_validator(sampled, tmp_path):
    out, problems = sampled
    target = next(p for p in _eval_set(problems) if p["family"] == "bw_classic")
    right = "<FINAL>\n" + "\n".join(target["reference_plan"]) + "\n</FINAL>"
    goal = " ".join(target["goal"])
    replay = tmp_path / "answers.jsonl"
    replay.write_text(
        "".join(
            json.dumps(x) + "\n"
            for x in [
                {"match": f"Goal State: {goal}\n", "answer": "Thinking...\n" + right},
                {"match": "", "answer": "I am not sure. <FINAL>\n(teleport everything)\n</FINAL>"},
            ]
        )
    )
    args = [
        "stage=evaluate",
        "run=t",
        FAMILIES,
        "eval.models=[llm]",
        f"llm.replay_file={replay}",
        "eval.baselines=[plain,prompt_cot,pass_k]",
        "eval.k=2",
    ]
    run_stage(out, *args, "force=true")
    results = _results(out)
    plain = {r["problem_id"]: r for r in results if r["model"] == "replay"}
    assert plain[target["id"]]["success"] and plain[target["id"]]["tokens"] > 0
    others = [r for pid, r in plain.items() if pid != target["id"]]
    assert others and not any(r["success"] for r in others)
    assert all("unknown action" in r["reason"] for r in others)
    assert {r["model"] for r in results} == {
        "replay",
        "replay+prompt_cot",
        "replay+pass@2",
    }
    assert sum(1 for r in results if r["model"] == "replay+pass@2") == 2 * len(plain)
    summary = json.loads((out / "t" / "evaluate" / "summary.json").read_text())
    assert summary["models"]["replay"]["overall"]["success_rate"] == pytest.approx(1 / len(plain), abs=1e-4)
    fam = summary["models"]["replay"]["by_family"]["bw_classic"]
    n_bw = sum(1 for p in _eval_set(problems) if p["family"] == "bw_classic")
    assert fam["n"] == n_bw and fam["success_rate"] == pytest.approx(1 / n_bw, abs=1e-4)
    # a rerun resumes from the stored answers: the replay file is not read again
    replay.unlink()
    run_stage(out, *args)
    assert _results(out) == results


def test_a_tiny_model_folder_answers_and_is_scored(sampled, tmp_path):
    from pipeline.models.tiny import build_tiny_model

    out, _problems = sampled
    model = build_tiny_model(
        tmp_path / "tiny",
        ["(pick-up a) <FINAL> </FINAL> (on a b)"],
        vocab_size=300,
        init_std=0.2,
    )
    run_stage(
        out,
        "stage=evaluate",
        "run=t",
        FAMILIES,
        f"eval.models=[{model}]",
        "eval.max_new_tokens=8",
        "eval.limit=2",
        "force=true",
    )
    results = _results(out)
    assert len(results) == 3 and all(r["model"] == "tiny" and r["model_kind"] == "path" for r in results)
    assert all(0 < r["tokens"] <= 8 and r["reason"] for r in results)  # gibberish fails, with a reason


def test_an_unreachable_endpoint_fails_fast(sampled):
    out, _ = sampled
    t0 = time.monotonic()
    with pytest.raises(LLMError, match="cannot reach|refused|connect"):
        run_stage(
            out,
            "stage=evaluate",
            "run=t",
            FAMILIES,
            "eval.models=[llm]",
            "llm=openai",
            "llm.model=m",
            "llm.base_url=http://127.0.0.1:9/v1",
            "eval.limit=1",
            "force=true",
        )
    assert time.monotonic() - t0 < 20


def test_a_trained_row_without_its_stage_names_it(sampled):
    out, _ = sampled
    with pytest.raises(MissingUpstreamError, match="stage=dpo"):
        run_stage(out, "stage=evaluate", "run=t", FAMILIES, "eval.models=[dpo]")


def test_the_prompt_is_the_papers_evaluation_prompt(sampled, tmp_path):
    out, problems = sampled
    replay = tmp_path / "answers.jsonl"
    replay.write_text(
        json.dumps(
            {"match": "### General request###\n\nYour task is to predict a set of actions", "answer": "<FINAL></FINAL>"}
        )
        + "\n"
    )
    run_stage(
        out,
        "stage=evaluate",
        "run=t",
        FAMILIES,
        "eval.models=[llm]",
        f"llm.replay_file={replay}",
        "eval.limit=1",
        "force=true",
    )
    results = _results(out)
    assert results and all(r["reason"].startswith("empty plan") for r in results)
    p = next(p for p in problems if p["id"] == results[0]["problem_id"])
    files = out / "t" / "sample_problems" / "pddl"
    task = load_task(files / p["domain_file"], files / p["problem_file"])
    assert not task.strips.is_goal(task.strips.init)


def test_a_failed_request_is_scored_but_asked_again_on_the_next_run(sampled):
    from llm.llm_server import ScriptedServer

    out, problems = sampled
    n = len(_eval_set(problems))
    args = [
        "stage=evaluate",
        "run=t",
        FAMILIES,
        "eval.models=[llm]",
        "llm=openai",
        "llm.model=m",
        "llm.max_retries=0",
        "llm.concurrency=1",
    ]
    with ScriptedServer(script=[("status", 500)], default=("ok", "no plan here")) as srv:
        m = run_stage(out, *args, f"llm.base_url={srv.url}", "force=true")
        assert len(srv.requests) == n and m["counts"]["transient"] == 1
        failed = [r for r in _results(out) if r["finish_reason"] == "error"]
        assert len(failed) == 1 and failed[0]["reason"].startswith("generation failed")
        m = run_stage(out, *args, f"llm.base_url={srv.url}")
        assert len(srv.requests) == n + 1 and m["counts"]["transient"] == 0  # only the failed one again
        assert m["counts"]["reused"] == n - 1 and m["counts"]["computed"] == 1


def test_with_cot_format_compact_models_are_asked_the_compact_prompt_and_scored(tmp_path):
    from support.pipeline_run import config
    from support.small_bw import SAMPLE

    from pipeline.cot.compact import plan_answer
    from pipeline.kinds import kind
    from pipeline.records import Problem
    from pipeline.runner import is_complete
    from pipeline.stages import registry

    run_stage(tmp_path, "stage=sample_problems", "run=t", *SAMPLE)
    pddl = tmp_path / "t" / "sample_problems" / "pddl"
    rows = (tmp_path / "t" / "sample_problems" / "problems.jsonl").read_text().splitlines()
    held_out = [p for p in (Problem.from_json(json.loads(x)) for x in rows) if p.split == "eval"]
    right = held_out[:3]  # the replay answers these from their compact prompts, the last one wrongly
    replay = tmp_path / "answers.jsonl"
    replay.write_text(
        "".join(
            json.dumps(x) + "\n"
            for x in [
                *(
                    {
                        "match": kind("pddl").prompt(p, pddl, "compact")[1]["content"],
                        "answer": plan_answer(p.reference_plan),
                    }
                    for p in right
                ),
                {"match": "", "answer": "<FINAL>\n(pick-up b9)\n</FINAL>"},
            ]
        )
    )
    args = (
        "stage=evaluate",
        "run=t",
        *SAMPLE,
        "eval.models=[llm]",
        f"llm.replay_file={replay}",
        "eval.baselines=[plain]",
    )
    run_stage(tmp_path, *args, "cot.format=compact")
    success = {r["problem_id"]: r["success"] for r in _results(tmp_path)}
    assert success == {p.id: p in right for p in held_out}
    evaluate = registry()["evaluate"]()
    # the answers hold for the prompt they were asked in: cot.format is hashed, the rest of cot is not
    assert is_complete(config(tmp_path, *args, "cot.format=compact", "cot.style=symbolic", "cot.seed=5"), evaluate)
    assert not is_complete(config(tmp_path, *args), evaluate)
    run_stage(tmp_path, *args)  # the paper's prompt: the compact answers are not reused
    assert not any(r["success"] for r in _results(tmp_path))
