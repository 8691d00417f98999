"""The runner's cache (WorkCache) and the file helpers under it."""

from __future__ import annotations

import json

from pipeline.io import atomic_write_json, content_hash, read_jsonl
from pipeline.records import Reason, Rejection, Solution
from pipeline.store import WorkCache
from pipeline.work import Outcome

SOL = Solution("p1", "f", "train", "0-10", 2, "optimal", ["(a)", "(b)"], 2, [["x"], ["y"], ["z"]], "ff", 0.1)


def test_content_hash_is_order_independent_for_keys():
    assert content_hash({"a": 1, "b": [1, 2]}) == content_hash({"b": [1, 2], "a": 1})
    assert content_hash({"a": 1}) != content_hash({"a": 2})


def test_cache_round_trip_keeps_record_types_and_rejections(tmp_path):
    c = WorkCache(tmp_path)
    c.put("k1", Outcome.keep(SOL))
    c.put("k2", Outcome.reject(Rejection(Reason.TIMEOUT, "ff: 30 s", key="k2", problem_id="p2")))
    again = WorkCache(tmp_path)
    one, two = again.get("k1"), again.get("k2")
    assert one.records == [SOL] and isinstance(one.records[0], Solution) and one.reused
    assert two.rejections[0].reason is Reason.TIMEOUT and two.rejections[0].detail == "ff: 30 s"
    assert again.get("k3") is None


def test_a_last_line_cut_short_is_dropped(tmp_path):
    c = WorkCache(tmp_path)
    c.put("k1", Outcome.keep(SOL))
    c.path.write_text(c.path.read_text() + '{"key": "k2", "reco')
    again = WorkCache(tmp_path)
    assert again.get("k1") is not None and again.get("k2") is None
    again.put("k2", Outcome.keep(SOL))  # appends on a clean line
    assert [r["key"] for r in read_jsonl(c.path)] == ["k1", "k2"]


def test_compact_keeps_only_the_keys_this_run_used_in_their_order(tmp_path):
    c = WorkCache(tmp_path)
    for k in ("old", "b", "a"):
        c.put(k, Outcome.keep(SOL))
    c.use(["a", "b", "a"])
    c.compact()
    assert [r["key"] for r in read_jsonl(c.path)] == ["a", "b"]


def test_atomic_json_write_replaces_whole_files(tmp_path):
    path = tmp_path / "x.json"
    atomic_write_json(path, {"a": 1})
    atomic_write_json(path, {"b": 2})
    assert json.loads(path.read_text()) == {"b": 2}
    assert [p.name for p in tmp_path.iterdir()] == ["x.json"]


def test_compact_leaves_a_file_that_holds_just_the_used_keys_alone(tmp_path):
    c = WorkCache(tmp_path)
    for k in ("a", "b"):
        c.put(k, Outcome.keep(SOL))
    c.use(["a", "b"])
    c.compact()
    again = WorkCache(tmp_path)
    again.use(["a", "b"])
    before = c.path.stat().st_ino
    again.compact()
    assert c.path.stat().st_ino == before  # an unchanged rerun: not rewritten
    c.path.write_text(c.path.read_text() * 2)  # a key written twice is rewritten once
    twice = WorkCache(tmp_path)
    twice.use(["a", "b"])
    twice.compact()
    assert [r["key"] for r in read_jsonl(c.path)] == ["a", "b"]
    other = WorkCache(tmp_path)
    other.use(["b", "a"])  # another order (items listed differently): rewritten in it
    other.compact()
    assert [r["key"] for r in read_jsonl(c.path)] == ["b", "a"]


def test_entries_are_read_back_from_the_file_after_appends_and_a_compaction(tmp_path):
    """The cache keeps where each line lies, not its text: every read must find its own line again."""
    (tmp_path / "cache.jsonl").write_text("\n   \n")  # blank lines before the first entry
    c = WorkCache(tmp_path)
    outcomes = {k: Outcome.reject(Rejection(Reason.TIMEOUT, f"{k}: 30 s", key=k)) for k in ("a", "b", "c")}
    for k, o in outcomes.items():
        c.put(k, o)
    assert all(c.get(k).rejections[0].detail == f"{k}: 30 s" for k in outcomes)
    c.use(["c", "a"])
    c.compact()
    assert c.get("b") is None and "b" not in c
    assert [c.get(k).rejections[0].detail for k in ("c", "a")] == ["c: 30 s", "a: 30 s"]
    c.put("d", outcomes["b"])  # appended after the compacted lines
    again = WorkCache(tmp_path)
    assert [again.get(k).rejections[0].detail for k in ("c", "a", "d")] == ["c: 30 s", "a: 30 s", "b: 30 s"]
