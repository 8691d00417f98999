"""Progress bars with rate and ETA (rich), quiet when output is not a terminal."""

from __future__ import annotations

import sys
from collections.abc import Iterator
from contextlib import contextmanager

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

console = Console(stderr=True)


def make_progress() -> Progress:
    return Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("[cyan]{task.fields[rate]}"),
        TimeElapsedColumn(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
        console=console,
        disable=not sys.stderr.isatty(),
    )


class Bar:
    def __init__(self, progress: Progress, task_id):
        self._progress, self._task = progress, task_id

    def advance(self, n: int = 1) -> None:
        self._progress.advance(self._task, n)
        t = self._progress.tasks[self._task]
        if t.speed:
            self._progress.update(self._task, rate=f"{t.speed:.1f}/s")


@contextmanager
def progress_bar(total: int | None, description: str) -> Iterator[Bar]:
    with make_progress() as progress:
        yield Bar(progress, progress.add_task(description, total=total, rate=""))


class NullBar:
    """A bar that shows nothing (a map inside a stage that keeps its own bar)."""

    def advance(self, n: int = 1) -> None:
        pass
