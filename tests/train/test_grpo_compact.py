"""grpo's reward on compact-format answers (cot.format=compact), as the learning quickstart's policy writes them.

The answers are what make_cot's compact record builder writes (the plan, or a per-step trace, then the plan in
<FINAL> tags); the reward must read them back with the validator: a labelled plan succeeds at no cost, a wrong
step costs, a missing block is unparsable, a cut answer pays the over-budget cost.
"""

from __future__ import annotations

import pytest
from omegaconf import OmegaConf
from support.bw_problems import bw_classic_problems

from pipeline.cot.compact import compact_answer, plan_answer
from pipeline.problems import problem_task
from pipeline.train.grpo import DualAscent, ValidatorReward, Weights, own_schedule, score_answer

W = Weights(success=1.0, progress=1.0, invalid=1.0, unparsable=1.0, over_budget=0.5)


@pytest.fixture(scope="module")
def drawn(tmp_path_factory):
    folder = tmp_path_factory.mktemp("bw")
    problems = bw_classic_problems(folder)
    return [(p, problem_task(p, folder).strips) for p in problems]


def test_a_labelled_plan_in_every_compact_style_succeeds_at_no_cost(drawn):
    for p, task in drawn:
        for style in ("plan", "symbolic", "template"):
            text = compact_answer(task, list(p.reference_plan), style)
            s = score_answer(task, list(p.target), text, tokens=40, budget=96)
            assert (s.success, s.progress, s.unparsable, s.invalid, s.over_budget) == (
                True,
                1.0,
                False,
                False,
                False,
            ), (p.id, style)
            assert s.reward(W, cost_weight=0.5) == 2.0


def test_a_valid_prefix_earns_progress_without_success_or_cost(drawn):
    p, task = next((p, t) for p, t in drawn if len(p.reference_plan) >= 4)
    s = score_answer(task, list(p.target), plan_answer(list(p.reference_plan[:2])), tokens=10, budget=96)
    assert (s.success, s.unparsable, s.invalid) == (False, False, False)
    assert 0.0 < s.progress < 1.0 and s.cost(W) == 0.0


def test_a_step_whose_preconditions_fail_is_invalid_and_costs(drawn):
    for p, task in drawn:
        # the first step again after the second: the block it picks up or unstacks is no longer where it was
        bad = [p.reference_plan[0], p.reference_plan[1], p.reference_plan[0]]
        s = score_answer(task, list(p.target), plan_answer(bad), tokens=12, budget=96)
        assert (s.success, s.unparsable, s.invalid) == (False, False, True), p.id
        assert s.reward(W, cost_weight=0.5) == pytest.approx(s.progress - 0.5)


def test_an_answer_without_a_final_block_or_steps_is_unparsable(drawn):
    p, task = drawn[0]
    plan_lines = "\n".join(p.reference_plan)
    for text in (plan_lines.replace("(", "[").replace(")", "]"), "<FINAL>\n</FINAL>", "init: (arm-empty)", ""):
        s = score_answer(task, list(p.target), text, tokens=8, budget=96)
        assert (s.success, s.progress, s.unparsable) == (False, 0.0, True), text
        assert s.reward(W, cost_weight=0.5) == -0.5


def test_a_cut_answer_pays_the_over_budget_cost_and_the_lenient_reader_keeps_its_steps(drawn):
    p, task = next((p, t) for p, t in drawn if len(p.reference_plan) >= 4)
    cut = plan_answer(list(p.reference_plan)).split("</FINAL>")[0]  # no closing tag: ran into the budget
    lenient = score_answer(task, list(p.target), cut, tokens=96, budget=96)
    assert lenient.success and lenient.over_budget and lenient.cost(W) == 0.5
    strict = score_answer(task, list(p.target), cut, tokens=96, budget=96, extract="strict")
    assert not strict.success and strict.unparsable and strict.cost(W) == 1.5


def test_the_reward_function_scores_a_group_of_compact_answers_as_trl_passes_them(drawn):
    p, task = next((p, t) for p, t in drawn if len(p.reference_plan) >= 4)
    good = plan_answer(list(p.reference_plan))
    answers = [good, plan_answer(list(p.reference_plan[:2])), "(pick-up", good.replace("<FINAL>", "")]
    reward = ValidatorReward({p.id: (task, list(p.target))}, W, budget=96, dual=DualAscent(0.5, 0.1, 0.1, False))
    out = reward(
        prompts=[None] * 4,
        completions=[[{"role": "assistant", "content": a}] for a in answers],
        completion_ids=[[1] * 10] * 4,
        problem_id=[p.id] * 4,
    )
    assert out[0] == 2.0 and 0.0 < out[1] < 1.0 and out[2] == -0.5 and out[3] == -0.5
    assert reward.scored == 4


def _block(**kw):
    return OmegaConf.create({"learning_rate": None, "per_device_batch_size": None, "max_steps": None, **kw})


def test_grpo_takes_its_own_learning_rate_batch_and_steps_and_a_set_train_max_steps_still_wins():
    shared = {"learning_rate": 3e-3, "per_device_train_batch_size": 32, "max_steps": -1, "num_train_epochs": 8}
    assert own_schedule(dict(shared), _block(), OmegaConf.create({"max_steps": -1})) == shared
    block = _block(learning_rate=2e-5, per_device_batch_size=128, max_steps=150)
    own = own_schedule(dict(shared), block, OmegaConf.create({"max_steps": -1}))
    assert own["learning_rate"] == 2e-5 and own["max_steps"] == 150 and own["per_device_train_batch_size"] == 128
    quick = own_schedule({**shared, "max_steps": 5}, _block(max_steps=150), OmegaConf.create({"max_steps": 5}))
    assert quick["max_steps"] == 5
