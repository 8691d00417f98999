"""The paper's alignment CoT (B.3.2): an LLM explains a ground-truth plan; we keep only what checks out.

The answer's ``<REASON>...</REASON>`` block is the reasoning. It is kept when
the mechanical checks of :mod:`pipeline.cot.checks` pass (the plan's actions in
order, no claim that a false atom holds, any stated final plan equal to the
ground truth); the training answer is then that reasoning followed by the
ground-truth plan in ``<FINAL>`` tags, the format the evaluation prompt asks for.
"""

from __future__ import annotations

import re

from pipeline.cot.checks import check_reasoning
from pipeline.cot.prompt import ProblemPrompt
from pipeline.cot.template import assemble
from pipeline.pddl.ground import StripsTask
from pipeline.pddl.plan_text import format_plan, strip_final
from pipeline.prompts import render_chat

_REASON = re.compile(r"<REASON>(.*?)</REASON>", re.IGNORECASE | re.DOTALL)


def alignment_chat(description: str, prompt: ProblemPrompt, plan: list[str]) -> list[dict]:
    setting = f"{description.strip()}\n\nPredicates: {prompt.predicates}\n\nActions:\n{prompt.actions}"
    return render_chat(
        "cot_alignment",
        problem_setting=setting,
        initial_state=prompt.initial_state.removeprefix("Initial State: "),
        goal_state=prompt.goal_state.removeprefix("Goal State: "),
        plan=format_plan(plan).strip(),
    )


def extract_reason(text: str) -> tuple[str | None, str | None]:
    """(reasoning, None) from the last complete <REASON> block, or (None, why not)."""
    blocks = [b.strip() for b in _REASON.findall(text)]
    if blocks:
        # A model may echo the prompt's "<REASON><ANSWER_HERE></REASON>" after its real answer.
        real = [b for b in blocks if b and b != "<ANSWER_HERE>"]
        if real:
            return real[-1], None
        return None, "empty <REASON> block"
    if re.search(r"<REASON>", text, re.IGNORECASE):
        return None, "unterminated <REASON> block (answer cut off?)"
    return None, "answer has no <REASON> block"


def judge(task: StripsTask, plan: list[str], answer: str) -> tuple[str | None, str | None]:
    """(training answer, None) when the LLM's CoT passes every check, else (None, reason)."""
    reasoning, why = extract_reason(answer)
    if reasoning is None:
        return None, why
    problems = check_reasoning(task, plan, reasoning)
    if problems:
        return None, problems[0] + (f" (and {len(problems) - 1} more)" if len(problems) > 1 else "")
    # Every <FINAL> block inside the reasoning was checked equal to the plan; the answer ends with one.
    return assemble(strip_final(reasoning).rstrip(), plan), None
