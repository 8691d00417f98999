"""Score a model's answer with the validator: the last <FINAL> block, read by the lenient plan parser.

A weak model's answer is usually the problem case: no <FINAL> block, an empty
plan, unknown actions, arguments of the wrong type. Each is a failed record
with its reason, never an exception.

The fields (the ``Score`` record's; see pipeline/pddl/validate.py for the
definitions): ``success`` (eq. 9) and ``progress_score`` (eq. 10) compare the
final state with the problem's target state when it is known, with the PDDL
goal otherwise (``scored_against`` says which); ``goal_reached``,
``goal_fraction`` and ``goal_progress_score`` always compare with the goal.
``eval.progress`` picks eq. 10's reading: ``target`` (the target's predicates, statics
left out) or ``paper`` (full states, statics included: validate.full_state_progress, which
needs the problem's reference plan); ``metrics["progress"]`` says ``paper`` when used.
``metrics["extract"]`` names the <FINAL> reader used (eval.extract); the lenient
one reads the block with ``plan_text.read_answer`` (past code fences, prose and
markers) and ``metrics["skipped"]`` lists the lines it skipped, each
``{"line", "text", "why"}``; the strict one is the paper's reader, unchanged.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import asdict

from pipeline.pddl.ground import StripsTask
from pipeline.pddl.plan_text import Answer, extract_final, parse_plan, read_answer
from pipeline.pddl.validate import Verdict, simulate, validate_steps

# For evaluate's cache key: bump when the Score fields or their meaning change, so that answers scored by older
# code are scored again, not loaded (a missing field is an error) or reused with another meaning.
# 2: success/progress_score against the target state; goal_progress_score and scored_against added.
# 3: the lenient reader skips code fences, prose and markers (metrics["skipped"]): its verdicts changed; a solved
#    answer's metrics carry its length and cost.
SCORE_FORMAT = 3

PROGRESS_READINGS = ("target", "paper")  # the values of eval.progress


def score(
    task: StripsTask,
    output: str,
    target: Sequence[str] | None = None,
    extract: str = "lenient",
    progress: str = "target",
    reference: Sequence[str] | None = None,
) -> dict:
    """The eval record fields for one answer.

    ``target``: the problem's full target state (Problem.target; empty when unknown). ``extract``: "lenient"
    (an unterminated <FINAL> counts to the end of the text) or "strict" (the paper's: it is no answer).
    ``progress``: eq. 10's reading, "target" or "paper"; ``reference``: the problem's reference plan, whose
    end state the paper reading completes the target with (ValueError when it is not a valid plan).
    """
    if progress not in PROGRESS_READINGS:
        raise ValueError(f"eval.progress: expected one of {', '.join(PROGRESS_READINGS)}, got {progress!r}")
    end = simulate(task, list(reference or []))[-1] if progress == "paper" and target else None
    final = extract_final(output, extract)
    if final is None:
        why = "no <FINAL> block in the answer"
        if extract == "strict" and "<FINAL>" in output:
            why = "no complete <FINAL>...</FINAL> block in the answer (strict extraction)"
        return _failed(why, task, target, extract, end)
    answer = read_final(task, output, final, extract)
    steps = answer.steps
    verdict = validate_steps(task, steps, target, end)
    reason = verdict.reason
    if not steps and not verdict.goal_reached:
        reason = "empty plan in <FINAL> (the goal does not hold initially)"
    return _fields(
        verdict,
        [s.text for s in steps],
        verdict.valid,
        verdict.goal_reached,
        verdict.success,
        verdict.first_invalid_step,
        reason,
        extract,
        answer,
        end is not None,
    )


def read_final(task: StripsTask, output: str, final: str, extract: str) -> Answer:
    """The plan of an answer's <FINAL> text as ``extract`` reads it (strict: the paper's, nothing skipped)."""
    if extract == "strict":
        return Answer(parse_plan(final))
    # Line numbers into the whole answer, so a skipped line can be found in it.
    first_line = output[: output.rfind(final)].count("\n") + 1 if final else 1
    return read_answer(final, task.schemas, task.objects, first_line)


def _failed(reason: str, task: StripsTask, target: Sequence[str] | None, extract: str, end: int | None) -> dict:
    verdict = validate_steps(task, [], target, end)  # scores of the initial state: nothing was done
    return _fields(verdict, [], False, False, False, None, reason, extract, Answer([]), end is not None)


def _fields(
    verdict: Verdict, plan, valid, goal_reached, success, first_invalid, reason, extract, answer, full=False
) -> dict:
    return {
        "plan": plan,
        "valid": valid,
        "goal_reached": goal_reached,
        "success": success,
        "goal_fraction": verdict.goal_fraction,
        "progress_score": verdict.progress_score,
        "goal_progress_score": verdict.goal_progress_score,
        "scored_against": verdict.scored_against,
        "first_invalid_step": first_invalid,
        "reason": reason,
        "metrics": {"extract": extract}
        | ({"progress": "paper"} if full else {})  # eq. 10 on full states (eval.progress=paper)
        | ({"skipped": [asdict(k) for k in answer.skipped]} if extract == "lenient" else {})
        # a solved answer's length and :action-costs total (the length without costs): the report's means
        | ({"length": len(plan), "cost": verdict.cost} if success else {}),
    }


def majority(outputs: list[str], extract: str = "lenient") -> int:
    """Index of the answer whose extracted plan most samples agree on (the first such answer on a tie)."""
    plans = []
    for out in outputs:
        final = extract_final(out, extract)
        plans.append(None if final is None else tuple(s.text for s in parse_plan(final)))
    counts = Counter(p for p in plans if p is not None)
    if not counts:
        return 0
    best = max(counts.values())
    return next(i for i, p in enumerate(plans) if p is not None and counts[p] == best)
