"""Replay files (recorded, matched, ordered) and record mode."""

from __future__ import annotations

import json

import pytest
from llm_fakes import CountingBackend, ForeignLLM, chat

from pipeline.errors import InputFileError
from pipeline.llm import LLMError, RecordingLLM, SamplingParams, make_llm, request, request_key


def write_jsonl(path, lines):
    path.write_text("".join(json.dumps(x) + "\n" for x in lines))
    return path


def replay(path, **over):
    return make_llm({"backend": "replay", "replay_file": str(path), **over})


def test_record_then_replay_reproduces_answers_exactly(tmp_path):
    rec = tmp_path / "rec.jsonl"
    fake = CountingBackend(fail_on="boom")
    recorder = RecordingLLM(fake, rec)
    batch = [chat("plan a", system="sys"), chat("plan b"), chat("plan a", system="sys"), chat("boom")]
    params = SamplingParams(temperature=0.7, seed=3, max_new_tokens=20)
    first = recorder.generate(batch, params)
    assert [g.text for g in first[:3]] == ["plan a #3", "plan b #3", "plan a #4"]
    assert recorder.usage.generated == 4

    again = replay(rec)
    assert again.model == "fake-model"  # taken from the recording
    assert again.generate(batch, params) == first  # texts, token counts, finish reasons and the error
    with pytest.raises(LLMError, match="no answer in"):
        again.generate(batch, SamplingParams(temperature=0.7, seed=99, max_new_tokens=20))

    recorder.generate(batch, params)  # the same answers again: the file does not grow
    assert len(rec.read_text().splitlines()) == 4


def test_record_mode_through_make_llm(tmp_path):
    script = write_jsonl(tmp_path / "script.jsonl", [{"match": "", "answer": "(stack a b)"}])
    rec = tmp_path / "out" / "rec.jsonl"
    llm = replay(script, record=str(rec))
    gens = llm.generate([chat("x"), chat("y")], SamplingParams())
    lines = [json.loads(x) for x in rec.read_text().splitlines()]
    assert [x["answer"] for x in lines] == ["(stack a b)"] * 2
    assert lines[0]["key"] == request_key(request("replay", chat("x"), SamplingParams(), 0))
    assert replay(rec).generate([chat("y"), chat("x")], SamplingParams()) == gens[::-1]


def test_record_wraps_a_foreign_llm(tmp_path):
    rec = tmp_path / "rec.jsonl"
    foreign = ForeignLLM()
    gens = RecordingLLM(foreign, rec).generate([chat("z"), chat("z")], SamplingParams(seed=5))
    assert [g.text for g in gens] == ["z #5", "z #6"]
    assert replay(rec).generate([chat("z"), chat("z")], SamplingParams(seed=5)) == gens


def test_missing_answer_names_the_file_and_how_to_record(tmp_path):
    path = write_jsonl(tmp_path / "r.jsonl", [{"key": "0" * 32, "request": {"model": "m"}, "answer": "x"}])
    with pytest.raises(LLMError) as err:
        replay(path).generate([chat("unknown")], SamplingParams())
    msg = str(err.value)
    assert str(path) in msg and "llm.record=" in msg and "'unknown'" in msg
    with pytest.raises(LLMError, match="does not exist"):
        replay(tmp_path / "nope.jsonl")


def test_matched_answers_go_in_order_and_the_last_repeats(tmp_path):
    path = write_jsonl(
        tmp_path / "s.jsonl",
        [
            {"match": "repair", "answer": "still broken"},
            {"match": "write the domain", "answer": "(define (domain broken"},
            {"match": "repair", "answer": "(define (domain fixed))"},
            {"match": "", "answer": "anything else"},
        ],
    )
    llm = replay(path)
    p = SamplingParams()
    assert llm.generate([chat("please write the domain")], p)[0].text == "(define (domain broken"
    assert [g.text for g in llm.generate([chat("repair it"), chat("repair it")], p)] == [
        "still broken",
        "(define (domain fixed))",
    ]
    assert llm.generate([chat("repair again")], p)[0].text == "(define (domain fixed))"
    assert llm.generate([chat("hello")], p)[0].text == "anything else"
    assert llm.usage.requests == 5 and llm.usage.generated == 5


def test_ordered_answers_are_consumed_in_order_then_run_out(tmp_path):
    path = write_jsonl(tmp_path / "o.jsonl", [{"answer": "one two"}, {"answer": "three STOP four"}])
    llm = replay(path)
    gens = llm.generate([chat("a b c"), chat("d")], SamplingParams(stop=("STOP",)))
    assert [g.text for g in gens] == ["one two", "three "]
    assert gens[0].prompt_tokens == 3 and gens[0].completion_tokens == 2  # word estimates
    with pytest.raises(LLMError, match="ran out at request 3"):
        llm.generate([chat("e")], SamplingParams())


def test_recorded_key_wins_over_scripts_and_later_line_wins(tmp_path):
    req = request("m", chat("q"), SamplingParams(), 0)
    key = request_key(req)
    path = write_jsonl(
        tmp_path / "k.jsonl",
        [
            {"match": "q", "answer": "scripted"},
            {"key": key, "request": req, "answer": "old"},
            {"key": key, "request": req, "answer": "new", "finish_reason": "length", "completion_tokens": 4},
        ],
    )
    [g] = replay(path).generate([chat("q")], SamplingParams())
    assert (g.text, g.finish_reason, g.completion_tokens) == ("new", "length", 4)


def test_malformed_replay_files(tmp_path):
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"answer": "ok"}\nnot json\n')
    with pytest.raises(InputFileError, match=r"bad\.jsonl:2"):
        replay(bad)
    write_jsonl(bad, [{"match": "x"}])
    with pytest.raises(LLMError, match="answer"):
        replay(bad)
    write_jsonl(
        bad,
        [
            {"key": "a", "request": {"model": "m1"}, "answer": ""},
            {"key": "b", "request": {"model": "m2"}, "answer": ""},
        ],
    )
    with pytest.raises(LLMError, match="several models"):
        replay(bad)
    assert replay(bad, model="m2").model == "m2"
