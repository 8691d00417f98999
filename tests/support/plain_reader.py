"""The plain-problem reader (pipeline/pddl/plain_problem.py) beside unified-planning's reader, for the tests and
benchmarks/plain_reader_agreement.py."""

from __future__ import annotations

from pathlib import Path

from pipeline.benchmark_folder import folder_tasks
from pipeline.errors import InputFileError, PipelineError
from pipeline.pddl import parse_task, plain_problem
from pipeline.pddl.parse import _reader, reader_text


def pairs(roots: list[Path]) -> list[tuple[Path, Path]]:
    """(domain, problem) files of every root folder that folder_tasks reads (in its order), others left out."""
    found = []
    for root in roots:
        try:
            tasks = folder_tasks(root)
        except InputFileError:  # a folder of lone domains, or of files that are neither
            continue
        found += [(root / t.domain_file, root / t.problem_file) for t in tasks]
    return found


def outcome(domain: str, problem: str, files: tuple[str, str], library: bool):
    """parse_task's task, or its error as text; ``library``: with the plain reader off (unified-planning reads)."""
    real = plain_problem.read
    if library:
        plain_problem.read = lambda *args: None
    try:
        return parse_task(domain, problem, *files)
    except PipelineError as exc:
        return f"{type(exc).__name__}: {exc}"
    finally:
        plain_problem.read = real


def plain(domain: str, problem: str) -> bool:
    """Whether the plain reader reads this problem itself (rather than leaving it to unified-planning's)."""
    return plain_problem.read(_reader(), reader_text(domain, "d").text, reader_text(problem, "p").text) is not None


def assert_same(domain: str, problem: str, files=("domain.pddl", "problem.pddl"), ground: bool = True) -> None:
    """Both readers give equal Problems and grounded tasks (facts, init, goal, schemas, objects, function
    values; with ``ground``, the ground actions too), or the same error."""
    ours, library = outcome(domain, problem, files, False), outcome(domain, problem, files, True)
    if isinstance(library, str) or isinstance(ours, str):
        assert ours == library
        return
    assert ours.problem == library.problem
    assert ours.problem.kind == library.problem.kind
    assert [o.name for o in ours.problem.all_objects] == [o.name for o in library.problem.all_objects]
    assert ours.strips == library.strips
    if ground:
        assert [a.text for a in ours.strips.ground_actions()] == [a.text for a in library.strips.ground_actions()]
