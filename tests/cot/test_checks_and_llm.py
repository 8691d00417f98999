"""Mechanical checks of someone else's CoT, and the LLM style's keep-or-reject decision."""

from __future__ import annotations

import random

import pytest
from support.paths import BLOCKSWORLD

from pipeline.cot.checks import action_positions, check_reasoning
from pipeline.cot.llm_cot import alignment_chat, extract_reason, judge
from pipeline.cot.prompt import problem_prompt
from pipeline.cot.template import template_cot
from pipeline.pddl import load_task, trace
from pipeline.planners import solve


@pytest.fixture(scope="module")
def case():
    task = load_task(BLOCKSWORLD / "domain.pddl", BLOCKSWORLD / "problems" / "p02.pddl")
    plan = solve(task, "optimal", 30).plan
    assert len(plan) >= 4
    return task, plan


def _good_reasoning(task, plan) -> str:
    return template_cot(task.strips, plan, random.Random(0)).reasoning


def test_actions_are_found_in_order_in_any_common_form(case):
    _, plan = case
    name, *args = plan[0].strip("()").split()
    forms = [plan[0], f"{name}({', '.join(args)})", f"{name} {' '.join(args)}"]
    for form in forms:
        text = f"First {form}. Then " + " then ".join(plan[1:])
        assert action_positions(text, plan) is not None, form
    swapped = " ".join([plan[1], plan[0], *plan[2:]])
    assert action_positions(swapped, plan) is None


def test_a_claim_that_a_false_precondition_holds_is_caught(case):
    task, plan = case
    good = _good_reasoning(task, plan)
    assert check_reasoning(task.strips, plan, good) == []
    states = trace(task.strips, plan)
    blocks = sorted(task.strips.objects)
    false_atom = next(
        f"(on {a} {b})" for a in blocks for b in blocks if a != b and f"(on {a} {b})" not in states[1] + states[2]
    )
    lie = good.replace("Step 2", f"Step 2\nHere {false_atom} is true.", 1)
    problems = check_reasoning(task.strips, plan, lie)
    assert len(problems) == 1 and false_atom in problems[0] and problems[0].startswith("step 2 ")
    hedged = good.replace("Step 2", f"Step 2\nIf {false_atom} were true it would help.", 1)
    assert check_reasoning(task.strips, plan, hedged) == []
    action = good.replace("Step 2", "Step 2\nHere (pick-up a) holds.", 1)
    assert check_reasoning(task.strips, plan, action) == []  # an action mention is not an atom
    invented = good.replace("Step 2", "Step 2\nHere (on zz yy) is true.", 1)
    assert "(on zz yy)" in check_reasoning(task.strips, plan, invented)[0]  # nor is a made-up object true


def test_a_stated_final_plan_must_be_the_ground_truth(case):
    task, plan = case
    good = _good_reasoning(task, plan)
    wrong = good + "\n<FINAL>\n" + "\n".join(plan[:-1]) + "\n</FINAL>"
    assert "final plan mismatch" in check_reasoning(task.strips, plan, wrong)[0]
    right = good + "\n<FINAL>\n" + "\n".join(plan) + "\n</FINAL>"
    assert check_reasoning(task.strips, plan, right) == []


def test_reason_extraction():
    assert extract_reason("blah <REASON>because</REASON>") == ("because", None)
    assert extract_reason("<REASON>a</REASON> <REASON>b</REASON>")[0] == "b"
    assert extract_reason("no tags")[1] == "answer has no <REASON> block"
    assert "unterminated" in extract_reason("<REASON> cut off")[1]
    assert extract_reason("<REASON><ANSWER_HERE></REASON>")[1] == "empty <REASON> block"


def test_judge_keeps_a_faithful_cot_and_rejects_a_wrong_one(case):
    task, plan = case
    good = _good_reasoning(task, plan)
    answer, why = judge(task.strips, plan, f"<REASON>{good}</REASON>")
    assert why is None and answer.endswith("</FINAL>")
    assert answer.count("<FINAL>") == 1 and "\n".join(plan) in answer
    out_of_order = "\n".join([f"Step {i + 1}: {a}" for i, a in enumerate(reversed(plan))])
    answer, why = judge(task.strips, plan, f"<REASON>{out_of_order}</REASON>")
    assert answer is None and why.startswith("actions out of order")


def test_alignment_prompt_carries_the_plan_and_states(case):
    task, plan = case
    chat = alignment_chat("Blocks on a table.", problem_prompt(task.domain_text, task.strips), plan)
    assert [m["role"] for m in chat] == ["system", "user"]
    user = chat[1]["content"]
    assert user.startswith("Problem Setting: ### Blocks on a table.")
    assert "Correct plan of actions: " + "\n".join(plan) in user
    assert "{ <REASON><ANSWER_HERE></REASON> }" in user
    assert "Explore a few applicable actions" in chat[0]["content"]


def test_an_effect_called_a_precondition_is_caught(case):
    task, plan = case
    states = trace(task.strips, plan)
    effect = next(a for a in states[1] if a not in states[0])  # true only after step 1
    text = f"Step 1: {plan[0]}. Precondition check: {effect} holds.\n" + "\n".join(
        f"Step {k + 1}: {a}." for k, a in enumerate(plan) if k
    )
    problems = check_reasoning(task.strips, plan, text)
    assert problems and effect in problems[0] and "false before the step" in problems[0]
    after = text.replace(f"Precondition check: {effect} holds", f"Now {effect} is true")
    assert check_reasoning(task.strips, plan, after) == []
    goal = text.replace(f"Precondition check: {effect} holds", f"The goal requires {effect} to hold at the end")
    assert check_reasoning(task.strips, plan, goal) == []


def test_every_stated_final_plan_must_be_the_ground_truth_and_only_one_is_kept(case):
    task, plan = case
    good = _good_reasoning(task, plan)
    wrong_first = (
        f"{good}\n<FINAL>\n{plan[0]}\n</FINAL>\nOops, the full plan:\n<FINAL>\n" + "\n".join(plan) + "\n</FINAL>"
    )
    assert "final plan mismatch" in check_reasoning(task.strips, plan, wrong_first)[0]
    twice = good + "".join("\n<FINAL>\n" + "\n".join(plan) + "\n</FINAL>" for _ in range(2))
    answer, why = judge(task.strips, plan, f"<REASON>{twice}</REASON>")
    assert why is None and answer.count("<FINAL>") == 1


def test_an_echoed_placeholder_does_not_hide_the_answer(case):
    task, plan = case
    good = _good_reasoning(task, plan)
    answer, why = judge(task.strips, plan, f"<REASON>{good}</REASON>\n{{ <REASON><ANSWER_HERE></REASON> }}")
    assert why is None and answer.startswith(good[:40])


def test_each_check_is_named_and_align_keeps_what_the_checks_object_to(case):
    from pipeline.cot.checks import CHECKS, run_checks
    from pipeline.cot.llm_cot import align

    task, plan = case
    good = _good_reasoning(task, plan)
    assert run_checks(task.strips, plan, good) == {name: [] for name in CHECKS}
    reversed_steps = "\n".join(f"Step {k + 1}: {a}" for k, a in enumerate(reversed(plan)))
    bad = reversed_steps + "\n<FINAL>\n" + plan[0] + "\n</FINAL>"
    results = run_checks(task.strips, plan, bad)
    assert results["final_plan_matches"] and results["actions_in_order"] and results["no_false_claims"] == []
    answer, why, failed = align(task.strips, plan, f"<REASON>{bad}</REASON>")
    # the training answer is made all the same: the reasoning, then the ground truth as the only <FINAL>
    assert why is None and set(failed) == {"final_plan_matches", "actions_in_order"}
    assert answer.count("<FINAL>") == 1 and answer.endswith("<FINAL>\n" + "".join(f"{a}\n" for a in plan) + "</FINAL>")
    assert judge(task.strips, plan, f"<REASON>{bad}</REASON>")[0] is None  # judge still filters
    # without step headers or the actions in order, the false-claims check cannot place its sentences
    assert run_checks(task.strips, plan, "I shuffle blocks around.")["no_false_claims"] is None
    assert align(task.strips, plan, "no tags") == (None, "answer has no <REASON> block", {})


def test_the_example_goes_right_after_the_line_that_refers_to_it(case):
    from pipeline.cot.llm_cot import EXAMPLE_LINE, example_block, with_example

    task, plan = case
    chat = alignment_chat("Blocks on a table.", problem_prompt(task.domain_text, task.strips), plan)
    answer = template_cot(task.strips, plan, random.Random(0)).text
    block = example_block(chat, answer)
    assert block.startswith("EXAMPLE reasoning\n\nInitial State: ") and "Correct plan of actions: " in block
    assert "Problem Setting" not in block and "<FINAL>" not in block and block.endswith("</REASON>")
    out = with_example(chat, block)
    assert out[1:] == chat[1:] and EXAMPLE_LINE + "\n\n" + block in out[0]["content"]
    assert EXAMPLE_LINE in chat[0]["content"] and "EXAMPLE reasoning\n" not in chat[0]["content"]
    with pytest.raises(ValueError, match="EXAMPLE"):
        with_example([{"role": "system", "content": "other"}, chat[1]], block)


def test_a_paraphrase_answer_is_used_only_when_it_is_a_finished_rewording():
    from pipeline.cot.prompt import REQUEST, read_paraphrase

    good = "Find the actions that lead from the initial state to the goal; predicates are static or dynamic."
    assert read_paraphrase(f'<think>let me see</think>\n"{good}"', "stop") == (good, None)
    assert read_paraphrase(good, "length")[1] == "answer not finished (length)"
    assert read_paraphrase("<b>" + good + "</b>", "stop")[1] == "answer has tags"
    assert read_paraphrase("ok", "stop")[1].startswith("answer length 2")
    assert read_paraphrase(REQUEST.upper(), "stop")[1] == "answer repeats the original"
    assert read_paraphrase("  ", "stop")[1] == "empty answer"
