"""The openai backend against a scripted OpenAI-compatible server on 127.0.0.1."""

from __future__ import annotations

import socket
import time

import pytest
from llm_fakes import chat
from llm_server import ScriptedServer

from pipeline.llm import LLMError, SamplingParams, make_llm
from pipeline.llm.openai_backend import chat_url

FAST = {"retry_backoff": 0.01, "retry_backoff_max": 0.05, "timeout": 5, "max_retries": 3}


def client(url, **over):
    return make_llm({"backend": "openai", "model": "tiny", "base_url": url, **FAST, **over})


def test_answers_a_batch_in_order_with_token_counts(monkeypatch):
    monkeypatch.setenv("P2E_TEST_KEY", "sk-test")
    with ScriptedServer() as srv:
        llm = client(srv.url, concurrency=2, api_key_env="P2E_TEST_KEY")
        gens = llm.generate([chat(f"q{i}") for i in range(5)], SamplingParams(max_new_tokens=9, seed=4))
    assert [g.text for g in gens] == [f"echo: q{i}" for i in range(5)]
    assert all(g.finish_reason == "stop" and g.prompt_tokens == 7 and g.completion_tokens == 2 for g in gens)
    body = srv.requests[0]["body"]
    assert srv.requests[0]["path"] == "/v1/chat/completions" and srv.requests[0]["auth"] == "Bearer sk-test"
    assert body["model"] == "tiny" and body["max_tokens"] == 9 and body["temperature"] == 0.0 and "stop" not in body
    assert llm.usage.to_dict()["requests"] == 5 and llm.usage.prompt_tokens == 35


def test_identical_chats_in_a_batch_get_successive_seeds_and_stop_is_sent():
    with ScriptedServer(default=("ok", "a plan END and more")) as srv:
        llm = client(srv.url, concurrency=1)
        gens = llm.generate([chat("same")] * 3, SamplingParams(temperature=0.7, seed=10, stop=("END",)))
    assert sorted(r["body"]["seed"] for r in srv.requests) == [10, 11, 12]
    assert srv.requests[0]["body"]["stop"] == ["END"]
    assert all(g.text == "a plan " and g.finish_reason == "stop" for g in gens)  # cut even if the server ignores stop


def test_base_url_without_path_gets_v1():
    assert chat_url("http://h:1") == "http://h:1/v1/chat/completions"
    assert chat_url("https://api.x.com/openai/v1/") == "https://api.x.com/openai/v1/chat/completions"
    with pytest.raises(LLMError, match="base_url"):
        chat_url("localhost:8000")


def test_500_and_429_are_retried_then_succeed():
    with ScriptedServer(script=[("status", 500), ("status", 429), ("status", 503)]) as srv:
        llm = client(srv.url, concurrency=1)
        [gen] = llm.generate([chat("hi")], SamplingParams())
    assert gen.finish_reason == "stop" and gen.text == "echo: hi"
    assert len(srv.requests) == 4 and llm.usage.retries == 3 and llm.usage.errors == 0


def test_persistent_5xx_gives_an_error_generation_not_an_exception():
    with ScriptedServer(default=("status", 502)) as srv:
        llm = client(srv.url, max_retries=2)
        gens = llm.generate([chat("a"), chat("b")], SamplingParams())
    assert [g.finish_reason for g in gens] == ["error", "error"]
    assert "HTTP 502" in gens[0].error and "3 attempts" in gens[0].error
    assert len(srv.requests) == 6 and llm.usage.errors == 2 and llm.usage.retries == 4


def test_timeouts_are_retried_and_bounded():
    with ScriptedServer(script=[("sleep", 3.0)] * 2 + [("sleep", 3.0)] * 2) as srv:
        llm = client(srv.url, timeout=0.3, max_retries=1)
        start = time.monotonic()
        gens = llm.generate([chat("slow"), chat("slow too")], SamplingParams())
        took = time.monotonic() - start
    assert [g.finish_reason for g in gens] == ["error", "error"]
    assert "timed out" in gens[0].error and llm.usage.retries == 2
    assert took < 2.5


def test_timeout_then_success():
    with ScriptedServer(script=[("sleep", 3.0)]) as srv:
        llm = client(srv.url, timeout=0.3, concurrency=1)
        [gen] = llm.generate([chat("x")], SamplingParams())
    assert gen.text == "echo: x" and llm.usage.retries == 1


@pytest.mark.parametrize(
    "raw",
    [
        b"<html>bad gateway</html>",
        b'{"object": "chat.completion"}',
        b'{"choices": []}',
        b'{"choices": [{"message": {"content": 3}}]}',
    ],
)
def test_malformed_reply_is_an_error_generation(raw):
    with ScriptedServer(script=[("raw", raw)]) as srv:
        llm = client(srv.url, concurrency=1)
        gens = llm.generate([chat("m"), chat("fine")], SamplingParams())
    assert gens[0].finish_reason == "error" and "malformed reply" in gens[0].error
    assert gens[1].text == "echo: fine"


def test_bad_request_is_not_retried():
    with ScriptedServer(script=[("status", 400)]) as srv:
        llm = client(srv.url)
        [gen] = llm.generate([chat("too long")], SamplingParams())
    assert gen.finish_reason == "error" and "HTTP 400" in gen.error and len(srv.requests) == 1


def test_auth_failure_raises():
    with ScriptedServer(default=("status", 401)) as srv:
        llm = client(srv.url)
        with pytest.raises(LLMError, match=r"401.*OPENAI_API_KEY"):
            llm.generate([chat("x")], SamplingParams())


def test_connection_refused_fails_fast_naming_the_url():
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    port = sock.getsockname()[1]
    sock.close()  # nothing listens there now
    llm = client(f"http://127.0.0.1:{port}/v1", max_retries=5, retry_backoff=1.0)
    start = time.monotonic()
    with pytest.raises(LLMError, match=rf"cannot reach the LLM server at http://127\.0\.0\.1:{port}/v1"):
        llm.generate([chat(f"q{i}") for i in range(6)], SamplingParams())
    assert time.monotonic() - start < 5


def test_a_fatal_error_does_not_wait_for_slow_requests():
    with ScriptedServer(script=[("sleep", 3.0), ("status", 403)]) as srv:
        llm = client(srv.url, concurrency=2, timeout=10)
        start = time.monotonic()
        with pytest.raises(LLMError, match="403"):
            llm.generate([chat("slow"), chat("forbidden")], SamplingParams())
        assert time.monotonic() - start < 2
