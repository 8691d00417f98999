"""One exception tree for everything the pipeline reports to a user.

Library code raises these; only the command-line entry points turn them into
exit codes (2 for bad input or configuration), so helpers never call sys.exit.
"""

from __future__ import annotations

from collections.abc import Iterable


class PipelineError(Exception):
    """Root of every error the pipeline reports as a clear message (no traceback)."""

    exit_code = 2


class ConfigError(PipelineError):
    """The configuration is invalid; carries every problem found, not just the first."""

    def __init__(self, problems: list[str]):
        self.problems = list(problems)
        lines = "\n".join(f"  - {p}" for p in self.problems)
        super().__init__(f"invalid configuration ({len(self.problems)} problem(s)):\n{lines}")

    def __reduce__(self):
        # Rebuilt from its problems, not its message: one raised in a worker process would come back with one
        # "problem" per character of the message.
        return (type(self), (self.problems,))


class UnknownStageError(PipelineError):
    def __init__(self, name: str | None, valid: list[str]):
        self.name = name
        self.valid = sorted(valid)
        listing = ", ".join(self.valid) if self.valid else "(none registered)"
        if name is None:
            super().__init__(f"no stage given: pass stage=NAME; valid stages: {listing}")
        else:
            super().__init__(f"unknown stage '{name}'; valid stages: {listing}")


class MissingUpstreamError(PipelineError):
    """A stage needs the output of an earlier stage that has not been run (or did not finish)."""

    def __init__(self, stage: str, upstream: str, run: str, path: str):
        self.stage, self.upstream, self.run, self.path = stage, upstream, run, path
        super().__init__(
            f"stage '{stage}' needs the output of stage '{upstream}' for run '{run}', "
            f"but {path} does not exist: run `python -m pipeline stage={upstream} run={run}` first"
        )


class PDDLError(PipelineError):
    """Malformed or unreadable PDDL: the message starts with FILE:LINE:COL."""

    def __init__(self, file: str, line: int, col: int, message: str):
        self.file, self.line, self.col, self.detail = file, line, col, message
        super().__init__(f"{file}:{line}:{col}: {message}")


class UnsupportedRequirementError(PipelineError):
    """The PDDL uses a feature outside the supported STRIPS fragment."""

    def __init__(self, file: str, requirement: str, detail: str = "", supported: Iterable[str] = ()):
        self.file, self.requirement = file, requirement
        extra = f" ({detail})" if detail else ""
        listed = f"; supported: {' '.join(sorted(supported))}" if supported else ""
        super().__init__(f"{file}: requirement {requirement} is not supported{extra}{listed}")


class InputFileError(PipelineError):
    """An input file is missing or unreadable."""


class PlannerError(PipelineError):
    """The planner could not be run at all (not: it found no plan)."""


class StageFailed(PipelineError):
    """The stage ran to the end but could not do its job (say, every family failed): exit 1."""

    exit_code = 1


class LLMError(PipelineError):
    """An LLM backend cannot be used at all.

    Server unreachable, model folder missing, optional extra not installed, no
    recorded answer for a replayed request. One failed request of a batch is
    not this: it is a Generation with finish_reason "error".
    """


class RemoteCodeRefused(PipelineError):
    """A model folder needs its own code to load (auto_map) and the run does not allow it (models/remote_code.py)."""

    def __init__(self, what: str):
        self.what = what
        super().__init__(
            f"{what}: the folder ships its own code (auto_map in its config.json), which runs only with "
            "trust_remote_code=true; set it if you trust that code, or use a folder transformers loads by itself"
        )

    def __reduce__(self):  # rebuilt from its subject in a worker's parent, not from the whole message
        return (type(self), (self.what,))


class ForeignExit(PipelineError):
    """A family's generator or a plugin tried to end the process (sys.exit, a KeyboardInterrupt of its own).

    Let through, a ``sys.exit(0)`` ended the stage with exit status 0 and no manifest, which a chain or a script
    reads as done. The message names whose code it was and what it did.
    """


class GeneratorContractError(PipelineError):
    """A family's generator returned something that is not a Draft: the family's error (exit 2), not one bad draw."""


class InconsistentDemosError(PipelineError):
    """The demonstrations cannot come from one STRIPS model with the given signature (action-model learning)."""


class StageRunning(PipelineError):
    """Another process is running the same stage of the same run (its folder is locked)."""

    def __init__(self, stage: str, run: str, pid: str):
        super().__init__(f"stage {stage} of run {run} is running (pid {pid}); wait for it to end, or use another run=")


class RelatedStageRunning(StageRunning):
    """A stage of the same run that this one reads, or that reads this one, is running (the run-level lock)."""

    def __init__(self, stage: str, other: str, upstream: bool, run: str, pid: str):
        why = f"stage {stage} reads what it writes" if upstream else f"it reads what stage {stage} writes"
        PipelineError.__init__(
            self,
            f"stage {other} of run {run} is running (pid {pid}), and {why}: wait for it to end before "
            f"starting {stage}, or use another run=",
        )


class OutputLocationError(PipelineError):
    """An output folder cannot be created or written."""


class AtomError(InputFileError, ValueError):
    """A problem's atom that its domain cannot hold (unknown predicate or object, wrong arity, bad text).

    An InputFileError (exit 2: the atoms come from problems.jsonl or a generator's draft) and a
    ValueError, which callers that check generated problems already catch.
    """


class RecordValueError(InputFileError, ValueError):
    """A field value a record refuses (say, an unknown reason): exit 2 naming the line, and still a ValueError."""


# ---- signals that library code catches itself (ValueError too, for callers that catch that) --------------


class ExtractionError(PipelineError, ValueError):
    """An LLM answer holds no usable PDDL domain (the reason is the message); gen_domains asks again."""


class SchemaError(PipelineError, ValueError):
    """An action is outside the STRIPS fragment (the parser refuses such domains first; this is a guard)."""


class NotBlocksworld(PipelineError, ValueError):
    """The optimal blocksworld solver was given a task it cannot solve (the caller falls back or reports it)."""


def disk_full(exc: OSError) -> str:
    """The one line for a full disk (ENOSPC): what could not be written, and that nothing finished is lost
    (records are appended whole and flushed, outputs and the manifest are written atomically, last)."""
    where = f" writing {exc.filename}" if exc.filename else ""
    return f"no space left on the device{where}: finished records are kept; free space and rerun the same command"
