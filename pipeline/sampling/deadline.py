"""A wall-clock limit on one call in this process: a generator that never returns must not hang the stage.

A planner runs in a subprocess with its own limits; a family's generator is Python called in the process that
draws (a pool worker, or the stage's own process with ``workers=1``), so its limit is ``SIGALRM``: the handler
raises :class:`Overtime` inside the generator. Overtime is a BaseException, so a generator's own
``except Exception`` cannot swallow it. Code that never returns to the interpreter (a C call that ignores
signals) is out of its reach. Off the main thread (where Python does not run signal handlers) there is no limit.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager


class Overtime(BaseException):
    """The call ran past its limit."""


def _raise(signum, frame):
    raise Overtime


@contextmanager
def deadline(seconds: float | None) -> Iterator[None]:
    """Raise Overtime in the body once ``seconds`` have passed (None: no limit)."""
    if not seconds or threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGALRM, _raise)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
