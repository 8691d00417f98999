"""make_cot: verified SFT and preference datasets that TRL's trainers take as they are."""

from __future__ import annotations

import json
import random
import shutil
from pathlib import Path

import pytest
from support.pipeline_run import run_stage
from support.up_oracle import up_validate

from pipeline.cot.template import template_cot
from pipeline.errors import MissingUpstreamError
from pipeline.pddl import load_task
from pipeline.pddl.plan_text import extract_final, parse_plan
from pipeline.pddl.validate import validate_plan_text

FAMILIES = "families=[bw_classic,prepare_experiment]"


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    out = tmp_path_factory.mktemp("cot")
    run_stage(out, "stage=sample_problems", "run=t", FAMILIES, "sample.n=10")
    run_stage(out, "stage=solve", "run=t", FAMILIES, "workers=2", "solve.variants=1")
    return out


def _copy_run(solved: Path, tmp_path: Path) -> Path:
    shutil.copytree(solved / "t", tmp_path / "t")
    return tmp_path


def _jsonl(path: Path) -> list[dict]:
    return [json.loads(x) for x in path.read_text().splitlines()]


@pytest.fixture(scope="module")
def template_run(solved):
    manifest = run_stage(solved, "stage=make_cot", "run=t", FAMILIES)
    return solved / "t", manifest


def test_every_sft_record_is_verified_and_its_plan_checks_out(template_run):
    run, manifest = template_run
    problems = {p["id"]: p for p in _jsonl(run / "sample_problems" / "problems.jsonl")}
    plans = {(s["problem_id"], tuple(s["plan"])) for s in _jsonl(run / "solve" / "solutions.jsonl")}
    sft = _jsonl(run / "make_cot" / "sft.jsonl")
    assert sft and manifest["counts"]["kept"] == len(sft)
    for r in sft:
        p = problems[r["problem_id"]]
        assert r["verified"] is True and r["style"] == "template"
        assert p["family_split"] == "seen" and r["split"] == p["split"]
        assert [m["role"] for m in r["messages"]] == ["system", "user", "assistant"]
        final = [s.text for s in parse_plan(extract_final(r["messages"][-1]["content"]))]
        assert final == r["plan"] and (r["problem_id"], tuple(final)) in plans
    for r in random.Random(0).sample(sft, 5):  # an independent check with unified-planning's validator
        p = problems[r["problem_id"]]
        task = load_task(run / "sample_problems" / "pddl" / p["domain_file"], run / "sample_problems" / "pddl" / p["problem_file"])
        steps = [(a.strip("()").split()[0], tuple(a.strip("()").split()[1:])) for a in r["plan"]]
        assert up_validate(task.problem, steps).success
    # eval prompts are the paper's exactly; train prompts may be paraphrased
    assert all("### General request###\n\nYour task is to predict" in r["messages"][1]["content"]
               for r in sft if r["split"] == "eval")  # fmt: skip


def test_unseen_families_are_left_for_evaluation(template_run):
    run, manifest = template_run
    sft = _jsonl(run / "make_cot" / "sft.jsonl")
    assert {r["family"] for r in sft} == {"bw_classic"}
    assert manifest["summary"]["stats"]["skipped"]["unseen_family"] > 0


def test_preference_pairs_have_a_verified_chosen_and_a_worse_rejected(template_run):
    run, _ = template_run
    problems = {p["id"]: p for p in _jsonl(run / "sample_problems" / "problems.jsonl")}
    pairs = _jsonl(run / "make_cot" / "preference.jsonl")
    assert pairs and {p["rejected_kind"] for p in pairs} <= {
        "corrupt",
        "longer",
        "short",
    }
    assert len({p["rejected_kind"] for p in pairs}) >= 2
    for pair in pairs:
        p = problems[pair["problem_id"]]
        task = load_task(run / "sample_problems" / "pddl" / p["domain_file"], run / "sample_problems" / "pddl" / p["problem_file"])
        chosen = validate_plan_text(task.strips, extract_final(pair["chosen"][0]["content"]))
        rejected = validate_plan_text(task.strips, extract_final(pair["rejected"][0]["content"]))
        assert chosen.success and chosen.plan_length == p["reference_length"]
        assert not rejected.success or rejected.plan_length > chosen.plan_length
        assert [m["role"] for m in pair["prompt"]] == ["system", "user"]


def test_datasets_load_in_trl_shapes(template_run):
    from datasets import load_from_disk
    from trl.data_utils import is_conversational

    run, _ = template_run
    sft = load_from_disk(str(run / "make_cot" / "sft"))
    pref = load_from_disk(str(run / "make_cot" / "preference"))
    assert set(sft) == {"train", "eval"} and set(pref) == {"train", "eval"}
    counts = {s: sum(1 for r in _jsonl(run / "make_cot" / "sft.jsonl") if r["split"] == s) for s in ("train", "eval")}
    assert {s: len(sft[s]) for s in sft} == counts
    assert is_conversational(sft["train"][0]) and is_conversational(pref["train"][0])
    assert {"prompt", "chosen", "rejected", "problem_id", "family"} <= set(pref["train"].column_names)
    assert {"messages", "problem_id", "family"} <= set(sft["train"].column_names)


def test_the_dataset_card_states_counts_and_tokens(template_run):
    run, _ = template_run
    card = (run / "make_cot" / "README.md").read_text()
    stats = json.loads((run / "make_cot" / "stats.json").read_text())
    assert f"| bw_classic | {stats['by_family']['bw_classic']} |" in card
    assert (
        "fallback: regex word/punctuation pieces" in card and stats["tokens"]["n"] == stats["by_family"]["bw_classic"]
    )
    assert "### SFT:" in card and "### Preference:" in card


def test_the_target_tokenizer_counts_tokens_when_given(solved, tmp_path):
    from pipeline.models.tiny import build_tiny_model

    out = _copy_run(solved, tmp_path)
    model = build_tiny_model(tmp_path / "tiny", ["(on a b) (clear a) step"], vocab_size=300)
    run_stage(
        out,
        "stage=make_cot",
        "run=t",
        FAMILIES,
        f"model.path={model}",
        "cot.preference.pairs_per_problem=0",
    )
    stats = json.loads((out / "t" / "make_cot" / "stats.json").read_text())
    assert stats["tokens"]["tokenizer"] == str(model)
    from transformers import AutoTokenizer

    tok = AutoTokenizer.from_pretrained(model)
    sft = _jsonl(out / "t" / "make_cot" / "sft.jsonl")
    direct = [len(tok(tok.apply_chat_template(r["messages"], tokenize=False))["input_ids"]) for r in sft]
    assert stats["tokens"]["max"] == max(direct) and stats["tokens"]["n"] == len(sft)


def test_symbolic_style_lists_states_and_actions(solved, tmp_path):
    out = _copy_run(solved, tmp_path)
    run_stage(
        out,
        "stage=make_cot",
        "run=t",
        FAMILIES,
        "cot.style=symbolic",
        "cot.plans=[optimal]",
    )
    sft = _jsonl(out / "t" / "make_cot" / "sft.jsonl")
    answer = sft[0]["messages"][-1]["content"]
    assert answer.startswith("State 0: (") and "Action 1: " + sft[0]["plan"][0] in answer
    assert {r["plan_kind"] for r in sft} == {"optimal"}


def _llm_answers(run: Path) -> tuple[list[dict], dict]:
    """Replay lines: a faithful CoT for some plans, a wrong one or none for others; and what to expect."""
    problems = {p["id"]: p for p in _jsonl(run / "sample_problems" / "problems.jsonl")}
    lines, expect = [], {}
    seen = set()
    for i, s in enumerate(x for x in _jsonl(run / "solve" / "solutions.jsonl")
                          if x["family"] == "bw_classic" and x["plan_kind"] == "optimal"):  # fmt: skip
        if (s["problem_id"], tuple(s["plan"])) in seen:
            continue
        seen.add((s["problem_id"], tuple(s["plan"])))
        p = problems[s["problem_id"]]
        task = load_task(run / "sample_problems" / "pddl" / p["domain_file"], run / "sample_problems" / "pddl" / p["problem_file"])
        match = "Correct plan of actions: " + "\n".join(s["plan"]) + "\n\nSolution"
        if i % 3 == 0:
            text = f"<REASON>{template_cot(task.strips, s['plan'], random.Random(i)).reasoning}</REASON>"
            expect[s["problem_id"]] = None
        elif i % 3 == 1:  # the plan told backwards: wrong order
            text = "<REASON>" + "\n".join(f"Step {k + 1}: {a}" for k, a in enumerate(reversed(s["plan"]))) + "</REASON>"
            expect[s["problem_id"]] = "actions out of order"
        else:
            text = "Here is my reasoning, without tags."
            expect[s["problem_id"]] = "answer has no <REASON> block"
        lines.append({"match": match, "answer": text})
    return lines, expect


def test_llm_style_keeps_faithful_cots_and_rejects_wrong_ones(solved, tmp_path):
    out = _copy_run(solved, tmp_path)
    lines, expect = _llm_answers(out / "t")
    assert None in expect.values() and len(set(expect.values())) == 3
    replay = tmp_path / "answers.jsonl"
    replay.write_text("".join(json.dumps(x) + "\n" for x in lines))
    overrides = ["stage=make_cot", "run=t", FAMILIES, "cot.style=llm", "cot.plans=[optimal]",
                 f"llm.replay_file={replay}", "cot.paraphrase=none"]  # fmt: skip
    manifest = run_stage(out, *overrides)
    sft = _jsonl(out / "t" / "make_cot" / "sft.jsonl")
    rejected = {r["problem_id"]: r["detail"] for r in _jsonl(out / "t" / "make_cot" / "rejected.jsonl")
                if "plan" in r["info"]}  # fmt: skip
    assert {r["problem_id"] for r in sft} == {pid for pid, why in expect.items() if why is None}
    for pid, why in expect.items():
        if why is not None:
            assert rejected[pid].startswith(why), (pid, rejected[pid])
    assert manifest["counts"]["rejected"] >= len(rejected)
    assert all(r["verified"] and r["style"] == "llm" for r in sft)
    # a rerun resumes from the cache: no LLM call (the replay file is gone) and the same records
    replay.unlink()
    run_stage(out, *overrides)
    assert _jsonl(out / "t" / "make_cot" / "sft.jsonl") == sft


def test_missing_solve_names_the_stage_to_run(tmp_path):
    with pytest.raises(MissingUpstreamError, match="solve"):
        run_stage(tmp_path, "stage=make_cot", "run=nothing")


def test_llm_paraphrase_rewords_train_prompts_only(solved, tmp_path):
    out = _copy_run(solved, tmp_path)
    reworded = (
        "Plan the actions that take the initial state to the goal; states are sets of static or dynamic predicates."
    )
    replay = tmp_path / "answers.jsonl"
    replay.write_text(json.dumps({"match": "Rewrite this instruction", "answer": reworded}) + "\n")
    run_stage(out, "stage=make_cot", "run=t", FAMILIES, "cot.paraphrase=llm", f"llm.replay_file={replay}",
              "cot.plans=[optimal]")  # fmt: skip
    sft = _jsonl(out / "t" / "make_cot" / "sft.jsonl")
    train = [r for r in sft if r["split"] == "train"]
    assert train and all(reworded in r["messages"][1]["content"] for r in train)
    assert all(reworded not in r["messages"][1]["content"] for r in sft if r["split"] == "eval")
    assert all("Possible Actions ###: (:action" in r["messages"][1]["content"] for r in sft)


def test_an_empty_eval_split_saves_and_loads_back(tmp_path):
    from datasets import load_from_disk

    from pipeline.cot.datasets import save_datasets
    from pipeline.records import CotRecord

    msg = [{"role": "system", "content": "s"}, {"role": "user", "content": "u"}]
    sft = [CotRecord(problem_id="p", family="f", split="train", length_bin="0-10", style="template",
                     plan_kind="optimal", reference_length=1, plan=["(a)"], length=1, verified=True,
                     messages=[*msg, {"role": "assistant", "content": "a"}])]  # fmt: skip
    save_datasets(tmp_path / "sft", tmp_path / "preference", sft, [])
    loaded = load_from_disk(str(tmp_path / "sft"))
    assert len(loaded["train"]) == 1 and len(loaded["eval"]) == 0
    assert "messages" in loaded["eval"].column_names
    assert len(load_from_disk(str(tmp_path / "preference"))["train"]) == 0


def test_a_solution_whose_plan_does_not_validate_is_rejected_not_a_crash(solved, tmp_path):
    out = _copy_run(solved, tmp_path)
    path = out / "t" / "solve" / "solutions.jsonl"
    sols = _jsonl(path)
    bad = next(s for s in sols if s["family"] == "bw_classic" and s["plan_kind"] == "optimal" and s["length"] > 1)
    bad["plan"] = bad["plan"][1:]  # drops the first step: the rest cannot start
    path.write_text("".join(json.dumps(s) + "\n" for s in sols))
    run_stage(out, "stage=make_cot", "run=t", FAMILIES, "cot.plans=[optimal]")
    rejected = _jsonl(out / "t" / "make_cot" / "rejected.jsonl")
    mine = [r for r in rejected if r["info"].get("plan") == bad["plan"]]
    assert len(mine) == 1 and mine[0]["reason"] == "plan_invalid"
    assert mine[0]["detail"].startswith("solve's plan does not succeed")
    assert all(r["plan"] != bad["plan"] for r in _jsonl(out / "t" / "make_cot" / "sft.jsonl"))
