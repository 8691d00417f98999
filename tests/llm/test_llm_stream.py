"""The openai backend's streaming and kept-alive connections, against the scripted server on 127.0.0.1."""

from __future__ import annotations

import json
import time

import pytest
from llm_fakes import chat
from llm_server import ScriptedServer

from pipeline.llm import SamplingParams, make_llm
from pipeline.llm.chat_reply import StreamCut, StreamError, parse_stream
from pipeline.llm.config import problems

FAST = {"retry_backoff": 0.01, "retry_backoff_max": 0.05, "timeout": 5, "read_timeout": 5, "max_retries": 3}


def client(url, **over):
    return make_llm({"backend": "openai", "model": "tiny", "base_url": url, **FAST, **over})


def sse(*events) -> list[bytes]:
    return [line.encode() + b"\n" for e in events for line in (f"data: {e}", "")]


def test_a_streamed_answer_is_assembled_with_its_usage_and_the_connections_are_kept():
    with ScriptedServer() as srv:
        llm = client(srv.url, concurrency=2)
        first = llm.generate([chat(f"q{i} and more words") for i in range(6)], SamplingParams(max_new_tokens=9))
        again = llm.generate([chat("later")], SamplingParams())
    assert [g.text for g in first] == [f"echo: q{i} and more words" for i in range(6)]
    assert all(g.finish_reason == "stop" and (g.prompt_tokens, g.completion_tokens) == (7, 5) for g in first)
    assert again[0].text == "echo: later"
    body = srv.requests[0]["body"]
    assert body["stream"] is True and body["stream_options"] == {"include_usage": True}
    assert srv.connections <= 2  # 7 requests, one connection per worker (urlopen opened 7)


def test_a_server_that_ignores_stream_answers_the_same():
    with ScriptedServer() as streaming, ScriptedServer(streams=False) as plain:
        a = client(streaming.url).generate([chat("x y")], SamplingParams())
        b = client(plain.url).generate([chat("x y")], SamplingParams())
    assert a == b and a[0].text == "echo: x y" and a[0].completion_tokens == 3


def test_stream_false_sends_no_stream_keys():
    with ScriptedServer() as srv:
        [gen] = client(srv.url, stream=False).generate([chat("q")], SamplingParams())
    assert gen.text == "echo: q" and "stream" not in srv.requests[0]["body"]


@pytest.mark.parametrize("streams", [True, False])
def test_a_server_sending_a_byte_at_a_time_is_cut_at_the_deadline(streams):
    # A socket timeout alone restarts at every byte: this reply would take over 20 s and never trip read_timeout.
    with ScriptedServer(default=("trickle", 0.05), streams=streams) as srv:
        llm = client(srv.url, timeout=0.6, read_timeout=0.4, max_retries=1)
        start = time.monotonic()
        [gen] = llm.generate([chat("slow drip")], SamplingParams())
        took = time.monotonic() - start
    assert gen.finish_reason == "error" and "llm.timeout=0.6" in gen.error and "2 attempts" in gen.error
    assert len(srv.requests) == 2 and llm.usage.retries == 1
    assert 1.1 < took < 3.0


def test_a_silent_server_is_cut_after_read_timeout_not_the_deadline():
    with ScriptedServer(script=[("sleep", 3.0)]) as srv:
        llm = client(srv.url, timeout=30, read_timeout=0.3)
        start = time.monotonic()
        [gen] = llm.generate([chat("x")], SamplingParams())
    assert gen.text == "echo: x" and llm.usage.retries == 1 and time.monotonic() - start < 2


def test_a_stream_cut_short_is_retried():
    with ScriptedServer(script=[("cut", 3)]) as srv:
        llm = client(srv.url)
        [gen] = llm.generate([chat("again")], SamplingParams())
    assert gen.text == "echo: again" and llm.usage.retries == 1 and len(srv.requests) == 2


def test_a_kept_alive_connection_the_server_closed_is_replaced_without_a_retry():
    with ScriptedServer(drop_idle=True) as srv:
        llm = client(srv.url, concurrency=1, max_retries=0)
        gens = [llm.generate([chat(f"n{i}")], SamplingParams())[0] for i in range(3)]
    assert [g.text for g in gens] == ["echo: n0", "echo: n1", "echo: n2"]
    assert llm.usage.retries == 0 and srv.connections == 3


def test_request_keys_are_those_of_unstreamed_requests(tmp_path):
    # Computed before streaming existed: old caches and recordings still hit.
    with ScriptedServer() as srv:
        llm = client(srv.url, record=str(tmp_path / "r.jsonl"), cache_dir=str(tmp_path / "c"))
        llm.generate([chat("stream me")], SamplingParams(max_new_tokens=9))
    assert json.loads((tmp_path / "r.jsonl").read_text())["key"] == "8e06f5f63ffb8c6b4c005208defbc44c"
    assert (tmp_path / "c" / "ef" / "ef092e757f9fce7a1f2de1107fe60c01.json").is_file()


def test_parse_stream_reads_events_as_the_spec_has_them():
    piece = json.dumps({"choices": [{"delta": {"content": "a plan END more"}, "finish_reason": "length"}]})
    lines = [b": a comment, as keep-alive pings are\n", b"event: message\n"] + sse(piece, "[DONE]")
    gen = parse_stream(lines, ("END",))
    assert (gen.text, gen.finish_reason, gen.prompt_tokens) == ("a plan ", "stop", 0)  # cut by stop; no usage sent
    two_lines = [b'data: {"choices": [{"delta": {"content": "x"},\n', b'data: "finish_reason": "length"}]}\n', b"\n"]
    assert parse_stream(two_lines, ()).finish_reason == "length"  # one event's data over two data: lines


def test_parse_stream_failures():
    with pytest.raises(StreamCut):
        parse_stream(sse(json.dumps({"choices": [{"delta": {"content": "half"}}]})), ())
    with pytest.raises(StreamError) as err:
        parse_stream(sse(json.dumps({"error": {"message": "too long", "code": 400}})), ())
    assert err.value.status == 400
    assert "not JSON" in parse_stream(sse("{oops"), ()).error
    assert "without delta content" in parse_stream(sse(json.dumps({"choices": [{"delta": 3}]})), ()).error


def test_read_timeout_is_checked_like_the_other_time_limits():
    base = {"backend": "openai", "model": "m"}
    assert problems({**base, "read_timeout": 0})[0].startswith("llm.read_timeout=0")
    assert problems({**base, "read_timeout": 10**7})[0].startswith("llm.read_timeout=10000000")
    assert problems({**base, "stream": "yes"})[0].startswith("llm.stream=")
