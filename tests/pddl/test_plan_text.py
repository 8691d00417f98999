from __future__ import annotations

import pytest

from pipeline.errors import ConfigError
from pipeline.pddl import extract_final, parse_plan
from pipeline.pddl.plan_text import read_answer


@pytest.mark.parametrize(
    "line",
    [
        "(stack a b)",
        "stack a b",
        "stack(a, b)",
        "stack(a,b)",
        "1. (stack a b)",
        "1) stack a b",
        "Step 1: stack a b",
        "0.000: (stack a b) [1]",
        "- (STACK A B)",
        "`(stack a b)`",
        "(stack a b) ; put a on b",
    ],
)
def test_lenient_forms(line):
    (step,) = parse_plan(line)
    assert (step.name, step.args, step.error) == ("stack", ("a", "b"), None)


def test_blank_lines_comments_and_indices():
    steps = parse_plan("; plan\n\n(pick-up a)\n\n  ; note\n(stack a b)\n")
    assert [s.text for s in steps] == ["(pick-up a)", "(stack a b)"]
    assert [s.index for s in steps] == [0, 1]
    assert [s.line for s in steps] == [3, 6]


def test_final_wrapper_last_block_wins():
    text = "thinking <FINAL>(pick-up b)</FINAL> no wait\n<FINAL>\n1. (pick-up a)\n2. (stack a b)\n</FINAL>"
    assert [s.text for s in parse_plan(text)] == ["(pick-up a)", "(stack a b)"]


def test_unterminated_final_runs_to_the_end():
    assert extract_final("<FINAL>\n(pick-up a)\n(stack a") == "\n(pick-up a)\n(stack a"
    assert extract_final("no answer") is None


def test_strict_extraction_is_the_papers_an_unterminated_final_is_no_answer():
    cut = "<FINAL>\n(pick-up a)\n(stack a"
    assert extract_final(cut, "strict") is None and extract_final(cut, "lenient") is not None
    # A complete block then a cut-off one: the paper's regex finds the complete one (the last match).
    assert extract_final("<FINAL>(x)</FINAL> wait <FINAL>(y", "strict") == "(x)"
    two = "<FINAL>(x)</FINAL> no, <FINAL>(y)</FINAL>"
    assert extract_final(two, "strict") == extract_final(two, "lenient") == "(y)"
    # Case-sensitive and greedy, as printed: a stray closing tag stays inside the block.
    assert extract_final("<final>(x)</final>", "strict") is None and extract_final("<final>(x)</final>") == "(x)"
    assert extract_final("<FINAL>(x)</FINAL>(y)</FINAL>", "strict") == "(x)</FINAL>(y)"
    assert extract_final("<FINAL>(x)</FINAL>(y)</FINAL>", "lenient") == "(x)"


def test_an_unknown_extractor_names_the_key():
    with pytest.raises(ConfigError, match="eval.extract"):
        extract_final("<FINAL></FINAL>", "loose")


def test_unreadable_line_is_a_step_with_an_error():
    steps = parse_plan("(pick-up a)\nHere is the plan:\n(stack a b)")
    assert len(steps) == 3
    assert steps[1].error and "cannot read" in steps[1].error


def test_strict_accepts_only_pddl_lines():
    steps = parse_plan("(pick-up a)\npick-up b\n1. (stack a b)", strict=True)
    assert steps[0].error is None
    assert "expected a PDDL action line" in steps[1].error
    assert steps[2].error is not None


def test_strict_does_not_unwrap_final():
    steps = parse_plan("<FINAL>(pick-up a)</FINAL>", strict=True)
    assert steps[0].error is not None


def test_action_without_arguments():
    (step,) = parse_plan("(move-to-b )")
    assert step.text == "(move-to-b)"


# read_answer: the answers real LLMs write (shapes from PlanBench's published GPT-4, Llama-3.1-405B and o1-preview
# answers; tests/fixtures/planbench has the answers themselves).
BW_ACTIONS = ("pick-up", "put-down", "stack", "unstack")
BW_OBJECTS = ("a", "b", "c", "d")


def read(text: str):
    return read_answer(text, BW_ACTIONS, BW_OBJECTS)


@pytest.mark.parametrize(
    "text",
    [
        "```\n(unstack a b)\n(stack a c)\n```",
        "```pddl\n(unstack a b)\n(stack a c)\n```",
        "```plaintext\n(UNSTACK A B)\n(STACK A C)\n```",
        "[PLAN]\n(unstack a b)\n(stack a c)\n[PLAN_END]",
        "[QUERY PLAN]\n(unstack a b)\n(stack a c)\n[QUERY_PLAN_END]",
        "(plan\n  (unstack a b)\n  (stack a c)\n)",
        "Here is the plan in PDDL syntax:\n\n1. (unstack a b)\n2. (stack a c)\n",
        "Based on the domain, the plan is as follows (in PDDL syntax):\n(unstack a b)\n(stack a c)",
        "(unstack a b)\\\n(stack a c)",  # o1's markdown line breaks
        "(unstack a, b)\n(stack a, c)",
        "**Plan:**\n(unstack a b)\n(stack a c)\nNote that the goal is already partially satisfied, as a is clear.",
        "## Plan\n(unstack a b)\n(stack a c)\nThis plan achieves the goal in two steps.",
    ],
)
def test_read_answer_takes_the_plan_out_of_what_models_write(text):
    answer = read(text)
    assert [(s.text, s.error) for s in answer.steps] == [("(unstack a b)", None), ("(stack a c)", None)]
    assert answer.skipped or "\\" in text or "," in text  # what was skipped is said


def test_read_answer_says_what_it_skipped_where_and_why():
    text = "Here is the plan:\n```pddl\n[PLAN]\n(plan\n(unstack a b)\n)\n[PLAN_END]\n```\nThis should work fine."
    answer = read_answer(text, BW_ACTIONS, BW_OBJECTS, first_line=3)
    assert [(k.line, k.text, k.why.split(":")[0]) for k in answer.skipped] == [
        (3, "Here is the plan:", "prose"),
        (4, "```pddl", "code fence"),
        (5, "[PLAN]", "marker line"),
        (6, "(plan", "plan wrapper"),
        (8, ")", "plan wrapper"),
        (9, "[PLAN_END]", "marker line"),
        (10, "```", "code fence"),
        (11, "This should work fine.", "prose"),
    ]
    assert [(s.line, s.index) for s in answer.steps] == [(7, 0)]
    assert "the first ('this') no action of the domain" in answer.skipped[-1].why


@pytest.mark.parametrize(
    "text",
    [
        # A sentence between two steps may be a step in the model's words: skipping it could validate a wrong plan.
        "(unstack a b)\nThen we carefully lower it onto the table.\n(pick-up c)",
        "(unstack a b)\nput a on the table\n(pick-up c)",  # "put": the first part of put-down
        "(unstack a b)\nmove a to b",  # mostly objects: an action in other words, even at the end
        "(unstack a b)\npickup c now please",  # "pickup" is pick-up without its hyphen
        "Unstack block a from block b.\n(stack a c)",  # starts with an action name
        "(unstack a b):\n(stack a c)",  # an action with a colon is no lead-in
        "(unstack a b)\n(this plan is optimal)",  # parentheses: could be an action, so it is read
        "(unstack a b)\n2. (stack a c) frees b:\n(pick-up b)",  # a colon after an action is no lead-in
        "(unstack a b)\n[put-down a]\n(pick-up c)",  # a bracketed action is no marker
    ],
)
def test_read_answer_keeps_what_could_be_a_step_as_a_step(text):
    answer = read(text)
    assert answer.skipped == [] and [s.raw for s in answer.steps] == text.splitlines()
    assert any(s.error is not None or s.name not in BW_ACTIONS or len(s.args) != 2 for s in answer.steps)


def test_read_answer_of_prose_only_has_no_steps():
    answer = read("I could not find a plan for this problem.\nThe goal seems unreachable from here.")
    assert answer.steps == [] and len(answer.skipped) == 2


def test_parse_plan_is_unchanged_it_skips_nothing():
    steps = parse_plan("```\n(unstack a b)\n```")
    assert steps[0].error is not None and len(steps) == 3
