"""A task kind from outside the package (loaded with plugins=[support.toy_kind]): a counter on a number line.

A problem is a start and a goal; the actions are ``(inc)`` and ``(dec)``, and
``(stop)`` ends an episode. Evaluation is closed loop: every turn the model
sees where the counter is and answers one action, until it stops or runs out
of turns (twice the distance plus ``counter.extra_turns``: the kind's own
config group, given as ``+counter.extra_turns=2``). The report gets a
"Counter episodes" section of the kind's own. It is what
docs/adding-a-task-kind.md walks through.
"""

from __future__ import annotations

import random
import re
from dataclasses import dataclass, field

from pipeline.kinds import Answer, Episode, ReportPart, RowAnswer, Sampled, Score, TaskKind, register_kind
from pipeline.records import Problem, Reason, Rejection, Solution
from pipeline.report.document import Heading, Row, Table, Text, fmt
from pipeline.report.episodes import model_order
from pipeline.sampling.bins import bin_labels, bin_of
from pipeline.schema.fields import rule
from pipeline.work import Item, Outcome

ACTIONS = {"(inc)": 1, "(dec)": -1}


@dataclass
class Counter:
    """The kind's own config group, checked like the built-in ones (no defaults: they come from the config)."""

    extra_turns: int = field(metadata=rule(min=0))  # turns an episode allows beyond twice the distance


def draw(payload: tuple[str, int, int, list[float]]) -> Outcome:
    """One problem of the family (pure: the runner fans it out and caches it)."""
    family, seed, index, edges = payload
    rng = random.Random(f"{seed}/{family}/{index}")
    start, goal = rng.randint(0, 9), rng.randint(0, 9)
    plan = ["(inc)" if goal > start else "(dec)"] * abs(goal - start)
    b = bin_of(len(plan), edges)
    if b is None:
        return Outcome.reject(Rejection(Reason.OUTSIDE_BINS, f"length {len(plan)}", family=family))
    return Outcome.keep(
        Problem(
            id=f"{family}-{start}-{goal}",
            family=family,
            family_split="seen",
            split="eval" if index % 4 == 0 else "train",
            task_kind="counter",
            task_type="count",
            size=abs(goal - start),
            reference_length=len(plan),
            optimal_length=len(plan),
            optimal=True,
            length_bin=bin_labels(edges)[b],
            labeler="counter",
            reference_plan=plan,
            key="",
            data={"start": start, "goal": goal},
        )
    )


def _question(at: int, goal: int) -> list[dict[str, str]]:
    return [
        {"role": "system", "content": "You move a counter on a number line, one step a turn."},
        {
            "role": "user",
            "content": f"The counter is at {at}. The goal is {goal}. Answer with one action: (inc), (dec) or (stop).",
        },
    ]


class CounterEpisode(Episode):
    def __init__(self, problem: Problem, extra_turns: int):
        self.at, self.goal, self.start = problem.data["start"], problem.data["goal"], problem.data["start"]
        self.actions: list[str] = []
        self.stopped = False
        self.turns = 2 * abs(self.goal - self.start) + extra_turns
        self.invalid: int | None = None

    def messages(self):
        if self.stopped or len(self.actions) >= self.turns:
            return None
        return _question(self.at, self.goal)

    def feed(self, text: str) -> None:
        action = text.strip()
        if action == "(stop)":
            self.stopped = True
            return
        self.actions.append(action)
        if action in ACTIONS:
            self.at += ACTIONS[action]
        elif self.invalid is None:
            self.invalid = len(self.actions) - 1

    def score(self) -> Score:
        there = self.at == self.goal
        span = max(1, abs(self.goal - self.start))
        progress = max(0.0, 1 - abs(self.goal - self.at) / span)
        # The counter's goal is its whole state: target and goal scores are one.
        return Score(
            plan=self.actions,
            valid=self.invalid is None,
            goal_reached=there,
            success=there and self.stopped and self.invalid is None,
            goal_fraction=float(there),
            progress_score=progress,
            goal_progress_score=progress,
            scored_against="goal",
            first_invalid_step=self.invalid,
            reason=None if there and self.stopped else "did not stop at the goal",
            metrics={"counter_turns": len(self.actions), "stopped": self.stopped},  # what the report section reads
        )


def section(answers, view) -> ReportPart:
    """The report's "Counter episodes": per row, its episodes, how many stopped at the goal, the turns taken."""
    mine = [a for a in answers if "counter_turns" in a.metrics]
    if not mine:
        return ReportPart()
    rows, numbers = [], {}
    for model in model_order(mine, view.models):
        got = [a for a in mine if a.model == model]
        numbers[model] = {
            "episodes": len(got),
            "success_rate": sum(a.success for a in got) / len(got),
            "mean_turns": sum(a.metrics["counter_turns"] for a in got) / len(got),
        }
        row = numbers[model]
        rows.append(Row([model, str(len(got)), fmt(row["success_rate"], view.digits), fmt(row["mean_turns"], 1)]))
    blocks = (
        Heading("Counter episodes"),
        Text("One episode is one row moving the counter until it stops; success: it stopped at the goal."),
        Table(["model", "episodes", "stopped at the goal", "mean turns"], rows),
    )
    return ReportPart(blocks, {"models": numbers})


@register_kind
class CounterKind(TaskKind):
    name = "counter"
    config_group = "counter"  # hashed by the stages that ask the kind, handed to it as settings["counter"]
    config_schema = Counter

    def sample(self, ctx, family):
        s = ctx.cfg.sample
        edges = [float(e) for e in s.bins]
        items = [
            Item(ctx.key("counter", family.name, int(s.seed), i), (family.name, int(s.seed), i, edges))
            for i in range(int(s.n))
        ]
        problems, seen = [], set()
        for item, outcome in zip(items, ctx.map(draw, items, progress=f"sample {family.name}"), strict=False):
            for p in (r.replace(key=item.key) for r in outcome.records):
                if p.id in seen:
                    ctx.reject(Rejection(Reason.DUPLICATE, "same start and goal", family=p.family, problem_id=p.id))
                    continue
                seen.add(p.id)
                problems.append(p)
        return Sampled(problems, {"problems": len(problems)})

    def solve(self, problem, files, settings):
        at, states = problem.data["start"], [[f"(at {problem.data['start']})"]]
        for a in problem.reference_plan:
            at += ACTIONS[a]
            states.append([f"(at {at})"])
        return Outcome.keep(
            Solution(
                problem.id,
                problem.family,
                problem.split,
                problem.length_bin,
                problem.reference_length,
                "optimal",
                problem.reference_plan,
                len(problem.reference_plan),
                states,
                "counter",
                0.0,
            )
        )

    def prompt(self, problem, files):
        return _question(problem.data["start"], problem.data["goal"])

    def cot_answer(self, problem, files, solution, style, settings, rng):
        first = solution.plan[0] if solution.plan else "(stop)"
        return Answer(f"The goal is {problem.data['goal'] - problem.data['start']:+d} away, so: {first}")

    def episode(self, problem, files, settings):
        return CounterEpisode(problem, settings["counter"].extra_turns)  # the group typed, as its schema says

    def oracle_answer(self, problem, files, settings, messages):
        at, goal = (int(x) for x in re.findall(r"-?\d+", messages[-1]["content"])[:2])
        return RowAnswer("(inc)" if goal > at else "(dec)" if goal < at else "(stop)", "stop")

    def report_keep(self, line):
        return "counter_turns" in (line.get("metrics") or {})

    def report_section(self, answers, view, out_dir):
        return section(answers, view)
