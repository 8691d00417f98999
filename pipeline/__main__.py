"""``python -m pipeline stage=NAME [key=value ...]``: run one stage of a run (or ``stage=all``).

With no ``stage`` (and no ``experiment``) it runs the quickstart, ``stage=all experiment=quickstart
run=quickstart``, with the other keys given: ``python -m pipeline outputs_dir=/scratch``. The quickstart
experiments (``experiment=r2c_quickstart`` ...) set ``stage: all`` themselves, so they too need no stage.

Exit status: 0 done; 1 the stage ran but failed its job; 2 bad input or
configuration (clear message, no traceback); 3 an internal error (a bug: the
traceback is printed and logged).
"""

from __future__ import annotations

import difflib
import errno
import logging
import sys
from pathlib import Path

import hydra
from omegaconf import DictConfig, OmegaConf

from pipeline import config
from pipeline.errors import PipelineError, disk_full
from pipeline.sweep import override_key

log = logging.getLogger("pipeline")

# Set once Hydra has composed the config and called us: exits after that are ours.
_composed = False

EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERNAL = 1, 2, 3


@hydra.main(config_path="../conf", config_name="config", version_base="1.3")
def _main(cfg: DictConfig) -> None:
    global _composed
    _composed = True
    from pipeline import runner, signals, sweep

    signals.install()  # SIGTERM unwinds as Ctrl-C does; a generator's own KeyboardInterrupt is told apart
    try:
        sweep.name_job(cfg)  # a job of a sweep (-m) gets a run of its own: jobs never share a stage folder
        runner.run(cfg)
    except PipelineError as exc:
        log.error("error: %s", exc)
        sys.exit(exc.exit_code)
    except signals.Terminated:
        log.error("terminated (SIGTERM): finished records are kept; rerun the same command to resume")
        signals.end_as_terminated()  # as SIGTERM says: the caller (a scheduler, `timeout`) sees the signal
    except KeyboardInterrupt:
        log.error("interrupted: finished records are kept; rerun the same command to resume")
        sys.exit(130)
    except OSError as exc:
        if exc.errno != errno.ENOSPC:
            log.exception("internal error:")
            sys.exit(EXIT_INTERNAL)
        log.error("error: %s", disk_full(exc))
        sys.exit(EXIT_BAD_INPUT)
    except Exception:  # a bug: keep the traceback (logged with it), but in our exit-code band
        log.exception("internal error:")
        sys.exit(EXIT_INTERNAL)


QUICKSTART = ["stage=all", "experiment=quickstart", "run=quickstart"]


def with_quickstart(args: list[str]) -> list[str]:
    """The command line with the quickstart's keys added when it names no stage and no experiment.

    The user's own keys win (``run=mine`` keeps its run name); flags such as ``--cfg job`` pass through.
    """
    given = {override_key(a) for a in args if not a.startswith("-")}
    if given & {"stage", "experiment"}:
        return args
    return [q for q in QUICKSTART if override_key(q) not in given] + args


CONF_DIR = Path(__file__).resolve().parent.parent / "conf"


def unknown_option(args: list[str], conf_dir: Path = CONF_DIR) -> str | None:
    """Why an override names an option of a config group that does not exist (say ``experiment=paprr``), or None.

    Hydra would say so too, but after its config search path, in a message that reads like a crash;
    this one names the group's options and the nearest.
    """
    for arg in args:
        if arg.startswith("-") or "=" not in arg:
            continue
        group, value = override_key(arg), arg.split("=", 1)[1]
        if group.startswith("hydra/"):  # Hydra's own groups: plugins add options (submitit_local) beyond conf/hydra/
            continue
        options_dir = conf_dir / group
        if not options_dir.is_dir() or not value or value.startswith(("[", "{", "$")) or value == "null":
            continue
        if (options_dir / f"{value}.yaml").is_file():
            continue
        options = sorted(str(f.relative_to(options_dir).with_suffix("")) for f in options_dir.rglob("*.yaml"))
        near = difflib.get_close_matches(value, options, n=1)
        hint = f" (did you mean {near[0]}?)" if near else ""
        return f"unknown {group} '{value}'{hint}: the {group} options are {', '.join(options)} (conf/{group}/)"
    return None


def merged_experiments(args: list[str]) -> str | None:
    """Why the overrides would merge experiments silently (``experiment=a experiment=b``, ``experiment=[a,b]``:
    Hydra composes both, the later one winning key by key), or None. A sweep's ``-m experiment=a,b`` is fine."""
    given = [a.split("=", 1)[1] for a in args if not a.startswith("-") and "=" in a and override_key(a) == "experiment"]
    if len(given) > 1:
        return (
            f"experiment= given {len(given)} times ({', '.join(given)}): one experiment a run "
            "(an experiment builds on another through its defaults)"
        )
    if given and given[0].startswith("["):
        return f"experiment={given[0]}: one experiment a run, not a list (Hydra would merge them key by key)"
    return None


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
    problem = merged_experiments(sys.argv[1:]) or unknown_option(sys.argv[1:])
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        sys.exit(EXIT_BAD_INPUT)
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
