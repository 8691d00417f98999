"""``python -m pipeline stage=NAME [key=value ...]``: run one stage of a run (or ``stage=all``).

With no arguments at all it runs the quickstart: ``stage=all experiment=quickstart run=quickstart``.

Exit status: 0 done; 1 the stage ran but failed its job; 2 bad input or
configuration (clear message, no traceback); 3 an internal error (a bug: the
traceback is printed and logged).
"""

from __future__ import annotations

import logging
import sys

import hydra
from omegaconf import DictConfig

from pipeline.errors import PipelineError

log = logging.getLogger("pipeline")

# Set once Hydra has composed the config and called us: exits after that are ours.
_composed = False

EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERNAL = 1, 2, 3


@hydra.main(config_path="../conf", config_name="config", version_base="1.3")
def _main(cfg: DictConfig) -> None:
    global _composed
    _composed = True
    from pipeline import runner

    try:
        runner.run(cfg)
    except PipelineError as exc:
        log.error("error: %s", exc)
        sys.exit(exc.exit_code)
    except KeyboardInterrupt:
        log.error("interrupted: finished records are kept; rerun the same command to resume")
        sys.exit(130)
    except Exception:  # a bug: keep the traceback (logged with it), but in our exit-code band
        log.exception("internal error:")
        sys.exit(EXIT_INTERNAL)


QUICKSTART = ["stage=all", "experiment=quickstart", "run=quickstart"]


def entry() -> None:
    if len(sys.argv) == 1:  # a bare `python -m pipeline` is the quickstart
        sys.argv += QUICKSTART
    try:
        _main()
    except SystemExit as exc:
        # Hydra itself exits 1 only when it cannot compose the config (unknown key,
        # unknown option of a group, bad override syntax): that is bad input.
        if exc.code == 1 and not _composed:
            sys.exit(EXIT_BAD_INPUT)
        raise


if __name__ == "__main__":
    entry()
