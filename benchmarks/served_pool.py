"""The openai backend against a pool of fake servers: requests per second against concurrency, one and two servers.

    python benchmarks/served_pool.py [--delay 0.05] [--requests 256] [--json PATH]

Each fake server is an OpenAI-compatible server of its own process (stdlib
http.server, a thread per request) that answers every chat completion after a
fixed delay, as a model server whose every answer takes that long. Against such
a server the most a client can reach is ``concurrency / delay`` requests per
second (the ideal, beside each figure): a figure near it means the client (its
threads, the pool's choice of server, urllib) is not the bottleneck; a figure
far under it at high concurrency is the client's (or this machine's) ceiling.

The client is ``make_llm`` with ``llm=openai``, ``base_url`` one URL or a list
of two, ``concurrency`` C and ``concurrency_per_server`` C / servers, so the two
sides have the same requests in flight in all. Each server counts the most
requests it had in flight at once: printed to show the bound held.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
CONCURRENCY = (1, 2, 4, 8, 16, 32)


class DelayServer:
    """An OpenAI-compatible server on 127.0.0.1 answering after ``delay`` seconds (or with HTTP ``status``);
    it counts requests and the most in flight at once. ``with DelayServer(0.05) as srv: srv.url``."""

    def __init__(self, delay: float = 0.0, status: int = 200, port: int = 0):
        self.delay, self.status = delay, status
        self.requests = 0
        self.in_flight = 0
        self.peak = 0  # the most requests in flight at once
        self.lock = threading.Lock()
        server = self

        class Handler(BaseHTTPRequestHandler):
            protocol_version = "HTTP/1.1"

            def log_message(self, *args):  # keep the output clean
                pass

            def do_POST(self):
                body = json.loads(self.rfile.read(int(self.headers.get("Content-Length", 0))))
                with server.lock:
                    server.requests += 1
                    server.in_flight += 1
                    server.peak = max(server.peak, server.in_flight)
                try:
                    time.sleep(server.delay)
                finally:
                    with server.lock:
                        server.in_flight -= 1
                if server.status != 200:
                    self._send(server.status, b'{"error": {"message": "fake failure"}}')
                    return
                text = f"answer from {server.url}"
                reply = {
                    "id": "x",
                    "object": "chat.completion",
                    "model": body.get("model"),
                    "choices": [
                        {"index": 0, "message": {"role": "assistant", "content": text}, "finish_reason": "stop"}
                    ],
                    "usage": {"prompt_tokens": 3, "completion_tokens": 3},
                }
                self._send(200, json.dumps(reply).encode())

            def _send(self, status: int, data: bytes):
                try:
                    self.send_response(status)
                    self.send_header("Content-Type", "application/json")
                    self.send_header("Content-Length", str(len(data)))
                    self.send_header("Connection", "close")
                    self.end_headers()
                    self.wfile.write(data)
                except (BrokenPipeError, ConnectionResetError):
                    pass  # the client gave up

        class Server(ThreadingHTTPServer):
            daemon_threads = True
            request_queue_size = 256  # the default 5 would drop connections of a burst (SYN retried after 1 s)

        self.httpd = Server(("127.0.0.1", port), Handler)
        self.url = f"http://127.0.0.1:{self.httpd.server_address[1]}/v1"
        self.thread = threading.Thread(target=self.httpd.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True)

    def __enter__(self):
        self.thread.start()
        return self

    def __exit__(self, *exc):
        self.httpd.shutdown()
        self.httpd.server_close()
        self.thread.join(timeout=5)


def serve(delay: float) -> None:
    """The child process: one DelayServer; prints its URL, then prints its peak in flight when stdin closes."""
    with DelayServer(delay) as srv:
        print(srv.url, flush=True)
        for _line in sys.stdin:  # "peak" asks for the most in flight since the last ask
            with srv.lock:
                print(srv.peak, srv.requests, flush=True)
                srv.peak = 0


class Child:
    """A DelayServer in a process of its own, so that the client's threads do not share its interpreter."""

    def __init__(self, delay: float):
        self.proc = subprocess.Popen(
            [sys.executable, __file__, "--serve", str(delay)], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
        )
        self.url = self.proc.stdout.readline().strip()

    def peak(self) -> tuple[int, int]:
        self.proc.stdin.write("peak\n")
        self.proc.stdin.flush()
        peak, requests = self.proc.stdout.readline().split()
        return int(peak), int(requests)

    def close(self) -> None:
        self.proc.stdin.close()
        self.proc.wait(timeout=10)


def measure(urls: list[str], concurrency: int, n: int) -> float:
    """Requests per second of one batch of ``n`` distinct chats through make_llm against these servers."""
    sys.path.insert(0, str(REPO))
    from pipeline.llm import SamplingParams, make_llm

    per_server = max(1, concurrency // len(urls))
    llm = make_llm(
        {
            "backend": "openai",
            "model": "fake",
            "base_url": urls if len(urls) > 1 else urls[0],
            "concurrency": concurrency,
            "concurrency_per_server": per_server,
            "timeout": 30,
        }
    )
    chats = [[{"role": "user", "content": f"q{i}"}] for i in range(n)]
    start = time.monotonic()
    gens = llm.generate(chats, SamplingParams(max_new_tokens=8))
    took = time.monotonic() - start
    bad = [g.error for g in gens if g.finish_reason == "error"]
    if bad:
        raise SystemExit(f"{len(bad)} requests failed: {bad[0]}")
    return n / took


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--delay", type=float, default=0.05, help="seconds each fake server takes per answer")
    ap.add_argument("--requests", type=int, default=256, help="requests per measurement (one batch)")
    ap.add_argument("--json", type=Path, help="also write the figures here")
    ap.add_argument("--serve", type=float, help=argparse.SUPPRESS)  # the child process of a fake server
    args = ap.parse_args(argv)
    if args.serve is not None:
        serve(args.serve)
        return 0
    children = [Child(args.delay), Child(args.delay)]
    rows = []
    try:
        for c in CONCURRENCY:
            row = {"concurrency": c, "ideal": c / args.delay}
            for name, pool in (("one", children[:1]), ("two", children)):
                n = max(args.requests, 4 * c)
                row[name] = measure([ch.url for ch in pool], c, n)
                row[f"{name}_peaks"] = [ch.peak()[0] for ch in pool]
            rows.append(row)
    finally:
        for ch in children:
            ch.close()
    print(
        f"fake servers answering after {args.delay * 1000:.0f} ms; {args.requests} requests (at least 4 x "
        f"concurrency) per cell; requests/s (the most in flight on each server)"
    )
    print(f"{'concurrency':>11} | {'ideal':>7} | {'one server':>18} | {'two servers (C/2 each)':>26}")
    for r in rows:
        one = f"{r['one']:7.1f} ({r['one_peaks'][0]})"
        two = f"{r['two']:7.1f} ({'+'.join(map(str, r['two_peaks']))})"
        print(f"{r['concurrency']:>11} | {r['ideal']:7.1f} | {one:>18} | {two:>26}")
    if args.json:
        args.json.write_text(json.dumps({"delay": args.delay, "requests": args.requests, "rows": rows}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
