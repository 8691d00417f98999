"""The EXAMPLE reasoning the B.3.2 prompt refers to ("You can follow the EXAMPLE reasoning provided") and never
supplies (``cot.example.source=template``).

The example is a verified template CoT (every statement confirmed by the
simulator, :mod:`pipeline.cot.template`) of a small problem of the same family:
a train-split problem with an optimal plan, the one closest to
``cot.example.steps`` steps (ties by id), never the problem being explained
(that one gets the next candidate). It is made through the task kind
(``cot_answer`` in the template style, ``cot_request`` for how the task is
stated), so any kind with a template style has examples.
"""

from __future__ import annotations

import random
from dataclasses import dataclass
from pathlib import Path

from pipeline.cot.llm_cot import example_block
from pipeline.io import content_hash
from pipeline.kinds import kind
from pipeline.records import Problem, Solution


@dataclass(frozen=True)
class Example:
    problem_id: str
    text: str


class Examples:
    """Per family, the example for a target problem (made once per family and excluded problem)."""

    def __init__(
        self,
        problems: dict[str, Problem],
        solutions: list[Solution],
        files: Path,
        steps: int,
        template: dict,
        descriptions: dict[str, str],
        seed: int,
    ):
        self.files, self.template, self.descriptions, self.seed = files, template, descriptions, seed
        self.candidates: dict[str, list[tuple[Problem, Solution]]] = {}
        for s in solutions:
            p = problems.get(s.problem_id)
            if p is None or p.split != "train" or p.family_split != "seen" or s.plan_kind != "optimal" or not s.plan:
                continue
            self.candidates.setdefault(p.family, []).append((p, s))
        for cands in self.candidates.values():
            cands.sort(key=lambda ps: (abs(len(ps[1].plan) - steps), ps[0].id))
        self.ids = {family: {p.id for p, _ in cands} for family, cands in self.candidates.items()}
        self._made: dict[tuple[str, str], Example | None] = {}

    def for_problem(self, problem: Problem) -> Example | None:
        """The example for ``problem``'s family other than ``problem`` itself (None when the family has none)."""
        cands = self.candidates.get(problem.family, [])
        # Only a target that is itself a candidate needs an example of its own; every other shares one.
        exclude = problem.id if problem.id in self.ids.get(problem.family, ()) else ""
        key = (problem.family, exclude)
        if key not in self._made:
            self._made[key] = self._make(cands, exclude)
        return self._made[key]

    def _make(self, cands: list[tuple[Problem, Solution]], exclude: str) -> Example | None:
        for p, s in cands:
            if p.id == exclude:
                continue
            k = kind(p.task_kind)
            rng = random.Random(content_hash(["cot_example", p.id, s.plan, self.seed]))
            got = k.cot_answer(p, self.files, s, "template", {"template": self.template}, rng)
            if got.rejection is not None or got.text is None:
                continue  # not verified: the next candidate
            request = k.cot_request(p, self.files, s, self.descriptions.get(p.family, ""))
            return Example(p.id, example_block(request, got.text))
        return None
