"""PDDL evaluation: one turn (the paper's prompt, the model's plan), scored by the validator; the planner's answer."""

from __future__ import annotations

from pathlib import Path

from pipeline.errors import AtomError, ConfigError, InputFileError
from pipeline.evaluation.scoring import PROGRESS_READINGS, score
from pipeline.kinds import Episode, Score
from pipeline.kinds.pddl.cot import prompt
from pipeline.pddl.plan_text import EXTRACTORS, format_plan
from pipeline.problems import problem_task
from pipeline.records import Problem


class PddlEpisode(Episode):
    """``extract``: the <FINAL> reader, "lenient" or "strict" (eval.extract; see plan_text.extract_final);
    ``fmt``: the prompt's format, "paper" or "compact" (cot.format: the format the model was trained on);
    ``progress``: eq. 10's reading, "target" or "paper" (eval.progress; see pipeline.evaluation.scoring)."""

    def __init__(
        self, problem: Problem, files: Path, extract: str = "lenient", fmt: str = "paper", progress: str = "target"
    ):
        if extract not in EXTRACTORS:
            raise ConfigError([f"eval.extract: expected one of {', '.join(EXTRACTORS)}, got {extract!r}"])
        if progress not in PROGRESS_READINGS:
            raise ConfigError([f"eval.progress: expected one of {', '.join(PROGRESS_READINGS)}, got {progress!r}"])
        self.problem, self.files, self.extract, self.fmt = problem, files, extract, fmt
        self.progress = progress
        self.answer: str | None = None
        self._chat: list[dict[str, str]] | None = None

    def messages(self) -> list[dict[str, str]] | None:
        if self.answer is not None:
            return None
        if self._chat is None:
            self._chat = prompt(self.problem, self.files, self.fmt)
        return self._chat

    def feed(self, text: str) -> None:
        self.answer = text

    def score(self) -> Score:
        # Scored against the problem's target state (eqs. 9-10); [] (unknown) falls back to the goal.
        task = problem_task(self.problem, self.files).strips
        p = self.problem
        try:
            return Score(**score(task, self.answer or "", p.target, self.extract, self.progress, p.reference_plan))
        except AtomError as exc:  # problems.jsonl edited by hand, or written for another domain
            raise InputFileError(f"sample_problems' problems.jsonl: problem {p.id}: {exc}") from None
        except ValueError as exc:  # eval.progress=paper replays the reference plan: a record edited by hand
            raise InputFileError(f"problems.jsonl: problem {p.id}: reference_plan: {exc}") from None


def planner_answer(problem: Problem, files: Path, settings: dict) -> tuple[str, str, str | None]:
    """The symbolic planner's plan as an answer: (output, finish_reason = planner status, reason when none)."""
    from pipeline.planners import solve

    task = problem_task(problem, files)
    r = solve(task, str(settings["planner_mode"]), float(settings["planner_timeout"]), int(settings["memory_mb"]))
    if not r.status.found:
        return "", r.status.value, f"planner: {r.status.value} {r.message}".strip()
    return f"<FINAL>\n{format_plan(r.plan or [])}</FINAL>", r.status.value, None
