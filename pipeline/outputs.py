"""Declared stage outputs: what a stage writes (name, file, record type), and how it is read back.

A stage lists its outputs in ``Stage.outputs``. It writes them with
``ctx.write(name, value)`` and a later stage reads them with
``ctx.read(stage, name)`` (records, a JSON object or a text) or
``ctx.path(stage, name)`` (a folder, or a file another library reads);
both refuse an output that is not declared. Nothing else builds a path into
another stage's folder.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pipeline.errors import InputFileError, PipelineError
from pipeline.io import atomic_write_json, atomic_write_jsonl, atomic_write_text, read_jsonl_numbered
from pipeline.records import Record

FORMATS = ("jsonl", "json", "text", "folder")


@dataclass(frozen=True)
class Output:
    name: str
    file: str  # relative to the stage folder
    record: type[Record] | None = None  # the record type of a jsonl output
    format: str = "jsonl"  # jsonl | json | text | folder (a datasets folder, a model, PDDL files)
    optional: bool = False  # the stage may leave it unwritten (say, a model row nobody asked for)

    def __post_init__(self):
        if self.format not in FORMATS:
            raise ValueError(f"output {self.name}: format {self.format!r} is not one of {', '.join(FORMATS)}")
        if self.format == "jsonl" and self.record is None:
            raise ValueError(f"output {self.name}: a jsonl output names its record type")


def write_output(stage_dir: Path, out: Output, value: Any) -> Path:
    path = stage_dir / out.file
    if out.format == "jsonl":
        records = list(value)
        wrong = [type(r).__name__ for r in records if not isinstance(r, out.record)]
        if wrong:
            raise PipelineError(f"output {out.name}: expected {out.record.__name__} records, got {wrong[0]}")
        atomic_write_jsonl(path, (r.to_json() for r in records))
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


def read_output(path: Path, out: Output) -> Any:
    if not path.exists():
        raise InputFileError(f"{path}: missing ({out.name}, declared by its stage); rerun that stage (force=true)")
    if out.format == "jsonl":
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
