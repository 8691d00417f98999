"""A scripted OpenAI-compatible server on 127.0.0.1 for the openai backend's tests.

Each request takes the next step of the script; once the script is used up
every request gets the default step. Steps:
  ("ok", None)       a normal reply echoing the last user message
  ("ok", "text")     a normal reply with that text
  ("status", 500)    an HTTP error with that status
  ("sleep", 2.0)     no reply for that long (wakes early when the server stops)
  ("raw", b"...")    a 200 reply with exactly these bytes
"""

from __future__ import annotations

import json
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer


class ScriptedServer:
    def __init__(self, script=(), default=("ok", None)):
        self.script = list(script)
        self.default = default
        self.requests: list[dict] = []  # bodies (and headers) received, in order
        self.lock = threading.Lock()
        self.stopping = threading.Event()
        server = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args):  # keep test output clean
                pass

            def do_POST(self):
                body = json.loads(self.rfile.read(int(self.headers.get("Content-Length", 0))))
                with server.lock:
                    server.requests.append({"path": self.path, "body": body, "auth": self.headers.get("Authorization")})
                    step = server.script.pop(0) if server.script else server.default
                kind, arg = step
                try:
                    if kind == "sleep":
                        server.stopping.wait(arg)
                        return
                    if kind == "status":
                        self._send(arg, b'{"error": {"message": "scripted failure"}}')
                    elif kind == "raw":
                        self._send(200, arg)
                    else:
                        last_user = [m["content"] for m in body["messages"] if m["role"] == "user"][-1]
                        text = arg if arg is not None else f"echo: {last_user}"
                        reply = {
                            "id": "x",
                            "object": "chat.completion",
                            "model": body["model"],
                            "choices": [
                                {"index": 0, "message": {"role": "assistant", "content": text}, "finish_reason": "stop"}
                            ],
                            "usage": {"prompt_tokens": 7, "completion_tokens": len(text.split())},
                        }
                        self._send(200, json.dumps(reply).encode())
                except (BrokenPipeError, ConnectionResetError):
                    pass  # the client gave up (timeout): nothing to do

            def _send(self, status, data: bytes):
                self.send_response(status)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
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
