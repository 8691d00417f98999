"""One draw of the sampler: generate a problem, fingerprint it, label its optimal length.

``run_draw`` is a pure function of its ``DrawSpec`` (it seeds its own random
generator), so draws can run in worker processes in any order and a resumed
run reproduces them exactly. Domains and example problems are parsed once per
process and cached.
"""

from __future__ import annotations

import random
import time
from dataclasses import asdict, dataclass
from functools import lru_cache

from pipeline.errors import PipelineError
from pipeline.families import Family, load_family
from pipeline.generators import Draft
from pipeline.pddl import PlanningTask, domain_task, load_task
from pipeline.pddl.ground import StripsTask, format_atom
from pipeline.pddl.parse import domain_name_of
from pipeline.pddl.write import problem_text
from pipeline.planners import SolveStatus, solve
from pipeline.sampling.canonical import exact_key, renaming_key


@dataclass(frozen=True)
class DrawSpec:
    family: str  # name or path, as given in families=[...]
    domain_file: str
    seed: int
    index: int
    size: int
    task_type: str
    optimal_mode: str
    optimal_timeout: float
    fallback_mode: str
    fallback_timeout: float
    memory_mb: int
    max_walk: int = 400
    pre_walk: int = 30

    def key_parts(self) -> dict:
        return asdict(self)


@lru_cache(maxsize=None)
def _family(name: str) -> Family:
    return load_family(name)


@lru_cache(maxsize=None)
def cached_domain(domain_file: str) -> tuple[str, StripsTask]:
    """A domain file's text and grounded domain, read once per process."""
    with open(domain_file, encoding="utf-8") as f:
        text = f.read()
    return text, domain_task(text, domain_file)


@lru_cache(maxsize=None)
def _examples(name: str, domain_file: str) -> tuple[StripsTask, ...]:
    fam = _family(name)
    return tuple(load_task(domain_file, p).strips for p in fam.example_problems)


def generic_draft(
    rng: random.Random, size: int, family_ref: str, domain_file: str, max_walk: int, pre_walk: int = 30
) -> Draft:
    """For folders without a generator: walk randomly from an example's initial state.

    ``size`` is how many atoms of the goal's predicates the walk must make true
    that were false at the start (it stops there, or after ``max_walk`` steps);
    those atoms are the goal. So the goal speaks the example goal's language
    (its predicates), and larger sizes give longer plans.
    """
    family = _family(family_ref)
    base = rng.choice(_examples(family_ref, domain_file))
    goal_preds = {p for p, _ in base.goal_pos} | {p for p, _ in base.goal_neg}
    # A first walk picks the initial state among the states reachable from the example's, so that one
    # example yields many different problems (every reachable state is a valid initial state).
    start = base.random_walk(base.init, rng.randint(0, int(pre_walk)), rng)[1][-1]
    state, steps, achieved = start, 0, []
    while steps < max_walk:
        choices = base.applicable(state)
        if not choices:
            break
        state = rng.choice(choices).apply(state)
        steps += 1
        new = [a for a in base.state_atoms(state & ~start) if a[0] in goal_preds]
        if len(new) >= size:
            achieved = new
            break
        achieved = new
    goal = sorted(achieved)
    objects = {o: t for o, t in base.objects.items() if o not in base.constants}
    typed = any(t != "object" for t in base.objects.values())
    name = f"{family.name}-walk-{size}"
    init = base.state_atoms(start)
    text = problem_text(name, _domain_name(domain_file), objects, init, goal, typed=typed)
    return Draft(text, "walk", size, {"walk_length": steps}, objects, init, goal)


@lru_cache(maxsize=None)
def _domain_name(domain_file: str) -> str:
    return domain_name_of(cached_domain(domain_file)[0])


def make_draft(spec: DrawSpec) -> Draft:
    family = _family(spec.family)
    rng = random.Random(f"{spec.seed}/{family.name}/{spec.index}")
    gen = family.generator_fn()
    if gen is None:
        return generic_draft(rng, spec.size, spec.family, spec.domain_file, spec.max_walk, spec.pre_walk)
    return gen(rng, spec.size, spec.task_type, family)


def _task(draft: Draft, domain_file: str) -> PlanningTask:
    domain_text, dom = cached_domain(domain_file)
    if draft.objects is not None and draft.init is not None and draft.goal_pos is not None:
        strips = dom.instance(draft.objects, draft.init, draft.goal_pos, draft.goal_neg)
        return PlanningTask(domain_text, draft.problem, domain_file, "<generated>", None, strips)
    from pipeline.pddl import parse_task

    return parse_task(domain_text, draft.problem, domain_file, "<generated>")


def run_draw(spec: DrawSpec) -> dict:
    """Generate and label one problem. Never raises for a bad draw: the result says why."""
    t0 = time.monotonic()
    out: dict = {"index": spec.index, "size": spec.size, "task_type": spec.task_type}
    try:
        draft = make_draft(spec)
        task = _task(draft, spec.domain_file)
    except (PipelineError, ValueError) as exc:
        return {**out, "status": "bad_draft", "reason": f"generator produced an unusable problem: {exc}"}
    s = task.strips
    out.update(
        problem=draft.problem,
        task_type=draft.task_type,
        meta=draft.meta,
        objects={o: t for o, t in sorted(s.objects.items()) if o not in s.constants},
        init=[format_atom(a) for a in sorted(s.init_atoms)],
        goal=[format_atom(a) for a in s.goal_pos] + [f"(not {format_atom(a)})" for a in s.goal_neg],
        exact_key=exact_key(s),
        renaming_key=renaming_key(s),
    )
    if s.is_goal(s.init):
        return {**out, "status": "trivial", "reason": "goal already holds in the initial state"}
    if not s.goal_pos and not s.goal_neg:
        return {**out, "status": "trivial", "reason": "empty goal"}
    result = solve(task, spec.optimal_mode, timeout=spec.optimal_timeout, memory_mb=spec.memory_mb)
    optimal = result.status is SolveStatus.SOLVED and result.optimal
    labeler = result.planner
    if not result.status.found and result.status is not SolveStatus.UNSOLVABLE:
        # Out of budget: keep the best plan a satisficing planner finds, marked not optimal.
        fallback = solve(task, spec.fallback_mode, timeout=spec.fallback_timeout, memory_mb=spec.memory_mb)
        if fallback.status.found:
            result, labeler = fallback, f"{fallback.planner} (optimal search out of budget: {result.status.value})"
    out["seconds"] = round(time.monotonic() - t0, 4)
    if not result.status.found:
        return {**out, "status": result.status.value, "reason": f"no plan: {result.status.value} ({result.message})"}
    return {
        **out,
        "status": "labelled",
        "optimal_length": len(result.plan),
        "optimal": optimal,
        "labeler": labeler,
        "plan": result.plan,
    }
