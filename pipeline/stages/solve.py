"""solve: for every sampled problem, its reference, FF-style and suboptimal plans, with state traces.

One item per problem, keyed by the problem's content and the solve and planner
settings; the work is the problem's task kind's ``solve`` (for PDDL,
:mod:`pipeline.kinds.pddl.solve`), fanned out over ``workers`` processes and
cached by the runner in ``cache.jsonl``, so an interrupted run resumes.
Output: ``solutions.jsonl`` (one Solution a plan, in problem order), written as the
outcomes come (``ctx.stream``): no more than one problem's plans are held at a time.
``rejected.jsonl`` has the planner calls that found nothing (with their status) and
every problem without any plan (``unsolved``).
"""

from __future__ import annotations

import logging
from collections import Counter
from pathlib import Path

from omegaconf import OmegaConf

from pipeline.errors import StageFailed
from pipeline.kinds import kind
from pipeline.kinds.groups import kind_configs, kind_settings, unused_groups
from pipeline.outputs import Output
from pipeline.records import Problem, Reason, Rejection, Solution
from pipeline.stages import Stage, register, with_kind_groups
from pipeline.stages.sample_problems import SampleProblems
from pipeline.work import Item, Outcome

log = logging.getLogger("pipeline.solve")


def solve_one(payload: tuple[Problem, str, dict]) -> Outcome:
    """The solutions of one problem, by its task kind (pure: runs in worker processes)."""
    problem, files, settings = payload
    return kind(problem.task_kind).solve(problem, Path(files), settings)


@register
class Solve(Stage):
    name = "solve"
    requires = ("sample_problems",)
    config_keys = with_kind_groups("solve", "planner")
    solutions = Output("solutions", "solutions.jsonl", Solution)
    work = solve_one

    def config_ignored(self, cfg) -> tuple[str, ...]:
        return (*self.config_ignore, *unused_groups(cfg))

    def items(self, ctx) -> list[Item]:
        files = str(ctx.path(SampleProblems.pddl))
        own = kind_settings(ctx.config)  # a kind's own settings, in the runs that have a family of that kind
        # The key: the settings as composed (plain); the work gets them typed.
        hashed = {
            "solve": OmegaConf.to_container(ctx.config.solve, resolve=True),
            "planner": OmegaConf.to_container(ctx.config.planner, resolve=True),
            **own,
        }
        settings = {"solve": ctx.cfg.solve, "planner": ctx.cfg.planner, **kind_configs(ctx.config, ctx.cfg)}
        # The key covers the whole record (its files' paths and its draw's key, which covers the domain's text).
        return [
            Item(ctx.key("solve", p.to_json(), hashed), (p, files, settings)) for p in ctx.read(SampleProblems.problems)
        ]

    def run(self, ctx) -> dict:
        # Each outcome is written as it comes (ctx.stream) and let go: the plans with their state traces are
        # most of solve's memory, which grew with n while they were held until the end (issue 33).
        items = self.items(ctx)
        per_family: dict[str, Counter] = {}
        plans: Counter = Counter()
        by_reason: Counter = Counter()
        unsolved: list[Rejection] = []  # after the planners' own rejections in rejected.jsonl, as before

        def solutions():
            for item, outcome in ctx.stream(type(self).work, items, progress=self.name):
                p = item.payload[0]
                c = per_family.setdefault(p.family, Counter())
                c["problems"] += 1
                by_reason.update(str(r.reason) for r in outcome.rejections)
                if not outcome.records:
                    c["unsolved"] += 1
                    why = "no planner found a valid plan"
                    unsolved.append(Rejection(Reason.UNSOLVED, why, key=item.key, family=p.family, problem_id=p.id))
                for sol in outcome.records:
                    c[sol.plan_kind] += 1
                    plans[sol.plan_kind] += 1
                    yield sol

        ctx.write("solutions", solutions())
        for rejection in unsolved:
            ctx.reject(rejection)
        if items and all(c["unsolved"] == c["problems"] for c in per_family.values()):
            raise StageFailed(f"no problem was solved ({len(items)} problems; planner failures: {dict(by_reason)})")
        for fam, c in per_family.items():
            if c["unsolved"]:
                log.warning("solve %s: %d of %d problems have no plan", fam, c["unsolved"], c["problems"])
        return {"families": {f: dict(c) for f, c in per_family.items()}, "plans": dict(plans)}
