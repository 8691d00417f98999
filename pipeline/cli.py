"""Shared plumbing for the command-line tools: turn PipelineErrors into exit code 2."""

from __future__ import annotations

import errno
import sys
from collections.abc import Callable

from pipeline.errors import PipelineError, disk_full


def run_tool(main: Callable[[list[str] | None], int], argv: list[str] | None = None) -> int:
    """Run a tool's main; a PipelineError becomes one line on stderr and exit 2, not a traceback."""
    try:
        return main(argv)
    except PipelineError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except OSError as exc:
        if exc.errno != errno.ENOSPC:
            raise
        print(f"error: {disk_full(exc)}", file=sys.stderr)
        return 2
