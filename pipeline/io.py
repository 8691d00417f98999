"""Small file helpers: atomic writes, JSONL, content hashes."""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

from pipeline.errors import InputFileError


def _current_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_UMASK = _current_umask()


def atomic_write_text(path: str | Path, text: str) -> None:
    """Write via a temporary file in the same folder and rename: readers never see half a file."""
    atomic_write_lines(path, (text,))


def write_if_changed(path: str | Path, text: str) -> bool:
    """:func:`atomic_write_text` unless the file already holds exactly ``text``; True when it wrote.

    A rerun that makes the same thousands of small files (a stage's PDDL problems) rewrites none: each write's
    fsync costs more than the read that shows it is not needed.
    """
    path = Path(path)
    try:
        if path.read_bytes() == text.encode("utf-8"):
            return False
    except FileNotFoundError:
        pass
    atomic_write_text(path, text)
    return True


def atomic_write_lines(path: str | Path, chunks: Iterable[str]) -> None:
    """:func:`atomic_write_text` of the chunks, written as they come: a large output is never one string."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600 files; outputs should read like any other
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            for chunk in chunks:
                f.write(chunk)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def remove_stale_temps(path: str | Path) -> None:
    """The temporary files :func:`atomic_write_lines` left beside ``path`` when its process was killed outright
    (SIGKILL mid-write: a stage that writes its records as they come spends most of its run writing). Only for a
    caller that owns the folder (a stage under its lock): another writer's temporary file would go too."""
    path = Path(path)
    for stale in path.parent.glob(f".{path.name}.*.tmp"):
        stale.unlink(missing_ok=True)


def atomic_write_json(path: str | Path, obj: Any) -> None:
    atomic_write_text(path, json.dumps(obj, indent=2, sort_keys=False, default=str) + "\n")


def atomic_write_jsonl(path: str | Path, records: Iterable[dict]) -> None:
    atomic_write_lines(path, (json.dumps(r, default=str) + "\n" for r in records))


def read_jsonl(path: str | Path, repair: bool = False) -> Iterator[Any]:
    """Records of a JSONL file.

    With ``repair``, a last line cut short by an interrupted append is dropped
    (and the file truncated to its last complete line) instead of raising.
    """
    for _, record in read_jsonl_numbered(path, repair):
        yield record


def read_jsonl_numbered(path: str | Path, repair: bool = False) -> Iterator[tuple[int, Any]]:
    """``(line number, value)`` for each non-blank line, so a caller can name FILE:LINE of a bad value."""
    for lineno, _, _, value in _read_jsonl(path, repair):
        yield lineno, value


def read_jsonl_spans(path: str | Path, repair: bool = False) -> Iterator[tuple[int, int, int, Any]]:
    """``(line number, byte offset, byte length, value)`` of each non-blank line's JSON text, for a caller that
    reads a line again later from the file instead of holding it (the runner's cache)."""
    for lineno, offset, text, value in _read_jsonl(path, repair):
        yield lineno, offset, len(text), value


def read_span(path: str | Path, offset: int, length: int) -> bytes:
    """The ``length`` bytes of ``path`` at ``offset`` (a line :func:`read_jsonl_spans` pointed at)."""
    with open(path, "rb") as f:
        f.seek(offset)
        return f.read(length)


def _read_jsonl(path: str | Path, repair: bool) -> Iterator[tuple[int, int, bytes, Any]]:
    """The file a line at a time (outputs and caches run to hundreds of MB), its line number kept as it goes."""
    path = Path(path)
    if not path.exists():
        return
    good_end = 0  # the byte offset after the last line that read as JSON (or was blank)
    cut = False  # a bad last line to drop (repair)
    unfinished = False  # a complete last object without its newline (repair)
    with open(path, "rb") as f:
        lineno = 0
        while line := f.readline():
            lineno += 1
            text = line.strip()
            if text:
                try:
                    record = json.loads(text)
                except json.JSONDecodeError:
                    if repair and not f.peek(1):  # the last line: an append cut short
                        cut = True
                        break
                    raise InputFileError(f"{path}:{lineno}: expected one JSON object a line") from None
                unfinished = not line.endswith(b"\n")
                yield lineno, good_end + len(line) - len(line.lstrip()), text, record
            good_end += len(line)
    if cut:
        with open(path, "r+b") as f:
            f.truncate(good_end)
    elif unfinished and repair:
        with open(path, "ab") as f:  # keep the object, finish its line: the next append starts clean
            f.write(b"\n")


def canonical_json(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), default=str)


def content_hash(obj: Any, length: int = 16) -> str:
    """A stable short hash of any JSON-able value (keys sorted), used as a record key."""
    return hashlib.sha256(canonical_json(obj).encode()).hexdigest()[:length]


def file_hash(path: str | Path) -> str:
    with open(path, "rb") as f:
        return hashlib.file_digest(f, "sha256").hexdigest()
