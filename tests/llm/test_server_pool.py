"""llm.base_url as a list: one pool of OpenAI-compatible servers on 127.0.0.1 (spread, bounds, moving retries)."""

from __future__ import annotations

import json
import socket
import threading
import time

import pytest
from llm_fakes import chat
from llm_server import ScriptedServer
from support.paths import load_benchmark

from pipeline import schema
from pipeline.llm import LLMError, SamplingParams, make_llm
from pipeline.llm.config import problems, resolve
from pipeline.llm.openai_backend import OpenAIBackend, ServerPool
from pipeline.schema.check import unhashed

FAST = {"retry_backoff": 0.01, "retry_backoff_max": 0.05, "timeout": 5, "max_retries": 3}


DelayServer = load_benchmark(
    "served_pool"
).DelayServer  # the benchmark's fake server: answers after a delay, counts in-flight requests


def client(urls, **over):
    return make_llm({"backend": "openai", "model": "tiny", "base_url": urls, **FAST, **over})


def backend(urls, concurrency, per_server, **over):
    """The backend itself (make_llm builds the same from a config: test_the_factory_passes_the_per_server_bound)."""
    args = {**FAST, **over}
    return OpenAIBackend(
        "tiny",
        urls,
        None,
        concurrency,
        args["timeout"],
        args["max_retries"],
        args["retry_backoff"],
        args["retry_backoff_max"],
        concurrency_per_server=per_server,
        read_timeout=args["timeout"],
        stream=True,
    )


def closed_port_url() -> str:
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    port = sock.getsockname()[1]
    sock.close()  # nothing listens there now
    return f"http://127.0.0.1:{port}/v1"


def test_requests_alternate_over_two_servers_and_answers_keep_their_order():
    with ScriptedServer() as a, ScriptedServer() as b:
        llm = client([a.url, b.url], concurrency=1)
        gens = llm.generate([chat(f"q{i}") for i in range(10)], SamplingParams())
    assert [g.text for g in gens] == [f"echo: q{i}" for i in range(10)]
    # One at a time, ties go round the pool: each server takes every other request.
    assert len(a.requests) == 5 and len(b.requests) == 5
    assert [r["body"]["messages"][-1]["content"] for r in a.requests] == [f"q{i}" for i in range(0, 10, 2)]


def test_concurrency_per_server_bounds_each_server():
    with DelayServer(0.2) as a, DelayServer(0.2) as b:
        llm = backend([a.url, b.url], concurrency=16, per_server=3)
        gens = llm.generate([chat(f"q{i}") for i in range(12)], SamplingParams())
    assert all(g.finish_reason == "stop" for g in gens)
    assert a.peak == 3 and b.peak == 3  # reached, never passed, although 16 were allowed in all
    assert a.requests + b.requests == 12


def test_concurrency_is_the_whole_pools_and_spread_evenly():
    with DelayServer(0.2) as a, DelayServer(0.2) as b:
        llm = client([a.url, b.url], concurrency=4)
        llm.generate([chat(f"q{i}") for i in range(8)], SamplingParams())
    # 4 in flight in all, and the least busy server takes the next: never 3 on one.
    assert a.peak == 2 and b.peak == 2 and a.requests + b.requests == 8 and min(a.requests, b.requests) >= 2


def test_a_server_answering_500_hands_its_request_to_the_other_at_once():
    with ScriptedServer(default=("status", 500)) as bad, ScriptedServer() as good:
        llm = client([bad.url, good.url], concurrency=2, retry_backoff=5.0, retry_backoff_max=5.0)
        start = time.monotonic()
        gens = llm.generate([chat(f"q{i}") for i in range(6)], SamplingParams())
        took = time.monotonic() - start
    assert [g.text for g in gens] == [f"echo: q{i}" for i in range(6)]
    assert took < 2  # moving to a server that has not failed the request does not wait the 5 s backoff
    # It failed one request, then rested: the next requests went to the other server.
    assert len(bad.requests) == 1 and len(good.requests) == 6 and llm.usage.retries == 1


def test_a_timeout_on_one_server_is_retried_on_the_other():
    with ScriptedServer(default=("sleep", 3.0)) as slow, ScriptedServer() as good:
        llm = client([slow.url, good.url], concurrency=1, timeout=0.3, retry_backoff=5.0, retry_backoff_max=5.0)
        start = time.monotonic()
        [gen] = llm.generate([chat("x")], SamplingParams())
        took = time.monotonic() - start
    assert gen.text == "echo: x" and llm.usage.retries == 1 and len(slow.requests) == 1
    assert took < 2


def test_a_server_that_is_down_is_passed_over():
    with ScriptedServer() as good:
        llm = client([closed_port_url(), good.url], concurrency=2)
        gens = llm.generate([chat(f"q{i}") for i in range(5)], SamplingParams())
    assert [g.text for g in gens] == [f"echo: q{i}" for i in range(5)] and len(good.requests) == 5
    assert llm.usage.retries == 0  # a refused connection is not a retry of the request


def test_every_server_down_fails_fast_naming_each():
    down = [closed_port_url(), closed_port_url()]
    llm = client(down, max_retries=5, retry_backoff=1.0)
    start = time.monotonic()
    with pytest.raises(LLMError, match="cannot reach any of the 2 LLM servers") as err:
        llm.generate([chat(f"q{i}") for i in range(6)], SamplingParams())
    assert time.monotonic() - start < 5
    assert all(f"{u}/chat/completions: connection refused" in str(err.value) for u in down)


def test_every_server_failing_uses_the_retries_in_all_then_backs_off():
    with ScriptedServer(default=("status", 502)) as a, ScriptedServer(default=("status", 503)) as b:
        llm = client([a.url, b.url], concurrency=1, max_retries=3)
        [gen] = llm.generate([chat("x")], SamplingParams())
    # max_retries keeps its meaning: 3 extra tries in all, whichever servers they went to.
    assert gen.finish_reason == "error" and "gave up after 4 attempts" in gen.error
    assert len(a.requests) == 2 and len(b.requests) == 2 and llm.usage.retries == 3


def test_a_single_url_is_one_server_as_before():
    assert resolve({"backend": "openai", "model": "m", "base_url": "http://h:1"})["base_url"] == "http://h:1"
    with ScriptedServer(script=[("status", 500)]) as srv:
        llm = client(srv.url, concurrency=1)
        [gen] = llm.generate([chat("hi")], SamplingParams())
    assert len(llm.pool) == 1 and llm.url == f"{srv.url}/chat/completions"
    assert gen.text == "echo: hi" and len(srv.requests) == 2  # the retry went to the same (only) server
    llm = client(closed_port_url())
    with pytest.raises(LLMError, match=r"^cannot reach the LLM server at http://127\.0\.0\.1:\d+/v1/chat/completions"):
        llm.generate([chat("x")], SamplingParams())


def test_the_cache_and_the_recording_do_not_depend_on_the_server(tmp_path):
    chats = [chat(f"q{i}") for i in range(4)]
    with ScriptedServer() as a, ScriptedServer() as b:
        first = client([a.url, b.url], concurrency=2, cache_dir=str(tmp_path / "c"), record=str(tmp_path / "1.jsonl"))
        first.generate(chats, SamplingParams())
    assert a.requests and b.requests
    with ScriptedServer() as c:
        again = client(c.url, cache_dir=str(tmp_path / "c"), record=str(tmp_path / "2.jsonl"))
        gens = again.generate(chats, SamplingParams())
    assert c.requests == [] and [g.text for g in gens] == [f"echo: q{i}" for i in range(4)]  # all cache hits

    def keys(name):
        return [json.loads(line)["key"] for line in (tmp_path / name).read_text().splitlines()]

    assert keys("1.jsonl") == keys("2.jsonl")


def test_the_schema_takes_a_list_of_urls_and_a_speed_only_bound():
    base = {"backend": "openai", "model": "m"}
    assert problems({**base, "base_url": ["http://a:1/v1", "http://b:2"], "concurrency_per_server": 4}) == []
    assert "distinct" in problems({**base, "base_url": ["http://a:1", "http://a:1"]})[0]
    assert problems({**base, "base_url": []})[0].startswith("llm.base_url=[]: expected the server's URL")
    assert problems({**base, "concurrency_per_server": 0}) == [
        "llm.concurrency_per_server=0: expected a whole number >= 1 or null"
    ]
    speed = unhashed(resolve(base), schema.groups()["llm"])
    assert "concurrency_per_server" in speed and "base_url" not in speed
    with pytest.raises(LLMError, match="base_url"):
        client(["http://a:1", "a:2"])


def test_the_pool_waits_for_a_slot_rather_than_use_a_resting_server():
    pool = ServerPool(["http://a:1", "http://b:2"], per_server=1, rest=60)
    never = threading.Event()
    first = pool.acquire(set(), never)
    pool.release(first, ok=False)  # it failed: it rests
    other = pool.acquire(set(), never)
    assert other != first
    got = []
    waiter = threading.Thread(target=lambda: got.append(pool.acquire(set(), never)))
    waiter.start()
    waiter.join(0.3)
    assert got == []  # the up server is busy, the other rests: wait
    pool.release(other, ok=True)
    waiter.join(2)
    assert got == [other]
    pool.release(other, ok=True)
    pool.servers[other].rest_until = time.monotonic() + 60  # both rest now: a resting one is better than none
    assert pool.acquire(set(), never) is not None


def test_the_factory_passes_the_per_server_bound():
    from pipeline.llm import make_llm

    llm = make_llm(
        {
            "backend": "openai",
            "model": "tiny",
            "base_url": ["http://127.0.0.1:1/v1", "http://127.0.0.1:2/v1"],
            "concurrency": 8,
            "concurrency_per_server": 3,
            "timeout": 5,
        }
    )
    assert llm.pool.per_server == 3
