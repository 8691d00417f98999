"""The compact format (cot.format=compact): problem -> prompt text -> answer -> parsed plan -> validator.

Each compact answer must read back, with the same <FINAL> reader and plan parser evaluate uses, to exactly
the plan it was made from, and that plan must succeed; the per-step deltas of the trace styles must be true
of the states the plan passes through (computed here independently, by the validator's trace).
"""

from __future__ import annotations

import re

import pytest
from support.bw_problems import bw_classic_problems

from pipeline.cot.compact import STYLES, SYSTEM, compact_answer, compact_chat, plan_answer
from pipeline.pddl.plan_text import extract_final, parse_plan
from pipeline.pddl.validate import trace, validate_plan_text
from pipeline.problems import problem_task

ATOM = re.compile(r"\((?:not )?\([^()]*\)\)|\([^()]*\)")
DELTA = re.compile(r"([+-])(\([^()]*\))")


@pytest.fixture(scope="module")
def drawn(tmp_path_factory):
    folder = tmp_path_factory.mktemp("compact")
    return folder, bw_classic_problems(folder)


def _task(problem, folder):
    return problem_task(problem, folder).strips


def _atoms(text: str) -> list[str]:
    return ATOM.findall(text)


def test_the_prompt_holds_every_init_and_goal_atom_grouped_by_object(drawn):
    folder, problems = drawn
    for p in problems:
        system, user = compact_chat(_task(p, folder))
        assert system == {"role": "system", "content": SYSTEM} and user["role"] == "user"
        init_line, goal_line = user["content"].split("\n")
        assert init_line.startswith("init: ") and goal_line.startswith("goal: ")
        init, goal = _atoms(init_line), _atoms(goal_line)
        assert sorted(init) == sorted(p.init) and len(init) == len(p.init)  # each atom once, none added
        assert sorted(goal) == sorted(p.goal)
        assert " ".join(init) == init_line.removeprefix("init: ")  # nothing but atoms on the line
        for atoms in (init, goal):
            firsts = [a.strip("()").split()[1] for a in atoms if len(a.strip("()").split()) > 1]
            # a block's facts sit together: the atoms about one first object form one run, runs in name order
            runs = [b for k, b in enumerate(firsts) if k == 0 or firsts[k - 1] != b]
            assert runs == sorted(set(firsts)), (p.id, atoms)
        assert init[0] == "(arm-empty)"  # no object: before every block's facts


def test_the_prompt_is_a_fraction_of_the_papers(drawn):
    from pipeline.kinds import kind

    folder, problems = drawn
    p = problems[-1]  # 5 blocks
    compact = sum(len(m["content"]) for m in compact_chat(_task(p, folder)))
    paper = sum(len(m["content"]) for m in kind("pddl").prompt(p, folder))
    assert compact < 300 and 5 * compact < paper  # 5 blocks: about 190 characters against about 1,450


@pytest.mark.parametrize("style", STYLES)
def test_each_styles_answer_reads_back_to_exactly_the_plan_and_succeeds(drawn, style):
    folder, problems = drawn
    for p in problems:
        task = _task(p, folder)
        answer = compact_answer(task, p.reference_plan, style)
        for mode in ("lenient", "strict"):
            final = extract_final(answer, mode)
            assert final is not None, (p.id, style, mode)
            assert [s.text for s in parse_plan(final, strict=mode == "strict")] == p.reference_plan
            verdict = validate_plan_text(task, final, strict=mode == "strict")
            assert verdict.success and verdict.plan_length == len(p.reference_plan), verdict.reason
        if style == "plan":
            assert answer == plan_answer(p.reference_plan) and answer.startswith("<FINAL>")
        else:  # one trace line per step before the plan
            assert len(answer.split("<FINAL>")[0].strip().splitlines()) == len(p.reference_plan)


def _delta_lines(answer: str) -> list[str]:
    return answer.split("<FINAL>")[0].strip().splitlines()


@pytest.mark.parametrize("style", ["symbolic", "template"])
def test_the_trace_lines_say_what_each_step_changes_truly(drawn, style):
    folder, problems = drawn
    for p in problems:
        task = _task(p, folder)
        states = [set(s) for s in trace(task, p.reference_plan)]
        lines = _delta_lines(compact_answer(task, p.reference_plan, style))
        for k, (line, action) in enumerate(zip(lines, p.reference_plan, strict=True)):
            before, after = states[k], states[k + 1]
            assert line.startswith(action + " "), line
            rest = line[len(action) :]
            if style == "template":
                checked, _, rest = rest.partition(" then ")
                assert checked.startswith(" if ")
                pre = set(_atoms(checked))
                assert pre and pre <= before, line  # every precondition it names held before the step
                assert len(pre) == len(_atoms(checked))
                name = action.strip("()").split()[0]
                expected = {"pick-up": 3, "put-down": 1, "stack": 2, "unstack": 3}[name]
                assert len(pre) == expected, line  # all of the action's preconditions, not a few
            else:
                assert " if " not in rest and " then " not in rest
            changes = DELTA.findall(rest)
            assert " ".join(s + a for s, a in changes) == rest.strip(), line  # nothing but +atom / -atom
            added = {a for s, a in changes if s == "+"}
            removed = {a for s, a in changes if s == "-"}
            assert len(added) + len(removed) == len(changes)  # no atom said twice
            assert added == after - before and removed == before - after, line
            assert added and removed  # a blocksworld move always changes something both ways


@pytest.mark.parametrize("style", ["symbolic", "template"])
def test_a_plan_that_does_not_apply_is_a_value_error_naming_the_step(drawn, style):
    folder, problems = drawn
    p = next(p for p in problems if len(p.reference_plan) >= 4)
    task = _task(p, folder)
    plan = list(p.reference_plan)
    broken = plan[:2] + plan[3:]  # the third action put down or stacks a block the arm no longer holds
    # steps are numbered from 0, as the validator's first_invalid_step is
    with pytest.raises(ValueError, match=rf"^step 2 {re.escape(plan[3])}: unmet precondition\(s\) \(holding "):
        compact_answer(task, broken, style)
    with pytest.raises(ValueError, match=r"^step 0: "):
        compact_answer(task, ["(fly b1)", *plan], style)


def test_an_unknown_style_is_a_value_error_naming_the_compact_styles(drawn):
    folder, problems = drawn
    task = _task(problems[0], folder)
    for style in ("llm", "direct", "bogus"):
        with pytest.raises(
            ValueError,
            match=rf"cot.style='{style}' has no compact answer; compact styles: "
            r"plan, symbolic, template",
        ):
            compact_answer(task, problems[0].reference_plan, style)
