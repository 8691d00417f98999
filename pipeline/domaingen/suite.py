"""The validation suite a generated domain must pass.

1. it parses, inside the supported fragment;
2. every example problem (and a few sampled ones) parses against it and is
   solvable within the time limit;
3. every demonstration replays step by step: each action applicable in the
   recorded state, and the next recorded state is what the action produces;
4. optionally (for pruning) the plans it yields stay valid in a trusted
   domain, so that a simplification cannot make the domain accept more.

The first failure comes back as a ``SuiteFailure`` carrying what a repair
prompt needs: the error text and the problem (or demonstration) it concerns.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from pipeline.errors import PipelineError
from pipeline.pddl import parse_domain, parse_task, validate_actions
from pipeline.pddl.ground import parse_atom
from pipeline.pddl.parse import domain_name_of
from pipeline.pddl.plan_text import parse_plan
from pipeline.pddl.validate import check_step
from pipeline.planners import Session


@dataclass
class SuiteFailure:
    check: str  # parse | problem | demo | soundness
    error: str
    problem: str = ""  # the PDDL problem (or demonstration) the error concerns


@dataclass
class Suite:
    problems: list[tuple[str, str]]  # (name, PDDL text)
    demos: list[dict] = field(default_factory=list)  # {"objects", "states", "actions"}
    timeout: float = 10.0
    planner: str = "ff"
    trusted_domain: str | None = None  # when set: the domain may not allow more than this one
    walks: int = 10  # random walks per problem for the comparison with the trusted domain
    walk_length: int = 25

    def run(self, domain: str) -> SuiteFailure | None:
        try:
            parse_domain(domain, "domain.pddl")
        except PipelineError as exc:
            return SuiteFailure("parse", str(exc))
        if self.trusted_domain is not None:
            failure = self._no_more_permissive(domain)
            if failure:
                return failure
        for name, text in self.problems:
            failure = self._problem(domain, name, text)
            if failure:
                return failure
        for i, demo in enumerate(self.demos):
            failure = self._demo(domain, i, demo)
            if failure:
                return failure
        return None

    def _problem(self, domain: str, name: str, text: str) -> SuiteFailure | None:
        try:
            task = parse_task(domain, text, "domain.pddl", name)
        except PipelineError as exc:
            return SuiteFailure("problem", f"the problem does not fit the domain: {exc}", text)
        with Session(task) as session:
            result = session.solve(self.planner, self.timeout)
        if not result.status.found:
            return SuiteFailure("problem", f"no plan found for {name}: {result.status.value} ({result.message})", text)
        if self.trusted_domain is not None:
            trusted = parse_task(self.trusted_domain, text).strips
            verdict = validate_actions(trusted, result.plan)
            if not verdict.success:
                return SuiteFailure(
                    "soundness", f"plan for {name} is invalid in the trusted domain: {verdict.reason}", text
                )
        return None

    def _no_more_permissive(self, domain: str) -> SuiteFailure | None:
        """On states reached by random walks in the trusted domain, the candidate allows no action the
        trusted one forbids, and its actions have the same effects (on the predicates it keeps).

        Cheap (no planner) and strong: dropping a needed precondition or effect shows within a few steps.
        """
        import random

        rng = random.Random(0)
        for name, text in self.problems:
            try:
                ref = parse_task(self.trusted_domain, text).strips
                cand = parse_task(domain, text).strips
            except PipelineError:
                continue  # the problem checks below report it
            keep = set(cand.predicates)
            for _ in range(self.walks):
                state = ref.init
                for _ in range(self.walk_length):
                    allowed = {a.text: a for a in ref.applicable(state)}
                    cstate = cand.mask(a for a in ref.state_atoms(state) if a[0] in keep)
                    for act in cand.applicable(cstate):
                        if act.text not in allowed:
                            return SuiteFailure(
                                "soundness",
                                f"{act.text} is applicable in a state of {name} where the validated domain forbids it",
                                text,
                            )
                        want = sorted(a for a in ref.state_atoms(allowed[act.text].apply(state)) if a[0] in keep)
                        if cand.state_atoms(act.apply(cstate)) != want:
                            return SuiteFailure(
                                "soundness",
                                f"{act.text} has other effects than in the validated domain (in {name})",
                                text,
                            )
                    if not allowed:
                        break
                    state = allowed[rng.choice(sorted(allowed))].apply(state)
        return None

    def _demo(self, domain: str, index: int, demo: dict) -> SuiteFailure | None:
        from pipeline.pddl.write import problem_text

        init = [parse_atom(a) for a in demo["states"][0]]
        final = [parse_atom(a) for a in demo["states"][-1]]
        name = f"demo-{index}"
        text = problem_text(name, domain_name_of(domain), demo["objects"], init, final, typed=_typed(demo))
        try:
            strips = parse_task(domain, text, "domain.pddl", name).strips
        except PipelineError as exc:
            return SuiteFailure("demo", f"demonstration {index} does not fit the domain: {exc}", _show(demo))
        state = strips.mask(init)
        for step_index, (action, after) in enumerate(zip(demo["actions"], demo["states"][1:], strict=False)):
            step = parse_plan(action, strict=True)[0]
            problem = check_step(strips, step)
            if problem is None:
                ground = strips.instantiate(step.name, step.args)
                if not ground.applicable(state):
                    problem = "unmet precondition(s) " + " ".join(strips.unmet_preconditions(ground, state))
            if problem is not None:
                return SuiteFailure(
                    "demo", f"demonstration {index}, step {step_index} {action}: {problem}", _show(demo)
                )
            state = ground.apply(state)
            got, want = set(strips.state_strings(state)), set(after)
            if got != want:
                missing, extra = sorted(want - got), sorted(got - want)
                return SuiteFailure(
                    "demo",
                    f"demonstration {index}, step {step_index} {action}: the domain's next state differs from the "
                    f"recorded one; missing {' '.join(missing) or '-'}; unexpected {' '.join(extra) or '-'}",
                    _show(demo),
                )
        return None


def _typed(demo: dict) -> bool:
    return any(t != "object" for t in demo["objects"].values())


def _show(demo: dict) -> str:
    lines = [f"initial state: {' '.join(demo['states'][0])}"]
    for action, after in zip(demo["actions"], demo["states"][1:], strict=False):
        lines.append(f"{action} -> {' '.join(after)}")
    return "\n".join(lines)
