"""How good is a candidate domain, measured against a reference domain on a set of problems.

- **soundness**: of the plans the candidate domain lets a planner find, the
  share the reference domain accepts (valid and reaching the goal), over the
  problems where the candidate found a plan (None when it found none);
- **completeness**: of the reference domain's plans, the share the candidate
  domain accepts, over the problems the reference solved (None when none).

Problems are PDDL texts written for the reference domain. The candidate sees
each one translated into its own vocabulary: its domain name, its constants
(a reference constant the candidate lacks becomes a problem object), initial
atoms of predicates it lacks (or with another arity) dropped. A problem it
still cannot read (an object type it lacks, a goal predicate it lacks) is a
failure with the reason, for soundness and completeness alike. Plans are
compared as action strings, so the candidate must name actions and their
parameters as the reference does; actions it lacks make reference plans
fail on it.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from pipeline.errors import PipelineError
from pipeline.pddl import PlanningTask, domain_task, parse_task, validate_actions
from pipeline.pddl.ground import StripsTask
from pipeline.pddl.parse import domain_name_of
from pipeline.pddl.write import problem_text

MAX_FAILURES = 10


@dataclass
class _Item:
    index: int
    reference: PlanningTask | None = None
    candidate: PlanningTask | None = None
    error: str | None = None  # the reference could not read the problem
    candidate_error: str | None = None  # the candidate could not read it
    reference_plan: list[str] | None = None
    reference_status: str = ""
    candidate_plan: list[str] | None = None
    candidate_status: str = ""


def candidate_task(cand: StripsTask, cand_text: str, ref: StripsTask) -> PlanningTask:
    """The reference problem in the candidate's vocabulary (ValueError when it cannot be said there)."""
    typed = any(t != "object" for t in cand.type_ancestors)
    objects = {}
    for o, t in sorted(ref.objects.items()):
        if o in cand.constants:
            if typed and not cand.is_of_type(o, t) and t != "object":
                raise ValueError(f"object {o} - {t}: the candidate declares it as a constant of type {cand.objects[o]}")
            continue
        if not typed:
            t = "object"
        elif t not in cand.type_ancestors:
            raise ValueError(f"object {o}: the candidate has no type '{t}'")
        objects[o] = t

    def known(atom):
        return cand.predicates.get(atom[0]) == len(atom[1])

    bad_goal = [a for a in (*ref.goal_pos, *ref.goal_neg) if not known(a)]
    if bad_goal:
        p, args = bad_goal[0]
        raise ValueError(
            f"goal atom ({p}{''.join(' ' + a for a in args)}): the candidate has no predicate {p}/{len(args)}"
        )
    init = sorted(a for a in ref.init_atoms if known(a))
    strips = cand.instance(objects, init, list(ref.goal_pos), list(ref.goal_neg))
    text = problem_text(
        "candidate-problem", domain_name_of(cand_text), objects, init, list(ref.goal_pos), list(ref.goal_neg), typed
    )
    return PlanningTask(cand_text, text, "<candidate>", "<candidate problem>", None, strips)


def _solve(task: PlanningTask, mode: str, timeout: float) -> tuple[list[str] | None, str]:
    from pipeline.planners import solve

    try:
        result = solve(task, mode, timeout=timeout)
    except PipelineError:
        return None, "error"
    return (result.plan if result.status.found else None), result.status.value


def _tally(values) -> dict[str, int]:
    out: dict[str, int] = {}
    for v in values:
        out[v] = out.get(v, 0) + 1
    return dict(sorted(out.items()))


def _read_items(
    candidate_domain_text: str, reference_domain_text: str, texts: list[str], reference_plans
) -> tuple[list[_Item], str | None]:
    """Every problem read by both domains (each failure kept on its item); the candidate's parse error."""
    cand_error = None
    try:
        cand_dom = domain_task(candidate_domain_text, "<candidate>")
    except PipelineError as exc:
        cand_dom, cand_error = None, f"candidate domain does not parse: {exc}"
    items = []
    for i, text in enumerate(texts):
        item = _Item(i)
        items.append(item)
        try:
            item.reference = parse_task(reference_domain_text, text, "<reference>", f"<problem {i}>")
            _ = item.reference.strips  # ground in this thread, before the pool
        except PipelineError as exc:
            item.error = f"reference cannot read the problem: {exc}"
            continue
        if cand_dom is None:
            item.candidate_error = cand_error
        else:
            try:
                item.candidate = candidate_task(cand_dom, candidate_domain_text, item.reference.strips)
            except (ValueError, PipelineError) as exc:
                item.candidate_error = f"candidate cannot read the problem: {exc}"
        if reference_plans is not None:
            plan = reference_plans[i]
            item.reference_plan = list(plan) if plan is not None else None
            item.reference_status = "given" if plan is not None else "none given"
    return items, cand_error


class _Judgement:
    """The cross-validation of the plans: soundness and completeness counts, and every failure."""

    def __init__(self, items: list[_Item]):
        self.failures: list[dict] = []
        self.counts = {"unreadable_by_reference": 0, "unreadable_by_candidate": 0, "unsound": 0, "incomplete": 0}
        self.cand_solved = self.ref_solved = self.sound = self.complete = 0
        for item in items:
            self._judge(item)

    def _fail(self, item: _Item, kind: str, reason: str, plan: list[str] | None = None) -> None:
        self.counts[kind] += 1
        self.failures.append(
            {"problem": item.index, "kind": kind, **({"plan": plan} if plan else {}), "reason": reason}
        )

    def _judge(self, item: _Item) -> None:
        if item.error:
            self._fail(item, "unreadable_by_reference", item.error)
            return
        if item.candidate_error:
            self._fail(item, "unreadable_by_candidate", item.candidate_error)
        if item.candidate_plan is not None:
            self.cand_solved += 1
            verdict = validate_actions(item.reference.strips, item.candidate_plan)
            if verdict.success:
                self.sound += 1
            else:
                self._fail(
                    item,
                    "unsound",
                    f"the reference rejects the candidate's plan: {verdict.reason}",
                    item.candidate_plan,
                )
        if item.reference_plan is not None:
            self.ref_solved += 1
            if item.candidate is None:
                return  # unreadable by the candidate: counted above, not accepted
            verdict = validate_actions(item.candidate.strips, item.reference_plan)
            if verdict.success:
                self.complete += 1
            else:
                self._fail(
                    item,
                    "incomplete",
                    f"the candidate rejects the reference plan: {verdict.reason}",
                    item.reference_plan,
                )


def domain_quality(
    candidate_domain_text: str,
    reference_domain_text: str,
    problems: Sequence[str | Path],
    timeout: float = 10.0,
    planner_mode: str = "ff",
    workers: int = 2,
    reference_plans: Sequence[list[str] | None] | None = None,
    max_failures: int = MAX_FAILURES,
    reference_mode: str | None = None,
) -> dict:
    """Soundness and completeness of a candidate domain against a reference, with counts and failures.

    ``problems``: PDDL problem texts (or paths to them) for the reference domain.
    ``reference_plans``: the reference's plans when already known (one per
    problem, None for none), which spares solving with the reference.
    ``reference_mode``: the planner mode for the reference (default
    ``planner_mode``), e.g. ``bw-optimal`` for blocksworld; the candidate is
    always solved with ``planner_mode``. Planner calls run ``workers`` at a time.
    """
    from pipeline.planners import MODES

    for mode in (planner_mode, reference_mode):
        if mode is not None and mode not in MODES:
            raise ValueError(f"unknown planner mode '{mode}'; choose one of {', '.join(MODES)}")
    t0 = time.monotonic()
    texts = [Path(p).read_text(encoding="utf-8") if isinstance(p, Path) else p for p in problems]
    if reference_plans is not None and len(reference_plans) != len(texts):
        raise ValueError(f"reference_plans has {len(reference_plans)} entries for {len(texts)} problems")
    items, cand_error = _read_items(candidate_domain_text, reference_domain_text, texts, reference_plans)

    def work(item: _Item) -> None:
        if item.reference is None:
            return
        if item.reference_plan is None and reference_plans is None:
            item.reference_plan, item.reference_status = _solve(item.reference, reference_mode or planner_mode, timeout)
        if item.candidate is not None:
            item.candidate_plan, item.candidate_status = _solve(item.candidate, planner_mode, timeout)

    with ThreadPoolExecutor(max(1, workers)) as pool:
        list(pool.map(work, items))
    j = _Judgement(items)
    readable = [it for it in items if it.reference is not None]
    return {
        "soundness": j.sound / j.cand_solved if j.cand_solved else None,
        "completeness": j.complete / j.ref_solved if j.ref_solved else None,
        "problems": len(items),
        "candidate_parsed": cand_error is None,
        "candidate_error": cand_error,
        "candidate_readable": sum(1 for it in readable if it.candidate is not None),
        "candidate_solved": j.cand_solved,
        "reference_solved": j.ref_solved,
        "candidate_plans_sound": j.sound,
        "reference_plans_accepted": j.complete,
        "both_solved": sum(1 for it in readable if it.candidate_plan is not None and it.reference_plan is not None),
        # Why planners found no plan, by status (timeout, unsolvable, not_found, ...).
        "candidate_unsolved": _tally(
            it.candidate_status for it in readable if it.candidate and it.candidate_plan is None
        ),
        "reference_unsolved": _tally(it.reference_status for it in readable if it.reference_plan is None),
        "failure_counts": j.counts,
        "failures": j.failures[:max_failures],
        "planner_mode": planner_mode,
        "reference_mode": "given" if reference_plans is not None else (reference_mode or planner_mode),
        "timeout": timeout,
        "seconds": round(time.monotonic() - t0, 3),
    }


__all__ = ["candidate_task", "domain_quality"]
