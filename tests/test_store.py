from __future__ import annotations

import json

from pipeline.io import atomic_write_json, content_hash, read_jsonl
from pipeline.store import RecordStore


def test_content_hash_is_order_independent_for_keys():
    assert content_hash({"a": 1, "b": [1, 2]}) == content_hash({"b": [1, 2], "a": 1})
    assert content_hash({"a": 1}) != content_hash({"a": 2})


def test_store_round_trip_and_finalize_order(tmp_path):
    s = RecordStore(tmp_path)
    s.add("k2", {"v": 2})
    s.add("k1", {"v": 1})
    s.reject("k3", "bad", v=3)
    s.finalize(["k1", "k2", "k3"])
    again = RecordStore(tmp_path)
    assert [r["key"] for r in again.records] == ["k1", "k2"]
    assert again.has("k3") and again.rejection("k3")["reason"] == "bad"
    assert not again.has("k4")


def test_finalize_drops_keys_not_in_this_run(tmp_path):
    s = RecordStore(tmp_path)
    s.add("old", {})
    s.add("new", {})
    s.finalize(["new"])
    assert [r["key"] for r in RecordStore(tmp_path).records] == ["new"]


def test_truncated_last_line_is_repaired(tmp_path):
    p = tmp_path / "r.jsonl"
    p.write_text('{"key": "a"}\n{"key": "b"}\n{"key": "c", "x": [1,')
    assert [r["key"] for r in read_jsonl(p, repair=True)] == ["a", "b"]
    assert p.read_text() == '{"key": "a"}\n{"key": "b"}\n'


def test_malformed_middle_line_is_an_error_with_its_line(tmp_path):
    import pytest

    from pipeline.errors import InputFileError

    p = tmp_path / "r.jsonl"
    p.write_text('{"key": "a"}\nnot json\n{"key": "c"}\n')
    with pytest.raises(InputFileError, match=r"r.jsonl:2:"):
        list(read_jsonl(p, repair=True))


def test_atomic_write_leaves_no_temp_files(tmp_path):
    atomic_write_json(tmp_path / "m.json", {"a": 1})
    assert [p.name for p in tmp_path.iterdir()] == ["m.json"]
    assert json.loads((tmp_path / "m.json").read_text()) == {"a": 1}
