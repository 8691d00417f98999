"""What can be checked mechanically in a chain of thought written by someone else (an LLM).

- ``actions_in_order``: the ground-truth plan's actions are mentioned in the
  reasoning, in plan order (as ``(name a b)``, ``name(a, b)`` or ``name a b``);
- ``false_precondition_claims``: in the part of the text about step k (from its
  "Step k" header, or else the mention of action k, to the next), a sentence
  that says an atom holds (``holds``, ``is true``, ``satisfied``, ``✓`` ...) and
  has no negation or hypothetical word. A sentence with a precondition cue
  (``precondition``, ``requires``, ``check``, ``current``, ``✓`` ...) is checked
  against the state before the step, one with an effect cue (``now``,
  ``after``, ``becomes`` ...) against the state after it, one with neither
  against both; sentences about the goal or the future are skipped. So
  calling an effect a precondition is caught. The check is conservative: an
  unclear sentence is not flagged;
- ``final_plan_mismatch``: every plan the text states in ``<FINAL>`` tags must
  be the ground truth.

:func:`run_checks` runs all three and names what each found (the names in
:data:`CHECKS`), so make_cot can filter on them (``cot.checks=filter``) or keep
every CoT and record the verdict (``cot.checks=record``, the paper's protocol).
"""

from __future__ import annotations

import re

from pipeline.pddl.ground import StripsTask
from pipeline.pddl.plan_text import final_blocks, parse_plan, strip_final
from pipeline.pddl.validate import simulate

_ATOM = re.compile(r"\(\s*([a-z][\w\-]*)((?:\s+[\w\-]+)*)\s*\)")
_TRUE = re.compile(r"\b(holds?|is true|are true|is satisfied|are satisfied|satisfied|is met|are met)\b|✓|✔")
_NEGATION = re.compile(
    r"\b(not|no|never|false|unmet|fails?|failed|lacks?|missing|isn't|aren't|doesn't|"
    r"don't|cannot|can't|without|unless|if|would|could|instead)\b|n't"
)
_SENTENCE = re.compile(r"[^.!?\n;]+")
# Which state a sentence speaks of: before the step (its preconditions) or after it (its effects).
_BEFORE = re.compile(r"\b(preconditions?|requires?|needs?|checks?|current(?:ly)?|before)\b|✓|✔")
_AFTER = re.compile(r"\b(now|after|afterwards|becomes?|results?|resulting)\b")
# Sentences about the goal or the future are not about this step's states.
_ELSEWHERE = re.compile(r"\b(goal|will|eventually|end|later|final(?:ly)?)\b")


def _action_regex(action: str) -> re.Pattern:
    name, *args = action.strip().strip("()").lower().split()
    n, a = re.escape(name), [re.escape(x) for x in args]
    paren = r"\(\s*" + n + "".join(r"\s+" + x for x in a) + r"\s*\)"
    call = n + r"\s*\(\s*" + r"\s*,\s*".join(a) + r"\s*\)"
    bare = r"(?<![\w\-])" + n + "".join(r"\s+" + x for x in a) + r"(?![\w\-])"
    return re.compile(f"{paren}|{call}|{bare}")


def action_positions(text: str, plan: list[str]) -> list[int] | None:
    """Start offsets of the plan's actions mentioned in order in ``text``; None if one is missing."""
    low = text.lower()
    positions, cursor = [], 0
    for action in plan:
        m = _action_regex(action).search(low, cursor)
        if m is None:
            return None
        positions.append(m.start())
        cursor = m.end()
    return positions


_STEP_HEADER = re.compile(r"^[\s#*>\-]*step\s*(\d+)\b", re.IGNORECASE | re.MULTILINE)


def step_sections(text: str, plan: list[str]) -> list[int] | None:
    """Start offsets of lines headed "Step 1", "Step 2", ... "Step n" (in order), or None when not all are there.

    Step headers mark where a step's paragraph starts more reliably than the
    first mention of its action, which often comes earlier ("this sets up step 3").
    """
    starts, want = [], 1
    for m in _STEP_HEADER.finditer(text):
        if int(m.group(1)) == want:
            starts.append(m.start())
            want += 1
    return starts if len(starts) == len(plan) else None


def step_starts(text: str, plan: list[str]) -> list[int] | None:
    """Where each step's paragraph starts: its "Step k" header, else the first mention of its action."""
    return step_sections(text, plan) or action_positions(text, plan)


def false_precondition_claims(task: StripsTask, plan: list[str], text: str, positions: list[int]) -> list[str]:
    states = simulate(task, plan)
    low = text.lower()
    problems = []
    bounds = positions + [len(low)]
    for k, action in enumerate(plan):
        segment = low[bounds[k] : bounds[k + 1]]
        for sentence in _SENTENCE.findall(segment):
            if not _TRUE.search(sentence) or _NEGATION.search(sentence) or _ELSEWHERE.search(sentence):
                continue
            before, after = bool(_BEFORE.search(sentence)), bool(_AFTER.search(sentence))
            if before == after:  # no cue, or both: either state will do
                states_to_check, when = (states[k], states[k + 1]), "before and after"
            elif before:
                states_to_check, when = (states[k],), "before"
            else:
                states_to_check, when = (states[k + 1],), "after"
            for m in _ATOM.finditer(sentence):
                name, args = m.group(1), tuple(m.group(2).split())
                if task.predicates.get(name) != len(args):
                    continue  # an action mention or not an atom of this domain
                atom = (name, args)
                if not any(task.holds(state, atom) for state in states_to_check):
                    problems.append(f"step {k + 1} {action}: says {m.group(0)} holds, but it is false {when} the step")
    return problems


# The checks by name, in the order they run (record fields and stats.json use these names).
CHECKS = ("final_plan_matches", "actions_in_order", "no_false_claims")


def run_checks(task: StripsTask, plan: list[str], text: str) -> dict[str, list[str] | None]:
    """What each check of :data:`CHECKS` finds in a CoT for ``plan``: its problems (empty: passed), or None
    when it could not run (the false-claims check needs to know where each step's part of the text starts)."""
    out: dict[str, list[str] | None] = {}
    mismatch = []
    for block in final_blocks(text):
        stated = [s.text for s in parse_plan(block)]
        if stated != [a.lower() for a in plan]:
            mismatch.append(
                f"final plan mismatch: a <FINAL> plan of the text has {len(stated)} steps and differs "
                f"from the ground truth ({len(plan)} steps)"
            )
            break
    out["final_plan_matches"] = mismatch
    text = strip_final(text)
    positions = action_positions(text, plan)
    out["actions_in_order"] = (
        []
        if positions is not None
        else ["actions out of order: the reasoning does not mention the plan's actions in plan order"]
    )
    # Step headers locate each step's part even when the actions are not all mentioned in order.
    starts = step_sections(text, plan) or positions
    out["no_false_claims"] = None if starts is None else false_precondition_claims(task, plan, text, starts)
    return out


def failed_checks(results: dict[str, list[str] | None]) -> dict[str, str]:
    """Check name -> its first problem (and how many more), for the checks that found one."""
    return {
        name: found[0] + (f" (and {len(found) - 1} more)" if len(found) > 1 else "")
        for name, found in results.items()
        if found
    }


def check_reasoning(task: StripsTask, plan: list[str], text: str) -> list[str]:
    """Every mechanical problem with a CoT for ``plan`` (empty when it passes), in the order of :data:`CHECKS`."""
    results = run_checks(task, plan, text)
    return [problem for name in CHECKS for problem in results[name] or []]
