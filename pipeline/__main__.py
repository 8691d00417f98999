"""``python -m pipeline stage=NAME [key=value ...]``: run one stage of a run (or ``stage=all``).

With no ``stage`` (and no ``experiment``) it runs the quickstart, ``stage=all experiment=quickstart
run=quickstart``, with the other keys given: ``python -m pipeline outputs_dir=/scratch``.

Exit status: 0 done; 1 the stage ran but failed its job; 2 bad input or
configuration (clear message, no traceback); 3 an internal error (a bug: the
traceback is printed and logged).
"""

from __future__ import annotations

import logging
import sys

import hydra
from omegaconf import DictConfig, OmegaConf

from pipeline import config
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


def _key(arg: str) -> str:
    """The config key an override sets: ``+a.b=1``, ``~a``, ``a@pkg=x`` -> ``a.b``, ``a``, ``a``."""
    return arg.lstrip("+~").split("=", 1)[0].split("@", 1)[0]


def with_quickstart(args: list[str]) -> list[str]:
    """The command line with the quickstart's keys added when it names no stage and no experiment.

    The user's own keys win (``run=mine`` keeps its run name); flags such as ``--cfg job`` pass through.
    """
    given = {_key(a) for a in args if not a.startswith("-")}
    if given & {"stage", "experiment"}:
        return args
    return [q for q in QUICKSTART if _key(q) not in given] + args


def _run_dir_or_exit(outputs_dir, run) -> str:
    # Hydra resolves hydra.run.dir before it writes anything; an exception here would reach the
    # user as Hydra's stripped traceback, so the message is printed and the exit is ours.
    try:
        return config.run_dir(outputs_dir, run)
    except PipelineError as exc:
        print(f"error: {exc}", file=sys.stderr)
        raise SystemExit(exc.exit_code) from None


def entry() -> None:
    sys.argv[1:] = with_quickstart(sys.argv[1:])
    OmegaConf.register_new_resolver(config.RUN_DIR_RESOLVER, _run_dir_or_exit, replace=True)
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
