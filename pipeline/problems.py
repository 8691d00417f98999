"""Problems as tasks: a problem record and its files become a grounded planning task, once per process."""

from __future__ import annotations

import os
from functools import cache
from pathlib import Path

from pipeline.errors import AtomError, InputFileError
from pipeline.pddl import PlanningTask, domain_task
from pipeline.pddl.ground import StripsTask, parse_literal
from pipeline.records import Problem


@cache
def cached_domain(domain_file: str) -> tuple[str, StripsTask]:
    """A domain file's text and grounded domain, read once per process."""
    with open(domain_file, encoding="utf-8-sig") as f:  # a byte-order mark (Notepad) is not part of the PDDL
        text = f.read()
    return text, domain_task(text, domain_file)


_TASKS: dict[tuple[str, str], PlanningTask] = {}


def inside(files: str | Path, relative: str, problem: Problem, key: str) -> str:
    """``files/relative``, refused when ``relative`` leaves ``files`` (``../../etc/hostname``, an absolute
    path): a record names files of its run, never others (symbolic links inside are the folder's own)."""
    base = os.path.normpath(str(files))
    path = os.path.normpath(os.path.join(base, str(relative)))
    if os.path.isabs(str(relative)) or not path.startswith(base + os.sep):
        raise InputFileError(
            f"problem record {problem.id!r}: {key} {relative!r} is outside {base}; a record's files are relative "
            "to its run's pddl folder and stay inside it"
        )
    return path


def record_instance(dom: StripsTask, problem: Problem) -> StripsTask:
    """The grounded task of a Problem record's objects, init and goal on a parsed domain (AtomError when they do
    not fit it)."""
    goal = [parse_literal(g) for g in problem.goal]
    return dom.instance(
        problem.objects,
        [parse_literal(a)[1] for a in problem.init],
        [a for pos, a in goal if pos],
        [a for pos, a in goal if not pos],
    )


def problem_task(problem: Problem, files: str | Path) -> PlanningTask:
    """The problem's task, built from its record's atoms (the PDDL file is for the planners).

    ``files`` is the folder the record's ``domain_file`` and ``problem_file`` are relative to
    (sample_problems' ``pddl`` output). Tasks are cached per process by problem id and folder.
    """
    cache_key = (str(files), problem.id)
    task = _TASKS.get(cache_key)
    if task is not None:
        return task
    domain_text, dom = cached_domain(inside(files, problem.domain_file, problem, "domain_file"))
    with open(inside(files, problem.problem_file, problem, "problem_file"), encoding="utf-8-sig") as f:
        problem_text = f.read()
    try:
        strips = record_instance(dom, problem)
    except AtomError as exc:  # problems.jsonl edited by hand, or written for another domain
        raise InputFileError(f"sample_problems' problems.jsonl: problem {problem.id}: {exc}") from None
    task = PlanningTask(domain_text, problem_text, problem.domain_file, problem.problem_file, None, strips)
    if len(_TASKS) > 4096:  # one evaluation set at a time is plenty
        _TASKS.clear()
    _TASKS[cache_key] = task
    return task
