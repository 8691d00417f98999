"""How ``python -m pipeline`` ends on a signal: SIGINT and SIGTERM both unwind the stage as an interrupt.

``install`` (the entry point's main process) sets handlers that note the signal and raise ``KeyboardInterrupt``,
or :class:`Terminated` (a ``KeyboardInterrupt``) for SIGTERM, so ``timeout``, Slurm or ``docker stop`` get the
same unwinding as Ctrl-C: the lock released, finished records kept, one line saying so. Noting the signal lets
code that calls a family's generator or a plugin tell a real interrupt from a ``KeyboardInterrupt`` that code
raised itself (:func:`from_signal`). A forked pool worker keeps today's behaviour: SIGINT raises there, SIGTERM
ends it; its parent reports.
"""

from __future__ import annotations

import os
import signal
import threading

_installed_pid: int | None = None  # the process whose handlers these are (a forked worker inherits them)
_received: int | None = None  # the signal this process got, if any


class Terminated(KeyboardInterrupt):
    """SIGTERM, unwinding the stage as Ctrl-C does."""


def install() -> None:
    """From the main thread of the entry point's process (only it may set handlers)."""
    global _installed_pid
    if threading.current_thread() is not threading.main_thread():
        return
    _installed_pid = os.getpid()
    signal.signal(signal.SIGINT, _on_signal)
    signal.signal(signal.SIGTERM, _on_signal)


def _on_signal(signum, frame):
    global _received
    _received = signum
    if os.getpid() != _installed_pid:  # a forked pool worker
        if signum == signal.SIGINT:
            signal.default_int_handler(signum, frame)  # raises KeyboardInterrupt
        signal.signal(signum, signal.SIG_DFL)
        os.kill(os.getpid(), signum)
        return
    raise Terminated() if signum == signal.SIGTERM else KeyboardInterrupt()


def from_signal(exc: BaseException) -> bool:
    """Whether a KeyboardInterrupt is a signal's (or cannot be told apart: no handlers installed)."""
    return isinstance(exc, KeyboardInterrupt) and (_installed_pid is None or _received is not None)


def end_as_terminated() -> None:
    """End this process as SIGTERM does: its parent sees "killed by SIGTERM" (exit status 143 in a shell)."""
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    os.kill(os.getpid(), signal.SIGTERM)


def exit_words(exc: BaseException) -> str:
    """What code did to try to end the process: ``called sys.exit(0)``, ``raised KeyboardInterrupt``."""
    if isinstance(exc, SystemExit):
        return f"called sys.exit({exc.code!r})"
    return f"raised {type(exc).__name__}"
