"""OpenAI-compatible backend: POST /v1/chat/completions to any such server.

Works with vLLM's and SGLang's servers, llama.cpp, Ollama and hosted APIs.
Standard library only (http.client + a thread pool), so no client package is
needed. ``base_url`` is what an OpenAI client takes (``http://host:8000/v1``);
a bare ``http://host:8000`` gets ``/v1`` added.

Each server's connections are kept alive and reused (pipeline/llm/connections.py).
With ``stream`` (the default) the answer comes as server-sent events
(pipeline/llm/chat_reply.py), so ``read_timeout``, the longest silence, can be
short however long an answer takes; ``timeout`` is the whole request's
deadline. A server that ignores ``stream`` and answers one JSON body works too
(its silence lasts the whole generation, so ``read_timeout`` must cover that).

``base_url`` may also be a list: several servers of one model (vLLM replicas)
are then one pool (:class:`ServerPool`). Each request goes to the server with
the fewest requests in flight (ties in turn), never more than
``concurrency_per_server`` at once on one server, ``concurrency`` in all. Which
server answered is not part of any request key, so caches and recordings are
the same whichever one did.

What can go wrong, and what happens:

- the server cannot be reached (connection refused, unknown host): in a pool,
  the request moves to another server at once and that server rests (new
  requests avoid it for a while); when no server answers, one quick second
  try of each, then ``LLMError`` naming the URLs, for the whole batch: every
  request would fail the same way, so failing fast beats a batch of errors;
- 401/403 (key) or 404 (wrong URL or model): ``LLMError``, a configuration to fix;
- 408, 429, 5xx, timeouts (a silence past ``read_timeout``, a request past
  its deadline ``timeout``), dropped connections, a stream cut short or an
  ``error`` event in it: retried up to ``max_retries`` times
  in all. In a pool the retry goes at once to a server that has not failed
  this request yet (the one that failed rests); once every server has, or
  with one server, after exponential backoff (``retry_backoff * 2**n``,
  longer when the server's Retry-After asks for it, never over
  ``retry_backoff_max``). Past ``max_retries`` that one request is a
  ``Generation`` with finish_reason "error";
- other 4xx (say, a prompt longer than the context) and malformed replies (not
  JSON, no choices): an error ``Generation`` at once, no retry.
"""

from __future__ import annotations

import errno
import http.client
import json
import os
import socket
import threading
import time
import urllib.parse
from collections.abc import Sequence
from concurrent.futures import FIRST_EXCEPTION, ThreadPoolExecutor, wait

from pipeline.errors import LLMError
from pipeline.llm.base import Backend
from pipeline.llm.chat_reply import StreamCut, StreamError, parse_reply, parse_stream, snippet
from pipeline.llm.connections import Connections, Deadline
from pipeline.llm.types import Generation
from pipeline.llm.usage import Usage

_DROPPED = (
    ConnectionResetError,
    ConnectionAbortedError,
    BrokenPipeError,
    http.client.RemoteDisconnected,
    http.client.IncompleteRead,
)


def chat_url(base_url: str) -> str:
    parts = urllib.parse.urlsplit(base_url.rstrip("/"))
    if parts.scheme not in ("http", "https") or not parts.netloc:
        raise LLMError(f"llm.base_url={base_url!r}: expected http(s)://host[:port][/v1]")
    path = parts.path if parts.path else "/v1"
    return urllib.parse.urlunsplit((parts.scheme, parts.netloc, path + "/chat/completions", "", ""))


class _Retry(Exception):
    """A failure worth another try; carries the message and an optional server-given delay."""

    def __init__(self, message: str, delay: float | None = None):
        super().__init__(message)
        self.delay = delay


class _Final(Exception):
    """A failure of this one request that another try would not fix."""


class _Unreachable(Exception):
    """No server answers at the URL."""


class _Stale(Exception):
    """A kept-alive connection was closed by the server before this request's reply began: not a failure."""


def _retry_after(headers) -> float | None:
    try:
        return max(0.0, float(headers.get("Retry-After")))
    except (TypeError, ValueError, AttributeError):
        return None


def base_urls(base_url) -> list[str]:
    """``llm.base_url`` as a list: one text is one server, a list is a pool of them."""
    urls = [base_url] if isinstance(base_url, str) else list(base_url) if isinstance(base_url, Sequence) else None
    if not urls or not all(isinstance(u, str) for u in urls):
        raise LLMError(f"llm.base_url={base_url!r}: expected a URL or a non-empty list of URLs")
    return urls


# How long new requests avoid a server that just failed one (refused, 5xx, timed out), while another is up: a dead
# replica then costs a few quick failures, not one per request, and a restarted one is asked again soon.
REST_SECONDS = 5.0


class Server:
    """One server of a pool: its chat URL, its requests in flight, until when it rests, how many answers it gave."""

    def __init__(self, base_url: str):
        self.url = chat_url(base_url)
        self.connections = Connections(self.url)
        self.in_flight = 0
        self.rest_until = 0.0
        self.answered = 0


class ServerPool:
    """Which server each attempt goes to, with at most ``per_server`` (None: no bound) in flight on each.

    An attempt goes to the server with the fewest requests in flight among those
    that have not failed this request (``avoid``) and are not resting; ties go
    round the pool in turn, so even one request at a time alternates. It waits
    for a free slot rather than use a resting server, unless every candidate rests.
    """

    def __init__(self, base_url, per_server: int | None = None, rest: float = REST_SECONDS):
        self.servers = [Server(u) for u in base_urls(base_url)]
        dupes = sorted({s.url for s in self.servers if [t.url for t in self.servers].count(s.url) > 1})
        if dupes:
            raise LLMError(f"llm.base_url lists {', '.join(dupes)} more than once")
        self.per_server, self.rest = per_server, rest
        self._cond = threading.Condition()
        self._next = 0  # where the round of ties starts

    def __len__(self) -> int:
        return len(self.servers)

    def capacity(self) -> int | None:
        """The most requests the pool takes at once (None: no bound of its own)."""
        return None if self.per_server is None else self.per_server * len(self.servers)

    def acquire(self, avoid: set[int], abort: threading.Event) -> int | None:
        """A server's index for one attempt, once it has a free slot; None when the batch was aborted meanwhile."""
        with self._cond:
            while not abort.is_set():
                i = self._pick(avoid)
                if i is not None:
                    self.servers[i].in_flight += 1
                    return i
                self._cond.wait(0.1)  # woken by release(); the timeout notices an abort
            return None

    def _pick(self, avoid: set[int]) -> int | None:
        n, now = len(self.servers), time.monotonic()
        candidates = [i for i in range(n) if i not in avoid] or list(range(n))
        candidates = [i for i in candidates if self.servers[i].rest_until <= now] or candidates
        free = [i for i in candidates if self.per_server is None or self.servers[i].in_flight < self.per_server]
        if not free:
            return None
        best = min(free, key=lambda i: (self.servers[i].in_flight, (i - self._next) % n))
        self._next = (best + 1) % n
        return best

    def release(self, i: int, ok: bool) -> None:
        """The attempt on server ``i`` is over; ``ok``: it answered (a resting server is up again), else it rests."""
        with self._cond:
            server = self.servers[i]
            server.in_flight -= 1
            if ok:
                server.answered += 1
                server.rest_until = 0.0
            else:
                server.rest_until = time.monotonic() + self.rest
            self._cond.notify_all()


class OpenAIBackend(Backend):
    backend = "openai"

    def __init__(
        self,
        model: str,
        base_url: str | list[str],
        api_key_env: str | None,
        concurrency: int,
        timeout: float,
        max_retries: int,
        retry_backoff: float,
        retry_backoff_max: float,
        usage: Usage | None = None,
        chat_template_kwargs: dict | None = None,
        concurrency_per_server: int | None = None,
        *,
        read_timeout: float,
        stream: bool,
    ):
        super().__init__(str(model), usage, chat_template_kwargs)
        self.pool = ServerPool(base_url, concurrency_per_server)
        self.url = self.pool.servers[0].url  # the one server's, when there is one
        self.api_key_env = api_key_env
        self.api_key = os.environ.get(api_key_env) if api_key_env else None  # unset is fine for local servers
        self.concurrency, self.timeout, self.max_retries = concurrency, timeout, max_retries
        self.read_timeout, self.stream = min(read_timeout, timeout), stream  # no silence outlasts the deadline
        self.retry_backoff, self.retry_backoff_max = retry_backoff, retry_backoff_max

    def _generate(self, chats, params, seeds):
        # More threads than the pool has slots would only wait for one.
        workers = min(self.concurrency, len(chats), self.pool.capacity() or self.concurrency)
        pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="llm-openai")
        abort = threading.Event()  # set when the batch has failed: requests still in flight stop retrying
        futures = [pool.submit(self._one, chat, params, seed, abort) for chat, seed in zip(chats, seeds, strict=False)]
        try:
            # Return at the first exception (unreachable server, bad key), not after the slowest request.
            done, _ = wait(futures, return_when=FIRST_EXCEPTION)
            for f in futures:
                if f in done and f.exception() is not None:
                    raise f.exception()
            return [f.result() for f in futures]
        except BaseException:
            # Unreachable server, bad key, Ctrl-C: drop what has not started; running requests end by their timeout.
            abort.set()
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        finally:
            pool.shutdown(wait=False)

    def _body(self, chat, params, seed) -> bytes:
        body = {
            "model": self.model,
            "messages": chat,
            "temperature": params.temperature,
            "top_p": params.top_p,
            "max_tokens": params.max_new_tokens,
            "seed": seed,
        }
        if params.stop:
            body["stop"] = list(params.stop)
        # Not in OpenAI's own API, but in vLLM's and SGLang's servers (the ones that serve Qwen3 locally): sent only
        # when set, so that a plain OpenAI-compatible server never sees them.
        if params.top_k > 0:
            body["top_k"] = params.top_k
        if params.min_p > 0:
            body["min_p"] = params.min_p
        if self.chat_template_kwargs:
            body["chat_template_kwargs"] = self.chat_template_kwargs
        if self.stream:  # how the answer travels, not what it is: in no request key
            body["stream"] = True
            body["stream_options"] = {"include_usage": True}
        return json.dumps(body).encode("utf-8")

    def _one(self, chat, params, seed, abort: threading.Event) -> Generation:
        data = self._body(chat, params, seed)
        accept = "text/event-stream, application/json" if self.stream else "application/json"
        headers = {"Content-Type": "application/json", "Accept": accept}
        if self.api_key:
            headers["Authorization"] = f"Bearer {self.api_key}"
        servers = self.pool.servers
        failures = 0  # retryable failures, on any server: at most max_retries of them are retried
        pauses = 0  # backoff waits so far: the n-th waits retry_backoff * 2**n
        tried: set[int] = set()  # servers that failed this request since the last pause
        refused: dict[int, str] = {}  # server -> why it could not be reached, for servers that refused twice
        refusals: dict[int, int] = {}
        while True:
            i = self.pool.acquire(tried, abort)
            if i is None:
                return Generation.failed("abandoned: the batch failed")
            url, ok = servers[i].url, False
            try:
                gen = self._post(servers[i], data, headers, params.stop)
                ok = True
                # Name the server in every failure: the stage's message is often all a user reads.
                return gen if gen.finish_reason != "error" else Generation.failed(f"{url}: {gen.error}")
            except _Unreachable as exc:
                refusals[i] = refusals.get(i, 0) + 1
                if refusals[i] > 1:  # one quick second try (a server just starting), then it counts as down
                    refused[i] = str(exc)
                if len(refused) == len(servers):  # none can be reached: fail the batch fast
                    raise LLMError(self._unreachable(refused)) from None
                pause, backoff = 0.2, False
            except _Final as exc:
                ok = True  # the server answered: the request is at fault, not the server
                return Generation.failed(f"{url}: {exc}")
            except _Retry as exc:
                failures += 1
                if failures > self.max_retries:
                    return Generation.failed(
                        f"{url}: {exc} (gave up after {failures} attempts; "
                        f"llm.timeout={self.timeout}, llm.read_timeout={self.read_timeout}, "
                        f"llm.max_retries={self.max_retries})"
                    )
                self.usage.add(retries=1)
                pause = self.retry_backoff * 2**pauses
                if exc.delay is not None:  # the server's Retry-After, when it asks for longer
                    pause = max(pause, exc.delay)
                pause, backoff = min(pause, self.retry_backoff_max), True
            finally:
                self.pool.release(i, ok)
            tried.add(i)
            if len(tried) == len(servers):  # every server failed it: wait before asking again (one server: always)
                tried.clear()
                pauses += backoff  # only backoff waits double the next one
                abort.wait(pause)
            # else: another server that has not failed this request takes it at once

    def _unreachable(self, refused: dict[int, str]) -> str:
        if len(self.pool) == 1:
            return f"cannot reach the LLM server at {self.url} ({refused[0]}): start it or fix llm.base_url"
        why = "; ".join(f"{self.pool.servers[i].url}: {refused[i]}" for i in sorted(refused))
        return f"cannot reach any of the {len(self.pool)} LLM servers ({why}): start them or fix llm.base_url"

    def _post(self, server: Server, data: bytes, headers: dict, stop: tuple[str, ...]) -> Generation:
        """One attempt on one server: its answer, or one of _Retry / _Final / _Unreachable / LLMError."""
        conns = server.connections
        try:
            return self._exchange(server, conns.take(self.read_timeout), data, headers, stop)
        except _Stale:  # a kept-alive connection the server closed while it was idle: once more on a new one
            return self._exchange(server, conns.take(self.read_timeout, fresh=True), data, headers, stop)

    def _exchange(self, server: Server, conn, data: bytes, headers: dict, stop: tuple[str, ...]) -> Generation:
        reused, answered = conn.sock is not None, False  # an open connection is a kept-alive one
        with Deadline(conn, self.timeout) as deadline:
            try:
                deadline.connect()
                conn.request("POST", server.connections.path, body=data, headers=headers)
                resp = conn.getresponse()
                answered = True
                gen = self._read(server.url, resp, stop)
                server.connections.give_back(conn, resp)
                return gen
            except (_Retry, _Final, LLMError):
                conn.close()
                raise
            except Exception as exc:
                conn.close()
                if deadline.expired:
                    raise _Retry(f"timed out: no whole answer within llm.timeout={self.timeout}s") from None
                if reused and not answered and isinstance(exc, _DROPPED):
                    raise _Stale from None
                raise self._failure(server.url, exc) from None

    def _read(self, url: str, resp: http.client.HTTPResponse, stop: tuple[str, ...]) -> Generation:
        if resp.status != 200:
            text = snippet(resp.read() or b"")
            self._status(url, resp.status, text, resp.headers)
        if "text/event-stream" not in (resp.getheader("Content-Type") or ""):
            return parse_reply(resp.read(), stop)  # a server that does not stream (or was not asked to)
        try:
            gen = parse_stream(iter(resp.readline, b""), stop)
        except StreamCut as exc:
            raise _Retry(str(exc)) from None
        except StreamError as exc:
            if exc.status is not None and 400 <= exc.status < 500 and exc.status not in (408, 429):
                raise _Final(str(exc)) from None
            raise _Retry(str(exc)) from None
        resp.read()  # what follows [DONE] (the chunked body's end), so the connection can carry the next request
        return gen

    def _status(self, url: str, status: int, text: str, headers) -> None:
        """A reply that is not 200: raise what it means."""
        if status in (401, 403):
            key = f"${self.api_key_env}" if self.api_key_env else "the API key"
            raise LLMError(f"{url} refused the request (HTTP {status}): check {key}")
        if status == 404:
            raise LLMError(f"{url} answered HTTP 404 ({text[:100]}): check llm.base_url and llm.model={self.model}")
        if status in (408, 429) or status >= 500:
            raise _Retry(f"HTTP {status}: {text[:100]}", _retry_after(headers))
        raise _Final(f"HTTP {status}: {text}")

    def _failure(self, url: str, exc: Exception) -> Exception:
        """What a failed exchange (no deadline passed) means: _Retry, _Unreachable, _Final or LLMError."""
        if isinstance(exc, TimeoutError):  # socket.timeout is TimeoutError
            return _Retry(f"timed out: the server was silent for llm.read_timeout={self.read_timeout}s")
        if isinstance(exc, ConnectionRefusedError):
            return _Unreachable("connection refused")
        if isinstance(exc, _DROPPED):
            return _Retry(f"connection dropped ({type(exc).__name__})")
        if isinstance(exc, socket.gaierror):
            return _Unreachable(f"unknown host: {exc}")
        if isinstance(exc, OSError) and exc.errno in (errno.EHOSTUNREACH, errno.ENETUNREACH):
            return _Unreachable(f"no route to the host: {exc}")  # a node of a pool lost
        if isinstance(exc, http.client.HTTPException):  # not HTTP at all (a bad status line, a header too long)
            return _Final(f"malformed reply ({type(exc).__name__}: {snippet(str(exc), 100)})")
        if isinstance(exc, OSError):
            return LLMError(f"cannot reach the LLM server at {url}: {exc}")
        return exc

    def close(self) -> None:
        """Close the kept-alive connections (they also close when the backend is garbage)."""
        for server in self.pool.servers:
            server.connections.close()
