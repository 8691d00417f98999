"""The PDDL kind's prompt and CoT answers in either format (cot.format: paper | compact)."""

from __future__ import annotations

import random

import pytest
from support.bw_problems import bw_classic_problems, solution_of

from pipeline.cot.compact import compact_answer, compact_chat, plan_answer
from pipeline.errors import ConfigError
from pipeline.kinds import kind
from pipeline.pddl.plan_text import extract_final, parse_plan
from pipeline.pddl.validate import trace, validate_plan_text
from pipeline.problems import problem_task
from pipeline.records import Reason

TEMPLATE = {"template": {"alternatives": 1, "backtrack": 0.0}}


@pytest.fixture(scope="module")
def drawn(tmp_path_factory):
    folder = tmp_path_factory.mktemp("pddl_cot")
    return folder, bw_classic_problems(folder, sizes=(4, 5))


def test_the_compact_prompt_through_the_kind_is_the_compact_chat(drawn):
    folder, problems = drawn
    k = kind("pddl")
    for p in problems:
        chat = k.prompt(p, folder, "compact")
        assert chat == compact_chat(problem_task(p, folder).strips)
        assert "### General request###" not in chat[1]["content"]
    paper = k.prompt(problems[0], folder)  # the default stays the paper's B.2.3 prompt
    assert paper == k.prompt(problems[0], folder, "paper") and "### General request###" in paper[1]["content"]


def test_an_unknown_format_is_a_config_error_naming_the_key(drawn):
    folder, problems = drawn
    with pytest.raises(ConfigError, match=r"cot.format: expected one of paper, compact, got 'bogus'"):
        kind("pddl").prompt(problems[0], folder, "bogus")


@pytest.mark.parametrize("style", ["plan", "symbolic", "template"])
def test_compact_answers_through_the_kind_are_the_compact_ones_and_succeed(drawn, style):
    folder, problems = drawn
    for p in problems:
        task = problem_task(p, folder).strips
        solution = solution_of(p, states=trace(task, p.reference_plan))
        got = kind("pddl").cot_answer(p, folder, solution, style, {"format": "compact", **TEMPLATE}, random.Random(0))
        answer = got.text
        assert got.rejection is None and answer == compact_answer(task, p.reference_plan, style)
        final = extract_final(answer)
        assert [s.text for s in parse_plan(final)] == p.reference_plan and validate_plan_text(task, final).success


def test_the_plan_style_is_the_plan_alone_in_the_paper_format_too(drawn):
    folder, problems = drawn
    p = problems[0]
    got = kind("pddl").cot_answer(p, folder, solution_of(p), "plan", {}, random.Random(0))
    assert got.rejection is None and got.text == plan_answer(p.reference_plan)


def test_the_paper_formats_trace_styles_are_not_the_compact_ones(drawn):
    folder, problems = drawn
    p = problems[0]
    task = problem_task(p, folder).strips
    solution = solution_of(p, states=trace(task, p.reference_plan))
    for style in ("symbolic", "template"):
        paper = kind("pddl").cot_answer(p, folder, solution, style, TEMPLATE, random.Random(0)).text
        compact = (
            kind("pddl")
            .cot_answer(p, folder, solution, style, {"format": "compact", **TEMPLATE}, random.Random(0))
            .text
        )
        assert paper and compact and paper != compact and len(compact) < len(paper)


@pytest.mark.parametrize("style", ["plan", "symbolic", "template"])
def test_a_solution_that_does_not_succeed_is_rejected_not_kept(drawn, style):
    folder, problems = drawn
    p = next(p for p in problems if len(p.reference_plan) >= 4)
    broken = solution_of(p, plan=p.reference_plan[:2] + p.reference_plan[3:])
    got = kind("pddl").cot_answer(p, folder, broken, style, {"format": "compact", **TEMPLATE}, random.Random(0))
    rejection = got.rejection
    assert got.text is None and rejection is not None and rejection.problem_id == p.id
    if style == "plan":  # the plan is not replayed to write it: the final check finds it fails
        assert rejection.reason == Reason.FINAL_FAILS
    else:
        assert rejection.reason == Reason.PLAN_INVALID and "step 2 " in rejection.detail
