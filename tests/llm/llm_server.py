"""A scripted OpenAI-compatible server on 127.0.0.1 for the openai backend's tests.

Each request takes the next step of the script; once the script is used up
every request gets the default step. Steps:
  ("ok", None)       a normal reply echoing the last user message
  ("ok", "text")     a normal reply with that text
  ("status", 500)    an HTTP error with that status
  ("sleep", 2.0)     no reply for that long (wakes early when the server stops)
  ("raw", b"...")    a 200 reply with exactly these bytes
  ("trickle", 0.1)   a normal reply sent one byte at a time, that many seconds apart
  ("cut", 2)         a streamed reply whose connection drops after that many events (no [DONE])

A normal reply is streamed (server-sent events, chunked, a piece a word, the
usage last when stream_options asks for it) when the request has "stream" and
the server ``streams``; otherwise one JSON body. Connections are kept alive
(HTTP/1.1); ``connections`` counts the ones clients opened. ``drop_idle``: the
server closes each connection after its reply without saying so (as a server
does whose keep-alive timeout passed), so the client's next use of it fails.
"""

from __future__ import annotations

import json
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer


def _reply(body: dict, text: str) -> dict:
    return {
        "id": "x",
        "object": "chat.completion",
        "model": body["model"],
        "choices": [{"index": 0, "message": {"role": "assistant", "content": text}, "finish_reason": "stop"}],
        "usage": {"prompt_tokens": 7, "completion_tokens": len(text.split())},
    }


def _events(body: dict, text: str) -> list[bytes]:
    """The reply as server-sent events: the role, a piece a word, the finish_reason, the usage if asked, [DONE]."""
    words = text.split(" ")
    pieces = [w if i == 0 else " " + w for i, w in enumerate(words)]
    chunk = {"id": "x", "object": "chat.completion.chunk", "model": body["model"]}
    deltas = [{"role": "assistant", "content": ""}] + [{"content": p} for p in pieces]
    events = [dict(chunk, choices=[{"index": 0, "delta": d, "finish_reason": None}]) for d in deltas]
    events.append(dict(chunk, choices=[{"index": 0, "delta": {}, "finish_reason": "stop"}]))
    if (body.get("stream_options") or {}).get("include_usage"):
        events.append(dict(chunk, choices=[], usage=_reply(body, text)["usage"]))
    return [f"data: {json.dumps(e)}\n\n".encode() for e in events] + [b"data: [DONE]\n\n"]


class _Handler(BaseHTTPRequestHandler):
    protocol_version = "HTTP/1.1"  # keep-alive

    @property
    def scripted(self) -> ScriptedServer:
        return self.server.scripted

    def log_message(self, *args):  # keep test output clean
        pass

    def setup(self):
        super().setup()
        with self.scripted.lock:
            self.scripted.connections += 1

    def do_POST(self):
        body = json.loads(self.rfile.read(int(self.headers.get("Content-Length", 0))))
        with self.scripted.lock:
            self.scripted.requests.append({"path": self.path, "body": body, "auth": self.headers.get("Authorization")})
            step = self.scripted.script.pop(0) if self.scripted.script else self.scripted.default
        kind, arg = step
        try:
            if kind == "sleep":
                self.scripted.stopping.wait(arg)
                return
            if kind == "status":
                self._send(arg, b'{"error": {"message": "scripted failure"}}')
            elif kind == "raw":
                self._send(200, arg)
            else:
                last_user = [m["content"] for m in body["messages"] if m["role"] == "user"][-1]
                text = arg if kind == "ok" and arg is not None else f"echo: {last_user}"
                if body.get("stream") and self.scripted.streams:
                    self._stream(_events(body, text), kind, arg)
                elif kind == "trickle":
                    self._trickle(json.dumps(_reply(body, text)).encode(), arg)
                else:
                    self._send(200, json.dumps(_reply(body, text)).encode())
        except (BrokenPipeError, ConnectionResetError):
            pass  # the client gave up (timeout): nothing to do
        if self.scripted.drop_idle:
            self.close_connection = True

    def _stream(self, events: list[bytes], kind, arg):
        if kind == "cut":
            events = events[:arg]
        head = b"HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nTransfer-Encoding: chunked\r\n\r\n"
        data = head + b"".join(b"%x\r\n%s\r\n" % (len(e), e) for e in events)
        if kind == "cut":
            self.wfile.write(data)
            self.close_connection = True
            return
        data += b"0\r\n\r\n"
        if kind == "trickle":
            self._trickle(data, arg, head=False)
        else:
            self.wfile.write(data)

    def _trickle(self, data: bytes, pause: float, head: bool = True):
        if head:  # a whole JSON reply, headers and all
            data = b"HTTP/1.1 200 OK\r\nContent-Type: application/json\r\nContent-Length: %d\r\n\r\n%s" % (
                len(data),
                data,
            )
        for i in range(len(data)):
            if self.scripted.stopping.wait(pause):
                return
            self.wfile.write(data[i : i + 1])
            self.wfile.flush()

    def _send(self, status, data: bytes):
        self.send_response(status)
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(data)))
        self.end_headers()
        self.wfile.write(data)


class ScriptedServer:
    def __init__(self, script=(), default=("ok", None), streams=True, drop_idle=False):
        self.script = list(script)
        self.default = default
        self.streams, self.drop_idle = streams, drop_idle
        self.connections = 0
        self.requests: list[dict] = []  # bodies (and headers) received, in order
        self.lock = threading.Lock()
        self.stopping = threading.Event()
        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), _Handler)
        self.httpd.scripted = self
        self.httpd.daemon_threads = True
        self.url = f"http://127.0.0.1:{self.httpd.server_address[1]}/v1"
        self.thread = threading.Thread(target=self.httpd.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True)

    def __enter__(self):
        self.thread.start()
        return self

    def __exit__(self, *exc):
        self.stopping.set()
        self.httpd.shutdown()
        self.httpd.server_close()
        self.thread.join(timeout=5)
