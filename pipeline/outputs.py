"""Declared stage outputs: what a stage writes (name, file, record type), and how it is read back.

A stage declares its outputs on its class (``problems = Output("problems", "problems.jsonl", Problem)``,
or a tuple in ``Stage.outputs``); defining the class binds each to its stage, so
``SampleProblems.problems`` is a handle that knows where it lives. The stage writes
them with ``ctx.write(name, value)``; a later stage reads them with
``ctx.read(SampleProblems.problems)`` (records, a JSON object or a text) or
``ctx.path(SampleProblems.pddl)`` (a folder, or a file another library reads), both
refusing a stage that is not upstream. Outputs of a run that is not this one's
upstream (another run's results, a benchmark folder copied anywhere) are read with
:class:`RunReader`. Nothing else builds a path into a stage's folder.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pipeline.errors import InputFileError, PipelineError
from pipeline.io import atomic_write_json, atomic_write_jsonl, atomic_write_text, read_jsonl_numbered
from pipeline.records import Record

if TYPE_CHECKING:
    from pipeline.stages import Stage

FORMATS = ("jsonl", "json", "text", "folder")


@dataclass(frozen=True)
class Output:
    name: str
    file: str  # relative to the stage folder
    record: type[Record] | None = None  # the record type of a jsonl output
    format: str = "jsonl"  # jsonl | json | text | folder (a datasets folder, a model, PDDL files)
    optional: bool = False  # the stage may leave it unwritten (say, a model row nobody asked for)
    stage: str | None = None  # the stage that declares it: filled in when the stage class is defined

    def __post_init__(self):
        if self.format not in FORMATS:
            raise ValueError(f"output {self.name}: format {self.format!r} is not one of {', '.join(FORMATS)}")
        if self.format == "jsonl" and self.record is None:
            raise ValueError(f"output {self.name}: a jsonl output names its record type")


def write_output(stage_dir: Path, out: Output, value: Any) -> Path:
    path = stage_dir / out.file
    if out.format == "jsonl":

        def checked():  # record by record: a stage may hand them over as they come (ctx.stream)
            for r in value:
                if not isinstance(r, out.record):
                    got = type(r).__name__
                    raise PipelineError(f"output {out.name}: expected {out.record.__name__} records, got {got}")
                yield r.to_json()

        atomic_write_jsonl(path, checked())
    elif out.format == "json":
        atomic_write_json(path, value)
    elif out.format == "text":
        atomic_write_text(path, value)
    else:
        raise PipelineError(f"output {out.name} is a folder: fill ctx.output_path('{out.name}') instead")
    return path


# Per process: the records of a file, by (path, size, mtime). stage=all reads problems.jsonl in
# several stages; parsing it once is enough. Records are values: callers never mutate them.
_CACHE: dict[tuple[str, int, int], list] = {}


def read_output(path: Path, out: Output, keep: Callable[[dict], bool] | None = None) -> Any:
    """An output's value at ``path``: records (jsonl), a dict (json), a text, or the path of a folder.

    ``keep`` (jsonl only): only the lines whose JSON object it accepts become records, so lines of
    another shape (another task kind's answers, or ones written before a field was renamed) are never
    parsed into records and never refused.
    """
    if not path.exists():
        what = f"{out.stage}'s {out.name}" if out.stage else f"{out.name}, declared by its stage"
        rerun = f"rerun {out.stage}" if out.stage else "rerun that stage"
        raise InputFileError(f"{path}: missing ({what}); {rerun} (force=true)")
    if out.format == "jsonl":
        if keep is not None:
            return [out.record.from_json(r, f"{path}:{i}") for i, r in read_jsonl_numbered(path) if keep(r)]
        st = path.stat()
        key = (str(path), st.st_size, st.st_mtime_ns)
        if key not in _CACHE:
            while len(_CACHE) >= 4:  # problems, solutions, ...: a few files is all a chain needs
                _CACHE.pop(next(iter(_CACHE)))
            _CACHE[key] = [out.record.from_json(r, f"{path}:{i}") for i, r in read_jsonl_numbered(path)]
        return list(_CACHE[key])
    if out.format == "json":
        try:
            return json.loads(path.read_text(encoding="utf-8"))
        except json.JSONDecodeError as exc:
            raise InputFileError(f"{path}:{exc.lineno}: not valid JSON ({out.name})") from None
    if out.format == "text":
        return path.read_text(encoding="utf-8")
    return path


MANIFEST = "manifest.json"  # in every finished stage's folder, written last (pipeline.runner)


def read_manifest(path: Path, stage: str) -> dict:
    """A stage's manifest.json as a dict; a truncated or foreign file is an InputFileError saying how to redo it."""
    try:
        m = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as e:
        raise InputFileError(
            f"{path}: {stage}'s manifest is unreadable ({e}); rerun `stage={stage} force=true`"
        ) from None
    if not isinstance(m, dict):
        raise InputFileError(
            f"{path}: {stage}'s manifest is a JSON {type(m).__name__}, expected an object; "
            f"rerun `stage={stage} force=true`"
        )
    return m


def stage_name(stage: str | type[Stage] | Stage) -> str:
    """A stage's name, given the name, the class or an instance."""
    return stage if isinstance(stage, str) else stage.name


class RunReader:
    """The declared outputs and manifests of a run's folder, for readers that are not the run's own stages.

    A stage reads its upstream through ``ctx.read`` (which checks the stage is upstream and hashes its
    manifest); what is read from a run that is not this one's upstream goes through a reader:
    ``report.compare_runs`` (other runs' evaluate and make_cot), ``eval.benchmark`` (a benchmark
    stage's folder, of any run or copied anywhere: :meth:`stage_folder`). The reader only knows where
    the files lie; each handle says which file it is::

        other = RunReader(Path("outputs/paper"))
        summary = other.read(Evaluate.summary)            # outputs/paper/evaluate/summary.json
        finished = other.manifest(Evaluate) is not None   # its manifest.json, when the stage finished
    """

    def __init__(self, run_dir: Path, folders: dict[str, Path] | None = None):
        self.run_dir = Path(run_dir)
        self._folders = dict(folders or {})  # stage name -> its folder, where it is not <run_dir>/<stage>

    @classmethod
    def of(cls, cfg) -> RunReader:
        """The run folder of a config: ``<outputs_dir>/<run>``."""
        return cls(Path(cfg.outputs_dir) / cfg.run)

    @classmethod
    def stage_folder(cls, stage: str | type[Stage], folder: Path) -> RunReader:
        """A reader of one stage folder wherever it lies (``eval.benchmark``: a benchmark folder, maybe copied)."""
        folder = Path(folder)
        return cls(folder.parent, {stage_name(stage): folder})

    def folder(self, stage: str | type[Stage] | Stage) -> Path:
        name = stage_name(stage)
        return self._folders.get(name, self.run_dir / name)

    def path(self, out: Output) -> Path:
        """Where a stage's declared output lies in this run."""
        if out.stage is None:
            raise PipelineError(f"output '{out.name}' belongs to no stage (declare it on a stage class)")
        return self.folder(out.stage) / out.file

    def read(self, out: Output, keep: Callable[[dict], bool] | None = None) -> Any:
        """A declared output's value (see :func:`read_output`)."""
        return read_output(self.path(out), out, keep)

    def manifest_path(self, stage: str | type[Stage] | Stage) -> Path:
        return self.folder(stage) / MANIFEST

    def manifest(self, stage: str | type[Stage] | Stage) -> dict | None:
        """The stage's manifest when it finished (status complete), else None."""
        path = self.manifest_path(stage)
        if not path.exists():
            return None
        m = read_manifest(path, stage_name(stage))
        return m if m.get("status", "complete") == "complete" else None
