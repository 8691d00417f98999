"""The evaluation prompt (B.2.3), its training paraphrases, and rejected answers for preference pairs."""

from __future__ import annotations

import random

import pytest
from support.paths import BLOCKSWORLD, KEYS

from pipeline.cot import preference
from pipeline.cot.prompt import (
    PARAPHRASES,
    REQUEST,
    evaluation_chat,
    problem_prompt,
    template_paraphrase,
)
from pipeline.cot.template import template_cot
from pipeline.pddl import load_task
from pipeline.pddl.plan_text import extract_final
from pipeline.pddl.validate import validate_plan_text
from pipeline.planners import solve


@pytest.fixture(scope="module")
def case():
    task = load_task(BLOCKSWORLD / "domain.pddl", BLOCKSWORLD / "problems" / "p03.pddl")
    plans = {m: solve(task, m, 30).plan for m in ("optimal", "gbfs-add")}
    return task, plans


def test_the_evaluation_prompt_is_the_papers(case):
    task, _ = case
    system, user = evaluation_chat(problem_prompt(task.domain_text, task.strips))
    assert system["content"] == (
        "You are a robot assistant. Your task is to generate a plan given the initial and "
        "goal state. A plan is a sequence of actions."
    )
    text = user["content"]
    assert text.startswith("### General request###\n\n" + REQUEST)
    assert "Possible Predicates ### : (:predicates (clear ?x)" in text
    assert "Possible Actions ###: (:action pick-up" in text
    assert "Problem to Solve ###: Initial State: (arm-empty) (clear" in text
    assert " Goal State: (on " in text
    assert text.endswith("Output ###: Always output the final plan inside <FINAL> ... </FINAL>")
    assert ";" not in text  # comments removed


def test_negative_goals_are_shown_as_not():
    task = load_task(KEYS / "domain.pddl", KEYS / "problem.pddl") if (KEYS / "problem.pddl").exists() else None
    if task is None or not task.strips.goal_neg:
        pytest.skip("fixture has no negative goal")
    assert "(not (" in problem_prompt(task.domain_text, task.strips).goal_state


def test_paraphrase_changes_only_the_request(case):
    task, _ = case
    chat = evaluation_chat(problem_prompt(task.domain_text, task.strips))
    seen = set()
    for seed in range(40):
        out = template_paraphrase(chat, random.Random(seed))
        assert out[0] == chat[0]
        head, _, tail = chat[1]["content"].partition(REQUEST)
        assert out[1]["content"].startswith(head) and out[1]["content"].endswith(tail)
        seen.add(out[1]["content"])
    assert len(seen) == len(PARAPHRASES) + 1


@pytest.mark.parametrize("kind", ["corrupt", "short"])
def test_rejected_answers_are_worse_by_the_validator(case, kind):
    task, plans = case
    plan = plans["optimal"]
    answer = template_cot(task.strips, plan, random.Random(0)).text
    for seed in range(10):
        bad, detail = getattr(preference, kind)(task.strips, plan, answer, random.Random(seed))
        verdict = validate_plan_text(task.strips, extract_final(bad))
        assert not verdict.success
        if kind == "corrupt":
            assert verdict.first_invalid_step == detail["step"]
            assert detail["action"] in bad.split("<FINAL>")[0]  # the reasoning names the wrong step too
        else:
            assert verdict.valid and verdict.plan_length == detail["steps_kept"]
        assert preference.is_worse(task.strips, kind, bad, len(plan))
    assert not preference.is_worse(task.strips, kind, answer, len(plan))


@pytest.mark.parametrize("kind", ["corrupt", "short"])
def test_a_plan_only_answer_gets_a_plan_only_rejected_answer_worse_by_the_validator(case, kind):
    from pipeline.cot.compact import plan_answer

    task, plans = case
    plan = plans["optimal"]
    answer = plan_answer(plan)  # cot.style=plan: no reasoning to split by step
    for seed in range(10):
        bad, detail = getattr(preference, kind)(task.strips, plan, answer, random.Random(seed))
        assert bad.startswith("<FINAL>")  # written as the chosen answer is: the plan alone
        verdict = validate_plan_text(task.strips, extract_final(bad))
        assert not verdict.success
        if kind == "corrupt":
            assert verdict.first_invalid_step == detail["step"]
        else:
            assert verdict.valid and verdict.plan_length == detail["steps_kept"]
        assert preference.is_worse(task.strips, kind, bad, len(plan))


def test_a_longer_plan_is_worse_only_when_longer(case):
    task, plans = case
    short_plan, long_plan = plans["optimal"], plans["gbfs-add"]
    assert len(long_plan) > len(short_plan)
    long_answer = template_cot(task.strips, long_plan, random.Random(0)).text
    assert preference.is_worse(task.strips, "longer", long_answer, len(short_plan))
    assert not preference.is_worse(task.strips, "longer", long_answer, len(long_plan))
