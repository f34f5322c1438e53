"""A scripted OpenAI-compatible server and friends, for the model-stage tests (no tests here).

- ``FakeOpenAI``: a real HTTP server on 127.0.0.1 (a thread) that speaks just enough of
  the OpenAI chat-completions protocol; each request consumes one scripted behaviour
  (a JSON answer, garbage, an HTTP error, a hang), and every request body is recorded;
- ``SilentServer``: a port that accepts connections and never answers;
- ``closed_port``: a port nothing listens on; ``opts``: backend options for a local endpoint.
"""

from __future__ import annotations

import json
import socket
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

from finder.models.openai_backend import _DOWN


def completion(content: str, finish: str = "stop") -> dict:
    return {
        "id": "x",
        "object": "chat.completion",
        "created": 0,
        "model": "fake",
        "choices": [{"index": 0, "finish_reason": finish, "message": {"role": "assistant", "content": content}}],
        "usage": {"prompt_tokens": 11, "completion_tokens": 7, "total_tokens": 18},
    }


class FakeOpenAI:
    """Scripted OpenAI-compatible endpoint. Behaviours (one per request, the last repeats):

    ``{"json": obj}`` | ``{"text": str}`` | ``{"status": code, "body": obj, "headers": {...}}``
    | ``{"raw": bytes, "ctype": "text/html"}`` (a 200 with that body, not a chat completion)
    | ``{"hang": seconds}`` | a callable(body) -> behaviour.
    A new server forgets that an earlier one at its address was marked down (``_DOWN``).
    """

    def __init__(self, script: list[Any]):
        self.script = list(script)
        self.requests: list[dict] = []
        fake = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *a):  # keep pytest output clean
                pass

            def do_POST(self):
                body = json.loads(self.rfile.read(int(self.headers.get("content-length", 0))) or b"{}")
                fake.requests.append(body)
                b = fake.script.pop(0) if len(fake.script) > 1 else fake.script[0]
                if callable(b):
                    b = b(body)
                if "hang" in b:
                    time.sleep(b["hang"])
                    b = {"json": {}}
                if "raw" in b:
                    return self._send(200, b["raw"], b.get("ctype", "text/html"))
                if "status" in b:
                    return self._send(
                        b["status"],
                        json.dumps(b.get("body", {"error": {"message": "boom"}})).encode(),
                        headers=b.get("headers", {}),
                    )
                content = b["text"] if "text" in b else json.dumps(b["json"])
                return self._send(200, json.dumps(completion(content, b.get("finish", "stop"))).encode())

            def _send(self, code, data, ctype="application/json", headers=None):
                try:
                    self.send_response(code)
                    self.send_header("content-type", ctype)
                    self.send_header("content-length", str(len(data)))
                    for k, v in (headers or {}).items():
                        self.send_header(k, v)
                    self.end_headers()
                    self.wfile.write(data)
                except (BrokenPipeError, ConnectionResetError):  # the client timed out first
                    pass

        self.server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.server.daemon_threads = True
        self.thread = threading.Thread(target=self.server.serve_forever, args=(0.02,), daemon=True)
        self.thread.start()
        _DOWN.pop(self.url, None)

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.server.server_address[1]}/v1"

    def close(self) -> None:
        self.server.shutdown()
        self.server.server_close()

    def __enter__(self):
        return self

    def __exit__(self, *a):
        self.close()


class SilentServer:
    """A port that accepts connections (the kernel's backlog) and never answers: a stuck server."""

    def __init__(self):
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(16)
        self.url = f"http://127.0.0.1:{self.sock.getsockname()[1]}/v1"
        _DOWN.pop(self.url, None)

    def __enter__(self):
        return self

    def __exit__(self, *a):
        self.sock.close()


def closed_port() -> int:
    """A port nothing listens on (bound, then released)."""
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def opts(url: str, **kw) -> dict:
    """Backend options for a local endpoint: no waiting between retries in tests."""
    return {"model": "fake", "base_url": url, "timeout": 5.0, "max_retries": 0, "backoff": 0.0, **kw}
