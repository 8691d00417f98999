"""One draw of the sampler: generate a problem, fingerprint it, label its optimal length.

``run_draw`` is a pure function of its ``DrawSpec`` (it seeds its own random
generator), so draws can run in worker processes in any order and a resumed
run reproduces them exactly. Domains and example problems are parsed once per
process and cached.

``make_draft`` is the generating half alone (gen_domains and learn sample
problems with it): a ``DraftSpec`` says which problem, a ``DrawSpec`` adds how
it is labelled.
"""

from __future__ import annotations

import json
import random
from dataclasses import asdict, dataclass, replace
from functools import cache

from pipeline import signals
from pipeline.errors import ForeignExit, GeneratorContractError, PipelineError
from pipeline.families import Family, load_family
from pipeline.generators import Draft
from pipeline.pddl import PlanningTask, load_task, parse_task, simulate
from pipeline.pddl.ground import StripsTask, format_atom
from pipeline.pddl.parse import domain_name_of
from pipeline.pddl.validate import target_atoms, target_conflicts
from pipeline.pddl.write import problem_text
from pipeline.planners import SolveStatus, solve
from pipeline.problems import cached_domain
from pipeline.records.draw import Draw
from pipeline.records.rejection import Reason
from pipeline.sampling.canonical import exact_key, renaming_key
from pipeline.sampling.deadline import Overtime, deadline
from pipeline.work import Outcome

# Part of every draw's cache key: bump it when what a draw records changes, so that cached draws made by older
# code are drawn again rather than reused with a field missing. 2: draws carry the generator's target state
# (a draw cached before it would load with target [] and be scored against its partial goal, silently).
# 3: a generator's certified plan (length = its proved lower bound) labels the draw, as optimal.
DRAW_FORMAT = 3


@dataclass(frozen=True)
class DraftSpec:
    """Which problem to generate: everything its text depends on."""

    family: str  # name or path, as given in families=[...]
    domain_file: str
    seed: int
    index: int
    size: int
    task_type: str
    max_walk: int  # the generic sampler's walk (sample.generic); generators ignore both
    pre_walk: int
    # sample.families.<name>.generator_args, as canonical JSON, where the run replaces the folder's (None: the
    # folder's family.yaml says; the benchmark always draws by the folder's)
    generator_args: str | None = None

    def args(self) -> dict:
        """The generator's settings this draft is drawn with: the run's override, else family.yaml's."""
        if self.generator_args is not None:
            return json.loads(self.generator_args)
        return _family(self.family).generator_args

    def family_drawn(self) -> Family:
        """The family as the generator sees it: with the run's generator_args where it gives its own."""
        family = _family(self.family)
        return family if self.generator_args is None else replace(family, generator_args=self.args())


@dataclass(frozen=True)
class DrawSpec:
    """A draft and how to label it: the labeller within its budget, else the fallback's best plan."""

    draft: DraftSpec
    labeler: str
    optimal_timeout: float
    fallback_mode: str
    fallback_timeout: float
    memory_mb: int
    # Seconds the generator may take for the draft (sample.generator_timeout; None: no limit). Not in the key: a
    # draft past it is a transient outcome, never cached, so the limit never changes a cached draw.
    generator_timeout: float | None = None

    def key_parts(self) -> dict:
        parts = {**asdict(self), "format": DRAW_FORMAT}
        del parts["generator_timeout"]
        del parts["draft"]["generator_args"]
        # generator_args change what the generator draws: keyed, but only where given, so that the draws of
        # every family without them keep the keys they had.
        args = self.draft.args()
        if args:
            parts["generator_args"] = args
        return parts


@cache
def _family(name: str) -> Family:
    return load_family(name)


@cache
def _examples(name: str, domain_file: str) -> tuple[StripsTask, ...]:
    fam = _family(name)
    return tuple(load_task(domain_file, p).strips for p in fam.example_problems)


def generic_draft(rng: random.Random, spec: DraftSpec) -> Draft:
    """For folders without a generator: walk randomly from an example's initial state.

    ``size`` is how many atoms of the goal's predicates the walk must make true
    that were false at the start (it stops there, or after ``max_walk`` steps);
    those atoms are the goal. So the goal speaks the example goal's language
    (its predicates), and larger sizes give longer plans.
    """
    family = _family(spec.family)
    base = rng.choice(_examples(spec.family, spec.domain_file))
    goal_preds = {p for p, _ in base.goal_pos} | {p for p, _ in base.goal_neg}
    # A first walk picks the initial state among the states reachable from the example's, so that one
    # example yields many different problems (every reachable state is a valid initial state).
    start = base.random_walk(base.init, rng.randint(0, spec.pre_walk), rng)[1][-1]
    state, steps, achieved = start, 0, []
    while steps < spec.max_walk:
        choices = base.applicable(state)
        if not choices:
            break
        state = rng.choice(choices).apply(state)
        steps += 1
        achieved = [a for a in base.state_atoms(state & ~start) if a[0] in goal_preds]
        if len(achieved) >= spec.size:
            break
    goal = sorted(achieved)
    objects = {o: t for o, t in base.objects.items() if o not in base.constants}
    typed = any(t != "object" for t in base.objects.values())
    name = f"{family.name}-walk-{spec.size}"
    init = base.state_atoms(start)
    text = problem_text(name, _domain_name(spec.domain_file), objects, init, goal, typed=typed)
    return Draft(text, "walk", spec.size, {"walk_length": steps}, objects, init, goal)


@cache
def _domain_name(domain_file: str) -> str:
    return domain_name_of(cached_domain(domain_file)[0])


def make_draft(spec: DraftSpec) -> Draft:
    """The problem a spec names: the family's generator's, or a random walk's."""
    family = spec.family_drawn()
    rng = random.Random(f"{spec.seed}/{family.seed_name}/{spec.index}")
    gen = family.generator_fn()
    if gen is None:
        return generic_draft(rng, spec)
    try:
        draft = gen(rng, spec.size, spec.task_type, family)
    except (SystemExit, KeyboardInterrupt) as exc:
        if signals.from_signal(exc):
            raise
        raise ForeignExit(
            f"family '{family.name}': its generator {family.generator} {signals.exit_words(exc)} while drawing "
            f"problem {spec.index} (size {spec.size}); a generator returns a Draft or raises an error"
        ) from None
    if not isinstance(draft, Draft):  # the family's code, not this draw, is wrong: every draw would fail alike
        raise GeneratorContractError(
            f"{family.path / 'family.yaml'}: generator: {family.generator} returned a {type(draft).__name__}, "
            "expected a pipeline.generators.Draft"
        )
    return draft


def _task(draft: Draft, domain_file: str) -> PlanningTask:
    domain_text, dom = cached_domain(domain_file)
    if draft.objects is not None and draft.init is not None and draft.goal_pos is not None:
        strips = dom.instance(draft.objects, draft.init, draft.goal_pos, draft.goal_neg)
        return PlanningTask(domain_text, draft.problem, domain_file, "<generated>", None, strips)
    return parse_task(domain_text, draft.problem, domain_file, "<generated>")


def run_draw(spec: DrawSpec) -> Outcome:
    """Generate and label one problem: an outcome with one Draw. Never raises for a bad draw: the Draw says why.

    A draft the generator does not give within ``generator_timeout`` is a rejected draw (reason timeout) and a
    transient outcome: not cached, so a rerun draws it again.
    """
    try:
        return Outcome.keep(draw(spec))
    except Overtime:
        d = spec.draft
        why = f"the generator gave no problem within sample.generator_timeout={spec.generator_timeout:g}s"
        late = Draw(d.index, d.size, d.task_type, Reason.TIMEOUT, why)
        return Outcome(records=[late], transient="generator timeout")


def draw(spec: DrawSpec) -> Draw:
    d = spec.draft
    try:
        with deadline(spec.generator_timeout):
            draft = make_draft(d)
        task = _task(draft, d.domain_file)
    except (ForeignExit, GeneratorContractError):
        raise  # not a bad draw: the family's code tried to end the run, or broke its contract
    except (PipelineError, ValueError) as exc:
        return Draw(d.index, d.size, d.task_type, Reason.DRAW_FAILED, f"generator produced an unusable problem: {exc}")
    s = task.strips
    if draft.target is not None:
        _check_target(draft, s, d)
    out = Draw(
        d.index,
        d.size,
        draft.task_type,
        problem=draft.problem,
        meta=draft.meta,
        objects={o: t for o, t in sorted(s.objects.items()) if o not in s.constants},
        init=[format_atom(a) for a in sorted(s.init_atoms)],
        goal=[format_atom(a) for a in s.goal_pos] + [f"(not {format_atom(a)})" for a in s.goal_neg],
        target=[format_atom(a) for a in sorted(draft.target)] if draft.target is not None else [],
        exact_key=exact_key(s),
        renaming_key=renaming_key(s),
    )
    if s.is_goal(s.init):
        return out.replace(failure=Reason.DRAW_FAILED, detail="trivial: goal already holds in the initial state")
    if not s.goal_pos and not s.goal_neg:
        return out.replace(failure=Reason.DRAW_FAILED, detail="trivial: empty goal")
    certified = _certified(out, s, draft.meta or {})
    return certified if certified is not None else _label(out, task, spec)


def _certified(out: Draw, s: StripsTask, meta: dict) -> Draw | None:
    """The draw labelled with its generator's certified plan, when it has one that reaches the goal.

    A generator may prove a plan optimal without a search (its length equals a proved lower bound, as the
    household generators do): A* with LM-cut cannot prove optimality beyond about 10 items there, and the
    fallback planner's plans were 4-30 steps too long. The plan is replayed here, never trusted blindly.
    """
    cert = meta.get("certified_plan")
    if not cert:
        return None
    try:
        reached = s.is_goal(simulate(s, list(cert))[-1])
    except ValueError:
        return None
    if not reached:
        return None
    kept_meta = {k: v for k, v in out.meta.items() if k != "certified_plan"}  # the plan is the Draw's own now
    return out.replace(
        reference_length=len(cert),
        optimal=True,
        plan=list(cert),
        meta=kept_meta,
        labeler="generator (plan length = proved lower bound)",
    )


def _check_target(draft: Draft, task: StripsTask, d: DraftSpec) -> None:
    """A generator's target must be atoms of the domain that satisfy the goal: else a generator bug, said loudly.

    Not a draw failure: a wrong target would score every answer, the planner's included, below 1.
    """
    try:
        conflicts = target_conflicts(task, target_atoms(task, draft.target))
    except ValueError as exc:
        raise PipelineError(f"family {d.family}: the generator's target state of draw {d.index}: {exc}") from None
    if conflicts:
        raise PipelineError(
            f"family {d.family}: the generator's target state of draw {d.index} contradicts its "
            f"goal on {' '.join(conflicts)}"
        )


def _label(out: Draw, task: PlanningTask, spec: DrawSpec) -> Draw:
    """The draw with the labeller's plan, or the fallback's when the labeller ran out of budget."""
    result = solve(task, spec.labeler, timeout=spec.optimal_timeout, memory_mb=spec.memory_mb)
    optimal = result.status is SolveStatus.SOLVED and result.optimal
    labeler = result.planner
    if not result.status.found and result.status is not SolveStatus.UNSOLVABLE:
        # Out of budget: keep the best plan a satisficing planner finds, marked not optimal.
        fallback = solve(task, spec.fallback_mode, timeout=spec.fallback_timeout, memory_mb=spec.memory_mb)
        if fallback.status.found:
            result, labeler = fallback, f"{fallback.planner} (optimal search out of budget: {result.status.value})"
    if not result.status.found:
        return out.replace(failure=result.status.reason, detail=f"no plan: {result.status.value} ({result.message})")
    return out.replace(reference_length=len(result.plan), optimal=optimal, labeler=labeler, plan=result.plan)
