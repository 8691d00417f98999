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
        task = load_task(
            run / "sample_problems" / "pddl" / p["domain_file"], run / "sample_problems" / "pddl" / p["problem_file"]
        )
        steps = [(a.strip("()").split()[0], tuple(a.strip("()").split()[1:])) for a in r["plan"]]
        assert up_validate(task.problem, steps).success
    # eval prompts are the paper's exactly; train prompts may be paraphrased
    assert all(
        "### General request###\n\nYour task is to predict" in r["messages"][1]["content"]
        for r in sft
        if r["split"] == "eval"
    )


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
        task = load_task(
            run / "sample_problems" / "pddl" / p["domain_file"], run / "sample_problems" / "pddl" / p["problem_file"]
        )
        chosen = validate_plan_text(task.strips, extract_final(pair["chosen"][0]["content"]))
        rejected = validate_plan_text(task.strips, extract_final(pair["rejected"][0]["content"]))
        assert chosen.success and chosen.plan_length == p["reference_length"]
        assert not rejected.success or rejected.plan_length > chosen.plan_length
        assert [m["role"] for m in pair["prompt"]] == ["system", "user"]


def test_the_folder_is_one_hub_dataset_in_trl_shapes(template_run, monkeypatch):
    """datasets.load_dataset reads make_cot's folder by its card's configs, offline, in TRL's shapes."""
    from datasets import load_dataset
    from huggingface_hub import DatasetCard
    from trl.data_utils import is_conversational

    monkeypatch.setenv("HF_HUB_OFFLINE", "1")
    run, _ = template_run
    folder = run / "make_cot"
    sft = load_dataset(str(folder), "sft")
    pref = load_dataset(str(folder), "preference")
    assert set(sft) == {"train", "eval"} and set(pref) == {"train", "eval"}
    counts = {s: sum(1 for r in _jsonl(folder / "sft.jsonl") if r["split"] == s) for s in ("train", "eval")}
    assert {s: len(sft[s]) for s in sft} == counts
    assert is_conversational(sft["train"][0]) and is_conversational(pref["train"][0])
    assert {"prompt", "chosen", "rejected", "problem_id", "family"} <= set(pref["train"].column_names)
    assert {"messages", "problem_id", "family"} <= set(sft["train"].column_names)
    header = DatasetCard.load(folder / "README.md").data.to_dict()
    assert [c["config_name"] for c in header["configs"]] == ["preference", "sft"]
    rows = {i["config_name"]: {s["name"]: s["num_examples"] for s in i["splits"]} for i in header["dataset_info"]}
    assert rows["sft"] == counts
    assert sorted(p.name for p in (folder / "sft").iterdir()) == [
        "eval-00000-of-00001.parquet",
        "train-00000-of-00001.parquet",
    ]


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
    for i, s in enumerate(
        x
        for x in _jsonl(run / "solve" / "solutions.jsonl")
        if x["family"] == "bw_classic" and x["plan_kind"] == "optimal"
    ):
        if (s["problem_id"], tuple(s["plan"])) in seen:
            continue
        seen.add((s["problem_id"], tuple(s["plan"])))
        p = problems[s["problem_id"]]
        task = load_task(
            run / "sample_problems" / "pddl" / p["domain_file"], run / "sample_problems" / "pddl" / p["problem_file"]
        )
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
    overrides = [
        "stage=make_cot",
        "run=t",
        FAMILIES,
        "cot.style=llm",
        "cot.plans=[optimal]",
        f"llm.replay_file={replay}",
        "cot.paraphrase=none",
    ]
    manifest = run_stage(out, *overrides)
    sft = _jsonl(out / "t" / "make_cot" / "sft.jsonl")
    rejected = {
        r["problem_id"]: r["detail"] for r in _jsonl(out / "t" / "make_cot" / "rejected.jsonl") if "plan" in r["info"]
    }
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
    run_stage(
        out,
        "stage=make_cot",
        "run=t",
        FAMILIES,
        "cot.paraphrase=llm",
        f"llm.replay_file={replay}",
        "cot.plans=[optimal]",
    )
    sft = _jsonl(out / "t" / "make_cot" / "sft.jsonl")
    train = [r for r in sft if r["split"] == "train"]
    assert train and all(reworded in r["messages"][1]["content"] for r in train)
    assert all(reworded not in r["messages"][1]["content"] for r in sft if r["split"] == "eval")
    assert all("Possible Actions ###: (:action" in r["messages"][1]["content"] for r in sft)


def test_an_empty_split_or_config_is_left_out_of_the_card_and_loads_back_empty(tmp_path, monkeypatch):
    from datasets import load_dataset

    from pipeline.cot.card import header
    from pipeline.cot.datasets import load_datasets, save_datasets
    from pipeline.records import CotRecord

    monkeypatch.setenv("HF_HUB_OFFLINE", "1")
    msg = [{"role": "system", "content": "s"}, {"role": "user", "content": "u"}]
    sft = [
        CotRecord(
            problem_id="p",
            family="f",
            split="train",
            length_bin="0-10",
            style="template",
            plan_kind="optimal",
            reference_length=1,
            plan=["(a)"],
            length=1,
            verified=True,
            messages=[*msg, {"role": "assistant", "content": "a"}],
        )
    ]
    (tmp_path / "README.md").write_text(header(save_datasets(tmp_path, sft, []), "t"), encoding="utf-8")
    # datasets cannot load a split without rows: the card declares only the train split of sft
    assert set(load_dataset(str(tmp_path), "sft")) == {"train"}
    with pytest.raises(ValueError, match="preference"):
        load_dataset(str(tmp_path), "preference")
    loaded = load_datasets(tmp_path, "sft")
    assert len(loaded["train"]) == 1 and len(loaded["eval"]) == 0
    assert "messages" in loaded["eval"].column_names
    pref = load_datasets(tmp_path, "preference")
    assert len(pref["train"]) == 0 and "chosen" in pref["train"].column_names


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


def _replay(tmp_path: Path, lines: list[dict]) -> Path:
    path = tmp_path / "answers.jsonl"
    path.write_text("".join(json.dumps(x) + "\n" for x in lines))
    return path


def test_checks_record_keeps_every_alignment_with_its_verdict_and_filter_drops_the_failing(solved, tmp_path):
    out = _copy_run(solved, tmp_path)
    lines, expect = _llm_answers(out / "t")
    replay = _replay(tmp_path, lines)
    common = [
        "stage=make_cot",
        "run=t",
        FAMILIES,
        "cot.style=llm",
        "cot.plans=[optimal]",
        f"llm.replay_file={replay}",
        "cot.paraphrase=none",
    ]
    run_stage(out, *common, "cot.checks=record")
    sft = {r["problem_id"]: r for r in _jsonl(out / "t" / "make_cot" / "sft.jsonl")}
    stats = json.loads((out / "t" / "make_cot" / "stats.json").read_text())
    # every CoT with a <REASON> block is kept (the paper); one without has nothing to keep
    assert set(sft) == {pid for pid, why in expect.items() if why != "answer has no <REASON> block"}
    for pid, r in sft.items():
        if expect[pid] is None:
            assert r["verified"] and r["checks"] == {"passed": True, "failed": {}}
        else:
            assert not r["verified"] and r["checks"]["passed"] is False
            assert r["checks"]["failed"]["actions_in_order"].startswith("actions out of order")
        final = [s.text for s in parse_plan(extract_final(r["messages"][-1]["content"]))]
        assert final == r["plan"]  # the answer still ends with the ground truth
    n_bad = sum(1 for why in expect.values() if why == "actions out of order")
    n_good = sum(1 for why in expect.values() if why is None)
    checks = stats["checks"]
    assert checks["mode"] == "record" and checks["style"] == "llm"
    assert (checks["judged"], checks["passed"], checks["kept"]) == (n_good + n_bad, n_good, n_good + n_bad)
    assert checks["failed"] == {"actions_in_order": n_bad}
    assert checks["by_family"]["bw_classic"]["judged"] == n_good + n_bad
    # preference pairs only from verified rows
    pairs = _jsonl(out / "t" / "make_cot" / "preference.jsonl")
    assert {p["problem_id"] for p in pairs} <= {pid for pid, why in expect.items() if why is None}

    # filter: the same answers (from the cache: the replay file is gone), the failing ones rejected
    replay.unlink()
    run_stage(out, *common, "cot.checks=filter")
    kept = _jsonl(out / "t" / "make_cot" / "sft.jsonl")
    assert {r["problem_id"] for r in kept} == {pid for pid, why in expect.items() if why is None}
    filtered = json.loads((out / "t" / "make_cot" / "stats.json").read_text())["checks"]
    assert {k: filtered[k] for k in ("judged", "passed", "failed")} == {
        k: checks[k] for k in ("judged", "passed", "failed")
    }
    assert filtered["mode"] == "filter" and filtered["kept"] == n_good
    rejected = [r for r in _jsonl(out / "t" / "make_cot" / "rejected.jsonl") if r["reason"] == "llm_check_failed"]
    assert sum("actions_in_order" in r["info"].get("checks", {}) for r in rejected) == n_bad


def test_the_alignment_prompt_carries_a_verified_example_of_the_same_family_not_of_the_target(solved, tmp_path):
    from pipeline.cot.checks import check_reasoning
    from pipeline.kinds.pddl.cot import cot_request
    from pipeline.problems import problem_task
    from pipeline.records import Problem, Solution

    out = _copy_run(solved, tmp_path)
    run = out / "t"
    record = tmp_path / "requests.jsonl"
    replay = _replay(tmp_path, [{"match": "", "answer": "<REASON>I follow the plan.</REASON>"}])
    run_stage(
        out,
        "stage=make_cot",
        "run=t",
        FAMILIES,
        "cot.style=llm",
        "cot.plans=[optimal,ff]",
        "cot.checks=record",
        f"llm.replay_file={replay}",
        f"llm.record={record}",
        "cot.paraphrase=none",
        "cot.example.source=template",
        "cot.example.steps=3",
    )
    stats = json.loads((run / "make_cot" / "stats.json").read_text())
    assert stats["example"]["by_family"]["bw_classic"] is not None
    files = run / "sample_problems" / "pddl"
    # what each train problem's own alignment request says of it (the example block repeats it)
    problems = {p["id"]: Problem.from_json(p) for p in _jsonl(run / "sample_problems" / "problems.jsonl")}
    told = {}
    for s in _jsonl(run / "solve" / "solutions.jsonl"):
        if s["plan_kind"] == "optimal" and problems[s["problem_id"]].family == "bw_classic":
            user = cot_request(problems[s["problem_id"]], files, Solution.from_json(s), "")[1]["content"]
            told[user.split("Task to explain:")[1].split("Solution: ###")[0].strip()] = (s["problem_id"], s["plan"])
    requests = [json.loads(x)["request"]["messages"] for x in record.read_text().splitlines()]
    assert requests and all(len(m) == 2 for m in requests)
    examples = set()
    for system, user in requests:
        assert (
            "You can follow the EXAMPLE reasoning provided, return the full result.\n\nEXAMPLE reasoning\n\n"
            in system["content"]
        )
        block = system["content"].split("EXAMPLE reasoning\n\n", 1)[1]
        task_part = block.split("<REASON>")[0].strip()
        assert task_part not in user["content"]  # the example is another problem than the one to explain
        pid, plan = told[task_part]  # ... an optimal plan of a train problem of the same family
        assert problems[pid].split == "train"
        reasoning = block.split("<REASON>\n", 1)[1].rsplit("\n</REASON>", 1)[0]
        task = problem_task(problems[pid], files).strips
        assert "Step 1" in reasoning and check_reasoning(task, plan, reasoning) == []  # verified by the simulator
        examples.add(pid)
    assert len(examples) == 2  # the example problem's own CoT request gets the next candidate
    assert stats["example"]["by_family"]["bw_classic"] in examples


def test_llm_paraphrase_is_asked_per_record_and_an_unusable_answer_is_recorded(solved, tmp_path):
    out = _copy_run(solved, tmp_path)
    record = tmp_path / "requests.jsonl"
    first = "Work out the actions that take the initial state to the goal; predicates are static or dynamic."
    second = "Plan a sequence of actions from the initial state to the goal state, states being sets of predicates."
    replay = _replay(
        tmp_path,
        [
            {"match": "Rewrite this instruction", "answer": a}
            for a in (first, f"<think>hm</think>{second}", "<b>bold</b>")
        ],
    )  # the last repeats
    run_stage(
        out,
        "stage=make_cot",
        "run=t",
        FAMILIES,
        "cot.paraphrase=llm",
        f"llm.replay_file={replay}",
        f"llm.record={record}",
        "cot.plans=[optimal]",
    )
    sft = _jsonl(out / "t" / "make_cot" / "sft.jsonl")
    train = [r for r in sft if r["split"] == "train"]
    assert len(train) >= 3
    assert sum(first in r["messages"][1]["content"] for r in train) == 1
    assert sum(second in r["messages"][1]["content"] for r in train) == 1
    assert (
        sum(r["paraphrase"] == {"source": "original", "fallback": "answer has tags"} for r in train) == len(train) - 2
    )
    assert all(r["paraphrase"] == {"source": "original"} for r in sft if r["split"] == "eval")
    requests = [json.loads(x)["request"] for x in record.read_text().splitlines()]
    seeds = [q["sampling"]["seed"] for q in requests if "Rewrite this instruction" in q["messages"][-1]["content"]]
    assert len(seeds) == len(train) == len(set(seeds))  # one request per train record, each with its own seed
    stats = json.loads((out / "t" / "make_cot" / "stats.json").read_text())["paraphrase"]
    assert stats["mode"] == "llm" and stats["distinct_llm"] == 2 and stats["source"]["llm"] == 2
    assert stats["fallback"] == {"answer has tags": len(train) - 2}


def test_direct_answers_are_the_distillation_data_with_the_scorers_verdict(solved, tmp_path):
    from pipeline.kinds.pddl.cot import prompt
    from pipeline.records import Problem

    out = _copy_run(solved, tmp_path)
    run = out / "t"
    files = run / "sample_problems" / "pddl"
    optimal = {
        s["problem_id"]: s["plan"] for s in _jsonl(run / "solve" / "solutions.jsonl") if s["plan_kind"] == "optimal"
    }
    lines, good = [], set()
    seen = [p for p in _jsonl(run / "sample_problems" / "problems.jsonl") if p["family"] == "bw_classic"]
    for i, p in enumerate(seen):
        user = prompt(Problem.from_json(p), files)[1]["content"]
        match = next(line for line in user.splitlines() if line.startswith("Problem to Solve"))
        if i % 2 == 0 and p["id"] in optimal:
            answer = "The plan:\n<FINAL>\n" + "\n".join(optimal[p["id"]]) + "\n</FINAL>"
            good.add(p["id"])
        else:
            answer = "<FINAL>\n(fly-away a)\n</FINAL>"
        lines.append({"match": match, "answer": answer})
    replay = _replay(tmp_path, lines)
    common = ["stage=make_cot", "run=t", FAMILIES, "cot.style=direct", f"llm.replay_file={replay}"]
    run_stage(out, *common, "cot.checks=record")
    sft = _jsonl(run / "make_cot" / "sft.jsonl")
    by_problem = {r["problem_id"]: r for r in sft}
    assert (
        len(by_problem)
        == len(sft)
        == len({s["problem_id"] for s in _jsonl(run / "solve" / "solutions.jsonl") if s["family"] == "bw_classic"})
    )  # one answer per problem
    answers = {line["match"]: line["answer"] for line in lines}
    for r in sft:
        assert r["style"] == "direct" and r["plan_kind"] == "direct"
        assert any(m in r["messages"][1]["content"] and r["messages"][2]["content"] == a for m, a in answers.items())
        assert r["verified"] == (r["problem_id"] in good) == r["checks"]["passed"]
        if not r["verified"]:
            assert "plan_succeeds" in r["checks"]["failed"] and r["checks"]["score"]["success"] is False
    stats = json.loads((run / "make_cot" / "stats.json").read_text())
    assert stats["checks"]["judged"] == len(sft) and stats["checks"]["passed"] == len(good & set(by_problem))
    assert stats["checks"]["score"]["success"] == len(good & set(by_problem))
    assert _jsonl(run / "make_cot" / "preference.jsonl") == []
    replay.unlink()  # self-distillation's reading: only the answers that succeed, from the same (cached) answers
    run_stage(out, *common, "cot.checks=filter")
    assert {r["problem_id"] for r in _jsonl(run / "make_cot" / "sft.jsonl")} == good & set(by_problem)


def test_the_baseline_experiments_compose_to_direct_answers():
    from support.pipeline_run import config

    sd = config(Path("/tmp"), "experiment=self_distill", "model.path=/m")
    assert (sd.cot.style, sd.cot.checks, sd.llm.model, sd.gen_domains.source) == ("direct", "filter", "/m", "reference")
    assert sd.llm.sampling.max_new_tokens == 16384 and sd.cot.preference.pairs_per_problem == 0
    d = config(Path("/tmp"), "experiment=distill", "model.path=/m", "llm.model=teacher")
    assert (d.cot.style, d.cot.checks, d.llm.backend, d.llm.model) == ("direct", "record", "openai", "teacher")
    assert "bw_hard" in d.families and d.run == "distill"


def test_a_failed_paraphrase_call_is_retried_on_a_rerun_not_cached_as_the_original(solved, tmp_path):
    out = _copy_run(solved, tmp_path)
    good = "Work out the actions that take the initial state to the goal; predicates are static or dynamic."
    replay = _replay(
        tmp_path,
        [
            {"match": "Rewrite this instruction", "answer": "", "finish_reason": "error", "error": "rate limited"},
            {"match": "Rewrite this instruction", "answer": good},
        ],
    )
    # one chunk: a chunk whose every request fails means the server is down (an error, not a transient)
    common = [
        "stage=make_cot",
        "run=t",
        FAMILIES,
        "cot.paraphrase=llm",
        f"llm.replay_file={replay}",
        "cot.plans=[optimal]",
        "cot.llm.chunk=1000",
    ]
    run_stage(out, *common)
    first = _jsonl(out / "t" / "make_cot" / "sft.jsonl")
    failed = [r for r in _jsonl(out / "t" / "make_cot" / "rejected.jsonl") if r["reason"] == "llm_failed"]
    assert len(failed) == 1 and "paraphrase" in failed[0]["detail"]
    assert failed[0]["problem_id"] not in {r["problem_id"] for r in first}
    _replay(tmp_path, [{"match": "Rewrite this instruction", "answer": good}])  # the server is back
    run_stage(out, *common)  # only the failed record is asked again (the others come from the cache)
    again = {r["problem_id"]: r for r in _jsonl(out / "t" / "make_cot" / "sft.jsonl")}
    assert good in again[failed[0]["problem_id"]]["messages"][1]["content"] and len(again) == len(first) + 1


def test_the_checks_and_example_keys_name_what_they_expect():
    from support.pipeline_run import config

    from pipeline.config import check_schema

    problems = check_schema(config(Path("/tmp"), "cot.checks=maybe", "cot.example.source=x", "cot.example.steps=0"))
    assert problems == [
        "cot.checks='maybe': expected one of filter, record",
        "cot.example.source='x': expected one of none, template",
        "cot.example.steps=0: expected a whole number >= 1",
    ]


def test_the_compact_format_is_refused_with_an_llm_style_or_a_paraphrase(tmp_path):
    from pipeline.errors import ConfigError

    for over, said in {
        "cot.paraphrase=template": r"cot.paraphrase=template \(the compact prompt has no request "
        r"paragraph to reword\).*; set cot.paraphrase=none",
        "cot.paraphrase=llm": r"cot.paraphrase=llm .*; set cot.paraphrase=none",
        "cot.style=llm": r"cot.style=llm \(the B.3.2 alignment prompt explains the paper's prompt\)",
    }.items():
        with pytest.raises(ConfigError, match=r"cot.format=compact does not go with " + said) as err:
            run_stage(
                tmp_path,
                "stage=make_cot",
                "run=t",
                "cot.format=compact",
                over,
                *(() if "paraphrase" in over else ("cot.paraphrase=none",)),
            )
        assert len(err.value.problems) == 1
    assert not (tmp_path / "t" / "make_cot").exists()  # refused before any work


@pytest.fixture(scope="module")
def compact_solved(tmp_path_factory):
    """A dozen 3-block bw_classic problems, solved without a planner (the labelled plans)."""
    from support.small_bw import NO_PLANNER, SAMPLE

    out = tmp_path_factory.mktemp("compact_cot")
    run_stage(out, "stage=sample_problems", "run=t", *SAMPLE)
    run_stage(out, "stage=solve", "run=t", *SAMPLE, *NO_PLANNER)
    return out


@pytest.mark.parametrize("style", ["plan", "symbolic", "template"])
def test_compact_records_are_made_end_to_end(compact_solved, tmp_path, style):
    from support.small_bw import COMPACT, NO_PLANNER, SAMPLE

    from pipeline.cot.compact import SYSTEM, compact_answer, compact_chat
    from pipeline.problems import problem_task
    from pipeline.records import Problem

    out = _copy_run(compact_solved, tmp_path)
    manifest = run_stage(out, "stage=make_cot", "run=t", *SAMPLE, *NO_PLANNER, *COMPACT, f"cot.style={style}")
    run = out / "t"
    pddl = run / "sample_problems" / "pddl"
    problems = {p["id"]: Problem.from_json(p) for p in _jsonl(run / "sample_problems" / "problems.jsonl")}
    sft = _jsonl(run / "make_cot" / "sft.jsonl")
    assert len(sft) == len(problems) == 12 == manifest["counts"]["kept"]  # one optimal plan each, none dropped
    assert {r["split"] for r in sft} == {"train", "eval"}
    for r in sft:
        p = problems[r["problem_id"]]
        task = problem_task(p, pddl).strips
        assert r["verified"] is True and r["style"] == style and r["plan"] == p.reference_plan
        system, user, answer = r["messages"]
        # train and eval prompts alike: the compact chat, no paraphrase
        assert [system, user] == compact_chat(task) and system["content"] == SYSTEM
        assert r["paraphrase"] == {"source": "original"}
        assert answer == {"role": "assistant", "content": compact_answer(task, p.reference_plan, style)}
        final = extract_final(answer["content"])
        assert [s.text for s in parse_plan(final)] == r["plan"]
        assert validate_plan_text(load_task(pddl / p.domain_file, pddl / p.problem_file).strips, final).success
    for pair in _jsonl(run / "make_cot" / "preference.jsonl"):  # preference prompts are compact too
        assert pair["prompt"][0]["content"] == SYSTEM and pair["prompt"][1]["content"].startswith("init: ")


def _files(folder: Path) -> dict[str, int]:
    """The dataset's Parquet files by name, with their inodes (a rewrite is a new file: written beside, renamed)."""
    return {str(p.relative_to(folder)): p.stat().st_ino for p in sorted(folder.glob("*/*.parquet"))}


def test_an_unchanged_rerun_reuses_every_row_and_a_changed_setting_remakes_only_what_it_changes(
    solved, tmp_path, monkeypatch
):
    from datasets import load_dataset

    import pipeline.cot.datasets

    monkeypatch.setenv("HF_HUB_OFFLINE", "1")
    out = _copy_run(solved, tmp_path)
    shutil.rmtree(out / "t" / "make_cot", ignore_errors=True)
    folder = out / "t" / "make_cot"
    first = run_stage(out, "stage=make_cot", "run=t", FAMILIES)
    sft, pairs = (folder / "sft.jsonl").read_text(), (folder / "preference.jsonl").read_text()
    answers = first["counts"]["kept"]  # template answers: one record an item here, none rejected
    problems = len({json.loads(x)["problem_id"] for x in sft.splitlines()})  # one pairs item a problem
    assert first["counts"]["computed"] == answers + problems and first["counts"]["reused"] == 0

    files, card = _files(folder), (folder / "README.md").read_text()

    def no_datasets():
        raise AssertionError("an unchanged rerun imported datasets")

    with monkeypatch.context() as m:  # the rows are the same: the card says the files hold them already
        m.setattr(pipeline.cot.datasets, "_import_datasets", no_datasets)
        again = run_stage(out, "stage=make_cot", "run=t", FAMILIES)
    assert (again["counts"]["computed"], again["counts"]["reused"]) == (0, answers + problems)
    assert (folder / "sft.jsonl").read_text() == sft and (folder / "preference.jsonl").read_text() == pairs
    assert _files(folder) == files and (folder / "README.md").read_text() == card

    # The pairs' own setting: the answers are reused, every problem's pairs made again.
    more = run_stage(out, "stage=make_cot", "run=t", FAMILIES, "cot.preference.pairs_per_problem=2")
    assert (more["counts"]["computed"], more["counts"]["reused"]) == (problems, answers)
    assert (folder / "sft.jsonl").read_text() == sft and (folder / "preference.jsonl").read_text() != pairs
    assert _files(folder) != files  # other rows: written again, and the folder loads them
    loaded = load_dataset(str(folder), "preference")
    assert sum(len(loaded[s]) for s in loaded) == len((folder / "preference.jsonl").read_text().splitlines())

    # An answer's setting: no answer is reused.
    other = run_stage(out, "stage=make_cot", "run=t", FAMILIES, "cot.template.alternatives=0")
    assert other["counts"]["computed"] >= answers and other["counts"]["reused"] <= problems
    assert (folder / "sft.jsonl").read_text() != sft
