"""The experiments compose to what their files say: the paper's protocol, its verified sibling, P2ETS and
the distillation baselines (asserted on the composed config, which is what a GPU run would get)."""

from __future__ import annotations

import pytest
import yaml
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf
from support.paths import REPO

from pipeline.config import check_schema
from pipeline.stages import chain

SEEN = ["bw_classic", "bw_hard", "bw_align"]
TEACHER = ("teacher_student", "distill")  # their llm is the served teacher, named on the command line


def composed_config(experiment: str, *overrides: str, model_path: str | None = "/models/student"):
    with initialize_config_dir(str(REPO / "conf"), version_base="1.3"):
        teacher = ["llm.model=teacher"] if experiment in TEACHER else []
        model = [f"model.path={model_path}"] if model_path else []
        cfg = compose(
            "config", overrides=[f"experiment={experiment}", "outputs_dir=/out", *model, *teacher, *overrides]
        )
    assert check_schema(cfg) == [], check_schema(cfg)
    return cfg


def composed(experiment: str, *overrides: str):
    """The resolved config, with the chain ``stage=all`` runs as ``"chain"``."""
    cfg = composed_config(experiment, *overrides)
    return {**OmegaConf.to_container(cfg, resolve=True), "chain": chain(cfg)}


PAPER_CHAIN = [  # the benchmark first: sample.benchmark_holdout keeps its problems out of training
    "gen_domains",
    "benchmark",
    "sample_problems",
    "solve",
    "make_cot",
    "base_model",
    "sft",
    "evaluate",
    "report",
]
GRID_CHAIN = ["sample_problems", "solve", "make_cot", "base_model", "sft", "evaluate", "report"]
# The chain each experiment ran when it listed its stages by hand: naming its targets derives the same.
CHAINS = {
    "quickstart": [
        "gen_domains",
        "sample_problems",
        "solve",
        "make_cot",
        "base_model",
        "sft",
        "grpo",
        "evaluate",
        "report",
    ],
    "paper": PAPER_CHAIN,
    "paper_verified": PAPER_CHAIN,
    "paper_1gpu": PAPER_CHAIN,
    "teacher_student": PAPER_CHAIN,
    "distill": PAPER_CHAIN[1:],
    "self_distill": PAPER_CHAIN[1:],
    "r2c_quickstart": GRID_CHAIN,
    "r2c_houses": GRID_CHAIN,
    "r2c_llm": ["sample_problems", "evaluate", "report"],
    "r2c_rooms": ["sample_problems", "evaluate", "report"],
    "r2c_four_parts": GRID_CHAIN,
    "r2c_full_map": GRID_CHAIN,
    "r2c_model_subgoals": GRID_CHAIN,
    "r2c_no_cotd": GRID_CHAIN,
    "r2c_no_selection": GRID_CHAIN,
    "orionnav_quickstart": GRID_CHAIN,
    "orionnav_houses": ["sample_problems", "evaluate", "report"],  # the world and its scripted rows
    "orionnav_llm": ["sample_problems", "evaluate", "report"],
    "orionnav_connectivity": GRID_CHAIN,
}


def test_every_experiment_is_listed():
    assert sorted(CHAINS) == sorted(p.stem for p in (REPO / "conf" / "experiment").glob("*.yaml"))


@pytest.mark.parametrize("experiment", sorted(CHAINS))
def test_an_experiment_names_its_targets_and_runs_the_chain_they_need(experiment):
    # with model.path (a real model: base_model only records it) and without (the tiny model, built from make_cot)
    for model_path in ("/models/student", None):
        cfg = composed_config(experiment, model_path=model_path)
        assert chain(cfg) == CHAINS[experiment], (experiment, model_path, list(cfg.stages))
    assert len(cfg.stages) <= 2  # targets, not the chain


def test_paper_is_the_papers_protocol():
    c = composed("paper")
    assert (c["run"], c["families"]) == ("paper", SEEN)
    assert c["chain"] == PAPER_CHAIN
    assert c["model"]["name"] == "Qwen/Qwen3-4B-Instruct-2507" and c["llm"]["model"] == "/models/student"
    assert (c["train"]["method"], c["train"]["learning_rate"], c["train"]["epochs"]) == ("full", 1e-5, 5)
    assert c["llm"]["sampling"] == {
        "temperature": 0.7,
        "top_p": 0.8,
        "top_k": 20,
        "min_p": 0.0,
        "max_new_tokens": 65536,
        "seed": 0,
        "stop": [],
    }
    assert c["gen_domains"]["source"] == "llm" and c["sample"]["benchmark_holdout"] is True
    assert c["sample"]["counts"] == {
        "bw_classic": {"train": 2038, "eval": 227},
        "bw_hard": {"train": 3048, "eval": 340},
        "bw_align": {"train": 719, "eval": 80},
    }
    cot = c["cot"]
    assert (cot["style"], cot["checks"], cot["paraphrase"], cot["per_problem"], cot["example"]["source"]) == (
        "llm",
        "record",
        "llm",
        "one",
        "template",
    )
    e = c["eval"]
    assert (e["max_new_tokens"], e["extract"], e["decoding"], e["benchmark"], e["progress"]) == (
        16384,
        "strict",
        "model",
        "/out/paper/benchmark",
        "paper",
    )
    assert c["report"]["overall_exclude"] == ["bw_classic"]
    # The benchmark is the paper's B.2.1 sets, on all six families.
    sets = c["benchmark"]["sets"]
    assert sets["bw_hard"]["per_task_type"] == {"stack": 200, "unstack": 200, "reorder": 200}
    assert {f: s["n"] for f, s in sets.items() if f != "bw_hard"} == {
        "bw_classic": 100,
        "bw_align": 200,
        "prepare_experiment": 200,
        "reorganize_room": 200,
        "machine_parts_assembly": 200,
    }


def test_paper_1gpu_keeps_the_papers_training_and_pins_the_batch_for_its_accelerate_file():
    one, paper = composed("paper_1gpu"), composed("paper")
    # the one preset it adds: the launch it expects, which the training print reads its process count from
    assert one["train"].pop("accelerate_config") == "conf/accelerate/deepspeed_zero3_offload_1gpu.yml"
    paper["train"].pop("accelerate_config")
    assert one["run"] == "paper_1gpu" and {k: v for k, v in one.items() if k not in ("run", "eval")} == {
        k: v for k, v in paper.items() if k not in ("run", "eval")
    }
    t = one["train"]
    assert (t["method"], t["max_length"], t["per_device_batch_size"], t["gradient_accumulation_steps"]) == (
        "full",
        73728,
        2,
        2,
    )
    acc = yaml.safe_load((REPO / "conf" / "accelerate" / "deepspeed_zero3_offload_1gpu.yml").read_text())
    assert acc["num_processes"] == 1 and acc["deepspeed_config"]["offload_optimizer_device"] == "cpu"


def test_paper_names_the_multi_gpu_zero3_launch_it_needs():
    # the paper's 73,728-token rows are trained fully under ZeRO-3 over 8 GPUs, nothing offloaded
    assert composed("paper")["train"]["accelerate_config"] == "conf/accelerate/deepspeed_zero3.yml"
    acc = yaml.safe_load((REPO / "conf" / "accelerate" / "deepspeed_zero3.yml").read_text())
    ds = acc["deepspeed_config"]
    assert (acc["distributed_type"], ds["zero_stage"], acc["num_processes"]) == ("DEEPSPEED", 3, 8)
    assert ds["offload_optimizer_device"] == ds["offload_param_device"] == "none"


def test_paper_verified_differs_from_paper_only_in_the_filter():
    paper, verified = composed("paper"), composed("paper_verified")
    assert verified["cot"]["checks"] == "filter" and verified["run"] == "paper_verified"
    verified["cot"]["checks"], verified["run"] = "record", "paper"
    verified["eval"]["benchmark"] = paper["eval"]["benchmark"]  # the run's own folder
    assert verified == paper


def test_teacher_student_is_p2ets_the_teacher_writes_domains_and_cots_with_the_papers_budgets():
    c = composed("teacher_student")
    assert c["llm"]["backend"] == "openai" and c["llm"]["model"] == "teacher"
    assert c["families"] == SEEN and c["gen_domains"]["source"] == "llm"  # the teacher writes the domains
    assert c["cot"]["style"] == "llm" and c["llm"]["sampling"]["max_new_tokens"] == 65536
    assert c["llm"]["sampling"]["temperature"] == 0.6 and c["llm"]["timeout"] >= 600
    assert "gen_domains" in c["chain"] and "sft" in c["chain"]
    assert c["model"]["path"] == "/models/student" and c["train"]["method"] == "full"
    assert c["eval"]["benchmark"] == "/out/p2ets/benchmark" and c["eval"]["extract"] == "strict"


def test_the_distillation_baselines_answer_directly_and_evaluate_on_the_benchmark():
    for name, checks, backend in (("self_distill", "filter", "vllm"), ("distill", "record", "openai")):
        c = composed(name)
        assert (c["cot"]["style"], c["cot"]["checks"], c["llm"]["backend"]) == ("direct", checks, backend)
        assert "benchmark" in c["chain"] and c["eval"]["benchmark"].endswith(f"/{c['run']}/benchmark")
        assert c["gen_domains"]["source"] == "reference" and "gen_domains" not in c["chain"]
