"""PDDL chains of thought: the paper's prompt, verified answers in each style, and preference pairs.

Every answer kept ends in ``<FINAL>`` with the solution's plan; before it is
kept, that final plan is read back, replayed by the validator and compared
with the solution (one validation for the one hop that can change the plan:
the answer text). The solution's own plan is trusted: solve replayed it.
"""

from __future__ import annotations

import random
from pathlib import Path

from pipeline.cot import preference
from pipeline.cot.checks import check_reasoning
from pipeline.cot.compact import FORMATS, compact_answer, compact_chat, plan_answer
from pipeline.cot.llm_cot import align, alignment_chat
from pipeline.cot.prompt import evaluation_chat, problem_prompt
from pipeline.cot.symbolic import symbolic_cot
from pipeline.cot.template import check_claims, template_cot
from pipeline.errors import ConfigError
from pipeline.io import content_hash
from pipeline.pddl.ground import StripsTask
from pipeline.pddl.plan_text import extract_final, parse_plan
from pipeline.pddl.validate import validate_steps
from pipeline.problems import problem_task
from pipeline.records import CotRecord, PreferencePair, Problem, Reason, Rejection, Solution


def prompt(problem: Problem, files: Path, fmt: str = "paper") -> list[dict[str, str]]:
    """The paper's B.2.3 prompt (``fmt="paper"``) or the compact one (``fmt="compact"``, pipeline.cot.compact)."""
    task = problem_task(problem, files)
    if fmt == "compact":
        return compact_chat(task.strips)
    if fmt != "paper":
        raise ConfigError([f"cot.format: expected one of {', '.join(FORMATS)}, got {fmt!r}"])
    return evaluation_chat(problem_prompt(task.domain_text, task.strips))


def _reject(problem: Problem, reason: Reason, detail: str, solution: Solution | None = None, **info) -> Rejection:
    extra = {"split": problem.split, **({"plan": solution.plan, "plan_kind": solution.plan_kind} if solution else {})}
    return Rejection(reason, detail, family=problem.family, problem_id=problem.id, info={**extra, **info})


def verify_answer(task: StripsTask, plan: list[str], answer: str) -> tuple[Reason, str] | None:
    """Why an assistant answer cannot be kept (None when its final plan is the ground truth and succeeds)."""
    final = extract_final(answer)
    if final is None:
        return Reason.NO_FINAL, "no <FINAL> block"
    steps = parse_plan(final)
    verdict = validate_steps(task, steps)
    if not verdict.success:
        return Reason.FINAL_FAILS, f"final plan does not succeed: {verdict.reason}"
    if [s.text for s in steps] != plan:
        return Reason.FINAL_DIFFERS, "final plan differs from the ground truth"
    return None


def _checked(
    problem: Problem, task: StripsTask, solution: Solution, answer: str
) -> tuple[str | None, Rejection | None]:
    why = verify_answer(task, solution.plan, answer)
    return (answer, None) if why is None else (None, _reject(problem, *why, solution))


def cot_answer(
    problem: Problem, files: Path, solution: Solution, style: str, settings: dict, rng: random.Random
) -> tuple[str | None, Rejection | None]:
    task = problem_task(problem, files).strips
    plan = solution.plan
    if style == "plan":
        return _checked(problem, task, solution, plan_answer(plan))
    if settings.get("format", "paper") == "compact":
        try:
            answer = compact_answer(task, plan, style)
        except ValueError as exc:  # a solutions file edited by hand: the trace replays the plan and says so
            return None, _reject(problem, Reason.PLAN_INVALID, f"solve's plan does not succeed: {exc}", solution)
        return _checked(problem, task, solution, answer)
    if style == "template":
        beyond = task.adl_features()
        if beyond and beyond != ["action costs"]:  # its claims read a schema's literal lists: STRIPS only
            return None, _reject(
                problem, Reason.OTHER, "the template CoT needs STRIPS; this task uses " + ", ".join(beyond), solution
            )
        t = settings["template"]
        try:
            cot = template_cot(
                task,
                plan,
                rng,
                optimal=solution.plan_kind == "optimal",
                alternatives=int(t["alternatives"]),
                backtrack=float(t["backtrack"]),
            )
        except ValueError as exc:  # a solutions file edited by hand: the template replays the plan and says so
            return None, _reject(problem, Reason.PLAN_INVALID, f"solve's plan does not succeed: {exc}", solution)
        problems = check_claims(task, plan, cot.claims) + check_reasoning(task, plan, cot.text)
        if problems:
            return None, _reject(problem, Reason.CLAIMS_CONTRADICT, problems[0], solution)
        return _checked(problem, task, solution, cot.text)
    if style == "symbolic":
        return _checked(problem, task, solution, symbolic_cot(plan, solution.states))
    raise ValueError(f"cot style {style!r} is not made without an LLM")


def cot_request(problem: Problem, files: Path, solution: Solution, description: str) -> list[dict]:
    task = problem_task(problem, files)
    return alignment_chat(description, problem_prompt(task.domain_text, task.strips), solution.plan)


def cot_judge(problem: Problem, files: Path, solution: Solution, text: str) -> tuple[str | None, Rejection | None]:
    """An LLM's alignment CoT, judged: (answer, None) when it passes every check; (None, why) when there is
    nothing to keep (no reasoning, or its final plan fails); and (answer, Rejection) when only the mechanical
    checks object: the rejection (``llm_check_failed``) names them in ``info["checks"]``, and make_cot keeps
    the answer or not by ``cot.checks``."""
    task = problem_task(problem, files).strips
    answer, why, failed = align(task, solution.plan, text)
    if answer is None:
        return None, _reject(problem, Reason.LLM_CHECK_FAILED, why or "no explanation to keep", solution)
    kept, rejection = _checked(problem, task, solution, answer)
    if rejection is not None or not failed:
        return kept, rejection
    return kept, _reject(problem, Reason.LLM_CHECK_FAILED, "; ".join(failed.values()), solution, checks=failed)


def _chosen(records: list[CotRecord]) -> CotRecord:
    """The answer for the optimal plan, else for the shortest (the best known) one."""
    optimal = next((r for r in records if r.plan_kind == "optimal"), None)
    return optimal if optimal is not None else min(records, key=lambda r: r.length)


def _rejected_answer(
    kind: str, task: StripsTask, chosen: CotRecord, records: list[CotRecord], rng: random.Random
) -> tuple[str, dict] | None:
    if kind == "longer":
        longer = [r for r in records if r.length > chosen.length]
        return (longer[0].messages[-1]["content"], {"length": longer[0].length}) if longer else None
    return getattr(preference, kind)(task, chosen.plan, chosen.messages[-1]["content"], rng)


def preference_pairs(
    problem: Problem, files: Path, records: list[CotRecord], settings: dict
) -> tuple[list[PreferencePair], list[Rejection]]:
    """Chosen: the verified answer for the best plan; rejected: kinds drawn from ``mix``, each checked worse."""
    if not records:
        return [], []
    task = problem_task(problem, files).strips
    chosen = _chosen(records)
    rng = random.Random(content_hash([problem.id, chosen.plan, int(settings["seed"])]))
    options = {k: float(w) for k, w in settings["mix"].items() if float(w) > 0}
    pairs, rejected = [], []
    while options and len(pairs) < int(settings["pairs_per_problem"]):
        kind = rng.choices(list(options), weights=list(options.values()))[0]
        options.pop(kind)
        out = _rejected_answer(kind, task, chosen, records, rng)
        if out is None:
            continue
        bad_answer, detail = out
        if not preference.is_worse(task, kind, bad_answer, chosen.length):
            rejected.append(
                _reject(
                    problem,
                    Reason.PREFERENCE_NOT_WORSE,
                    f"rejected answer ({kind}) is not worse by the validator",
                    kind=kind,
                )
            )
            continue
        pairs.append(
            PreferencePair(
                problem_id=problem.id,
                family=problem.family,
                split=problem.split,
                length_bin=problem.length_bin,
                style=chosen.style,
                rejected_kind=kind,
                prompt=chosen.messages[:-1],
                chosen=[chosen.messages[-1]],
                rejected=[{"role": "assistant", "content": bad_answer}],
                detail=detail,
            )
        )
    return pairs, rejected
