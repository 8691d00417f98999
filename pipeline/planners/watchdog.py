"""Kill a caller's planner groups and remove its planner folders once the caller is gone, however it went.

``PR_SET_PDEATHSIG`` reaches only a caller's direct children: Fast Downward's
driver dies with its caller, but the translator or search it started does not
(it stops at its next write to the closed pipe, or at its CPU limit). So each
caller that runs planners starts one of these, with a pipe it alone writes:
lines ``+G PGID`` / ``-G PGID`` (a planner group started / ended) and
``+D PATH`` / ``-D PATH`` (a folder made / removed). The pipe reaches end of
file when the caller exits, even by SIGKILL; then every group still listed is
killed and every folder still listed removed.

Run by path (``python -S watchdog.py``), not as a module, so it starts in
milliseconds without importing the pipeline.
"""

import contextlib
import os
import shutil
import signal
import sys


def main() -> int:
    # Only the end of the pipe ends a watchdog: Ctrl-C or `timeout` reaching it first would leave the planners.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    groups, folders = set(), set()
    ops = {"+G": groups.add, "-G": groups.discard, "+D": folders.add, "-D": folders.discard}
    for line in sys.stdin:
        op, _, arg = line.rstrip("\n").partition(" ")
        if op in ops:
            ops[op](arg)
    for pgid in groups:
        with contextlib.suppress(ProcessLookupError, PermissionError, ValueError):
            os.killpg(int(pgid), signal.SIGKILL)
    for path in folders:
        shutil.rmtree(path, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
