"""grpo's reward: the validator's score of an answer, its cost, and the Lagrangian weight's dual ascent."""

from __future__ import annotations

import shutil

import pytest

from pipeline.families import DOMAINS_DIR
from pipeline.problems import problem_task
from pipeline.records import Problem
from pipeline.train.grpo import (
    DualAscent,
    ValidatorReward,
    Weights,
    generation_batch,
    reward_trend,
    score_answer,
)

INIT = ["(clear a)", "(clear b)", "(on-table a)", "(on-table b)", "(arm-empty)"]
TARGET = ["(on a b)", "(clear a)", "(on-table b)", "(arm-empty)"]
GOOD = "Step 1: pick up a. Step 2: stack it. <FINAL>(pick-up a)\n(stack a b)</FINAL>"
# step 1 (stack b a) fails: b is not held; the state after the valid prefix shares (on-table b) with the target
INVALID = "<FINAL>(pick-up a)\n(stack b a)</FINAL>"
UNPARSABLE = "I would move the blocks around until it works."
NO_STEPS = "<FINAL></FINAL>"
W = Weights(success=1.0, progress=1.0, invalid=1.0, unparsable=2.0, over_budget=0.5)


@pytest.fixture(scope="module")
def task(tmp_path_factory):
    files = tmp_path_factory.mktemp("pddl")
    (files / "domains").mkdir()
    (files / "problems").mkdir()
    shutil.copy(DOMAINS_DIR / "blocksworld" / "domain.pddl", files / "domains" / "domain.pddl")
    shutil.copy(DOMAINS_DIR / "blocksworld" / "problems" / "p01.pddl", files / "problems" / "p01.pddl")
    p = Problem(
        id="bw-1",
        family="blocksworld",
        family_split="seen",
        split="train",
        task_kind="pddl",
        task_type="",
        size=2,
        reference_length=2,
        optimal_length=2,
        optimal=True,
        length_bin="0-5",
        labeler="optimal",
        reference_plan=[],
        key="k",
        domain_file="domains/domain.pddl",
        problem_file="problems/p01.pddl",
        objects={"a": "object", "b": "object"},
        init=INIT,
        goal=["(on a b)"],
        target=TARGET,
    )
    return problem_task(p, files).strips


def test_a_valid_plan_earns_success_and_full_progress_at_no_cost(task):
    s = score_answer(task, TARGET, GOOD, tokens=20, budget=64)
    assert (s.success, s.progress, s.unparsable, s.invalid, s.over_budget) == (True, 1.0, False, False, False)
    assert s.cost(W) == 0.0
    assert s.reward(W, cost_weight=0.5) == 2.0


def test_an_invalid_step_costs_and_keeps_the_progress_of_the_valid_prefix(task):
    s = score_answer(task, TARGET, INVALID, tokens=20, budget=64)
    assert (s.success, s.unparsable, s.invalid) == (False, False, True)
    # eq. 10 of the state after the valid prefix (pick-up a): only (on-table b) of the target still holds
    assert s.progress == pytest.approx(0.2)
    assert s.cost(W) == 1.0
    assert s.reward(W, cost_weight=0.5) == pytest.approx(0.2 - 0.5)


def test_an_unparsable_answer_earns_no_progress_and_pays_its_cost(task):
    for text in (UNPARSABLE, NO_STEPS):
        s = score_answer(task, TARGET, text, tokens=10, budget=64)
        assert (s.success, s.progress, s.unparsable, s.invalid) == (False, 0.0, True, False), text
        assert s.reward(W, cost_weight=0.5) == -1.0  # 0.5 * unparsable weight 2


def test_an_answer_cut_at_the_budget_pays_the_over_budget_cost_too(task):
    s = score_answer(task, TARGET, UNPARSABLE, tokens=64, budget=64)
    assert s.over_budget and s.cost(W) == 2.5
    assert s.reward(W, cost_weight=2.0) == -5.0


def test_dual_ascent_raises_the_weight_over_the_bound_and_lowers_it_under_not_below_zero():
    dual = DualAscent(weight=0.5, d=0.1, lr=0.5, enabled=True)
    assert dual.update(mean_cost=0.9, step=1) == pytest.approx(0.9)  # violated: 0.5 + 0.5 * 0.8
    assert dual.update(mean_cost=0.0, step=2) == pytest.approx(0.85)  # slack: 0.9 - 0.5 * 0.1
    for step in range(3, 40):
        dual.update(mean_cost=0.0, step=step)
    assert dual.weight == 0.0
    assert [t["step"] for t in dual.trace[:2]] == [1, 2] and dual.trace[0]["weight"] == pytest.approx(0.9)


def test_without_the_lagrangian_the_cost_weight_stays_fixed():
    dual = DualAscent(weight=0.5, d=0.1, lr=0.5, enabled=False)
    assert dual.update(mean_cost=1.0, step=1) == 0.5 and dual.trace == []


def test_the_reward_function_scores_a_batch_and_updates_the_weight_after_it(task):
    dual = DualAscent(weight=1.0, d=0.0, lr=1.0, enabled=True)
    logged = {}
    reward = ValidatorReward({"bw-1": (task, TARGET)}, W, budget=64, dual=dual)
    conversational = [[{"role": "assistant", "content": GOOD}], [{"role": "assistant", "content": UNPARSABLE}]]
    out = reward(
        prompts=[None, None],
        completions=conversational,
        completion_ids=[[1] * 5, [1] * 64],
        problem_id=["bw-1", "bw-1"],
        log_metric=lambda k, v: logged.setdefault(k, v),
    )
    # weighed with the weight before the update: 2 - 0; 0 - 1.0 * (2 + 0.5)
    assert out == [2.0, -2.5]
    assert dual.weight == pytest.approx(1.0 + 1.0 * 1.25)  # mean cost (0 + 2.5) / 2 over d=0
    assert logged == {"cost": 1.25, "success": 0.5, "cost_weight": 1.0}
    assert reward.scored == 2 and reward.throughput() > 0


def test_the_reward_function_names_a_problem_it_has_no_task_for(task):
    reward = ValidatorReward({"bw-1": (task, TARGET)}, W, budget=64, dual=DualAscent(0, 0, 1, False))
    with pytest.raises(Exception, match="problem bw-9 of the sft dataset"):
        reward(prompts=[None], completions=[GOOD], completion_ids=[[1]], problem_id=["bw-9"])


def test_the_generation_batch_holds_whole_groups_and_whole_optimizer_batches():
    assert generation_batch(2, 1, 2, 8) == 8
    assert generation_batch(2, 1, 2, 4) == 4
    assert generation_batch(2, 3, 1, 4) == 12
    assert generation_batch(1, 1, 1, 3) == 3


def test_the_reward_trend_is_the_first_and_last_logged_mean_reward():
    history = [
        {"step": 1, "reward": -1.0, "success": 0.0, "cost": 1.5, "loss": 0.1},
        {"step": 2, "loss": 0.2},
        {"step": 3, "reward": 0.5, "success": 0.25, "cost": 0.5},
        {"step": 3, "eval_reward": 2.0},
    ]
    trend = reward_trend(history)
    assert (trend["reward_first"], trend["reward_last"]) == (-1.0, 0.5)
    assert (trend["success_first"], trend["success_last"]) == (0.0, 0.25)
    assert (trend["cost_first"], trend["cost_last"]) == (1.5, 0.5)
    assert [r["step"] for r in trend["rewards"]] == [1, 3]
    assert reward_trend([])["reward_first"] is None


def test_the_block_is_checked_against_its_schema():
    from support.pipeline_run import config

    from pipeline.config import typed_config
    from pipeline.train.methods import methods
    from pipeline.train.settings import block_problems

    grpo = methods()["grpo"]
    assert block_problems(config("/tmp", "train=tiny"), grpo) == []
    bad = config(
        "/tmp", "train=tiny", "train.grpo.num_generations=1", "train.grpo.extract=loose", "~train.grpo.lagrangian.d"
    )
    problems = "\n".join(block_problems(bad, grpo))
    assert "train.grpo.num_generations=1" in problems and "train.grpo.extract" in problems
    assert "train.grpo.lagrangian.d: missing from the preset" in problems
    typed = typed_config(config("/tmp", "train=tiny", "train.grpo.beta=0")).train.grpo  # ctx.cfg's block
    assert type(typed.beta) is float and typed.beta == 0.0 and type(typed.num_generations) is int
    assert typed.lagrangian.enabled in (True, False) and isinstance(typed.extract, str)


def test_answers_scored_in_evaluation_leave_the_weight_alone(task):
    class Model:
        training = False

    dual = DualAscent(weight=1.0, d=0.0, lr=1.0, enabled=True)
    reward = ValidatorReward({"bw-1": (task, TARGET)}, W, budget=64, dual=dual)
    reward.model = Model()
    reward(prompts=[None], completions=[UNPARSABLE], completion_ids=[[1]], problem_id=["bw-1"])
    assert dual.weight == 1.0 and dual.trace == []
    Model.training = True
    reward(prompts=[None], completions=[UNPARSABLE], completion_ids=[[1]], problem_id=["bw-1"])
    assert dual.weight == 3.0  # 1 + 1 * (2 - 0)


@pytest.mark.parametrize("preset", ["tiny", "qwen3_4b", "qwen3_4b_lora", "qwen3_8b"])
def test_every_preset_has_a_valid_grpo_block_and_the_stage_reads_the_problems(preset):
    from support.pipeline_run import config

    from pipeline.stages import registry
    from pipeline.train.settings import block_problems

    cfg = config("/tmp", f"train={preset}", "stage=grpo")
    assert block_problems(cfg, registry()["grpo"].method) == []
    assert cfg.train.grpo.num_generations >= 2
    assert registry()["grpo"]().upstream(cfg) == ("make_cot", "sample_problems", "sft")  # train.init=sft
