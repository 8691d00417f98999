"""HTTP connections to one LLM server: kept alive between requests, each request held to two time limits.

Standard library only (``http.client``). A connection that answered a request
whole goes back to the server's idle list and carries the next request, so a
batch costs one TCP (and TLS) handshake per worker, not one per request.

The two limits:

- ``read_timeout``, the longest silence: every read of the socket waits at most
  this long (the socket's own timeout), so a server that hangs is noticed after
  that long, however long a whole answer may take;
- the deadline (``llm.timeout``), the whole request from connect to its last
  byte: a socket timeout restarts at every byte, so a server that sends one byte
  a second would never trip it; a :class:`Deadline` shuts the socket when the
  request's time is up, which ends whatever read is waiting on it.
"""

from __future__ import annotations

import contextlib
import http.client
import socket
import threading
import urllib.parse


class Connections:
    """The idle kept-alive connections to one server's URL; a worker takes one per request and gives it back."""

    def __init__(self, url: str):
        parts = urllib.parse.urlsplit(url)
        self.https = parts.scheme == "https"
        self.host, self.port = parts.hostname, parts.port
        self.path = parts.path or "/"
        self._idle: list[http.client.HTTPConnection] = []
        self._lock = threading.Lock()

    def take(self, read_timeout: float, fresh: bool = False) -> http.client.HTTPConnection:
        """An idle connection (open: it carried a request before), or unless there is none or ``fresh``, a new one."""
        if not fresh:
            with self._lock:
                conn = self._idle.pop() if self._idle else None
            if conn is not None:
                conn.timeout = read_timeout
                if conn.sock is not None:
                    conn.sock.settimeout(read_timeout)
                return conn
        cls = http.client.HTTPSConnection if self.https else http.client.HTTPConnection
        return cls(self.host, self.port, timeout=read_timeout)

    def give_back(self, conn: http.client.HTTPConnection, resp: http.client.HTTPResponse) -> None:
        """A connection whose reply was read to its end: kept for the next request unless the server closes it."""
        if resp.will_close or conn.sock is None:
            conn.close()
            return
        with self._lock:
            self._idle.append(conn)

    def close(self) -> None:
        with self._lock:
            idle, self._idle = self._idle, []
        for conn in idle:
            conn.close()


class Deadline:
    """Shuts ``conn``'s socket once ``seconds`` have passed, unless the request ended first (``with`` block)."""

    def __init__(self, conn: http.client.HTTPConnection, seconds: float):
        self.conn = conn
        self.expired = False
        self._lock = threading.Lock()
        self._timer = threading.Timer(seconds, self._expire)
        self._timer.daemon = True

    def _expire(self) -> None:
        with self._lock:
            self.expired = True
            sock = self.conn.sock
        if sock is not None:
            with contextlib.suppress(OSError):  # already closed
                sock.shutdown(socket.SHUT_RDWR)  # a blocked recv returns at once (end of stream)

    def connect(self) -> None:
        """Open the connection if it is not open, then shut it at once if the deadline passed meanwhile."""
        if self.conn.sock is None:
            self.conn.connect()  # bounded by the socket timeout (read_timeout)
        with self._lock:
            late = self.expired
        if late:
            self._expire()

    def __enter__(self) -> Deadline:
        self._timer.start()
        return self

    def __exit__(self, *exc) -> None:
        self._timer.cancel()
