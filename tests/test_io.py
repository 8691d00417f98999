"""The JSONL reader: line numbers, errors naming FILE:LINE, the repair of a cut-short last line."""

from __future__ import annotations

import hashlib

import pytest

from pipeline.errors import InputFileError
from pipeline.io import (
    atomic_write_jsonl,
    file_hash,
    read_jsonl,
    read_jsonl_numbered,
    read_jsonl_spans,
    read_span,
    write_if_changed,
)


def test_line_numbers_count_blank_lines_and_crlf(tmp_path):
    path = tmp_path / "a.jsonl"
    path.write_bytes(b'{"a": 1}\r\n\n   \n{"a": 2}\n{"a": 3}')
    assert list(read_jsonl_numbered(path)) == [(1, {"a": 1}), (4, {"a": 2}), (5, {"a": 3})]


def test_a_bad_line_names_its_file_and_line(tmp_path):
    path = tmp_path / "a.jsonl"
    path.write_text('{"a": 1}\n\n{"a": \n{"a": 3}\n')
    with pytest.raises(InputFileError, match=r"a\.jsonl:3: expected one JSON object a line"):
        list(read_jsonl(path))
    with pytest.raises(InputFileError, match=r"a\.jsonl:3:"):  # repair mends only the last line
        list(read_jsonl(path, repair=True))
    assert path.read_text() == '{"a": 1}\n\n{"a": \n{"a": 3}\n'


def test_a_bad_last_line_raises_unless_repaired(tmp_path):
    path = tmp_path / "a.jsonl"
    path.write_text('{"a": 1}\n{"a": 2}\n{"a": 3, "b')
    with pytest.raises(InputFileError, match=r"a\.jsonl:3:"):
        list(read_jsonl(path))
    assert list(read_jsonl(path, repair=True)) == [{"a": 1}, {"a": 2}]
    assert path.read_text() == '{"a": 1}\n{"a": 2}\n'  # truncated to its last complete line


def test_repair_finishes_a_complete_last_object_without_its_newline(tmp_path):
    path = tmp_path / "a.jsonl"
    path.write_text('{"a": 1}\n{"a": 2}')
    assert list(read_jsonl(path, repair=True)) == [{"a": 1}, {"a": 2}]
    assert path.read_text() == '{"a": 1}\n{"a": 2}\n'
    list(read_jsonl(path, repair=False))
    assert path.read_text() == '{"a": 1}\n{"a": 2}\n'


def test_a_missing_file_reads_as_empty(tmp_path):
    assert list(read_jsonl(tmp_path / "none.jsonl")) == []


def test_written_records_read_back_in_order_and_hash_as_their_bytes(tmp_path):
    path = tmp_path / "a.jsonl"
    records = [{"i": i, "text": "x" * (i % 50)} for i in range(3000)]
    atomic_write_jsonl(path, iter(records))  # a generator: written as it comes
    assert list(read_jsonl(path)) == records
    assert file_hash(path) == hashlib.sha256(path.read_bytes()).hexdigest()


def test_write_if_changed_leaves_a_file_that_holds_the_text_alone(tmp_path):
    path = tmp_path / "p.pddl"
    assert write_if_changed(path, "(define (problem a))\n")
    before = path.stat().st_mtime_ns, path.stat().st_ino
    assert not write_if_changed(path, "(define (problem a))\n")
    assert (path.stat().st_mtime_ns, path.stat().st_ino) == before  # not replaced
    assert write_if_changed(path, "(define (problem b))\n")
    assert path.read_text() == "(define (problem b))\n"


def test_the_lines_come_with_their_text_as_written(tmp_path):
    path = tmp_path / "a.jsonl"
    path.write_text('{"b": 1,  "a": [2]}\r\n\n{"c": null}')
    spans = list(read_jsonl_spans(path))
    texts = [(lineno, read_span(path, offset, length).decode(), value) for lineno, offset, length, value in spans]
    assert texts == [
        (1, '{"b": 1,  "a": [2]}', {"b": 1, "a": [2]}),
        (3, '{"c": null}', {"c": None}),
    ]


def test_remove_stale_temps_removes_only_the_temporary_files_of_that_output(tmp_path):
    from pipeline.io import remove_stale_temps

    for name in (".solutions.jsonl.abc123.tmp", ".rejected.jsonl.abc123.tmp", "solutions.jsonl"):
        (tmp_path / name).write_text("x")
    remove_stale_temps(tmp_path / "solutions.jsonl")
    assert sorted(p.name for p in tmp_path.iterdir()) == [".rejected.jsonl.abc123.tmp", "solutions.jsonl"]
