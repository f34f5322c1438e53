"""Shared helpers of the tests/test_models_*.py files (no tests here).

- ``FakeOpenAI``: a real HTTP server on 127.0.0.1 (a thread) that speaks just enough of
  the OpenAI chat-completions protocol; each request consumes one scripted behaviour
  (a JSON answer, garbage, an HTTP error, a hang), and every request body is recorded;
- ``SilentServer``: a port that accepts connections and never answers;
- ``tiny_scene``: a scene of real PNG frames looking at a known box;
- small evidence objects (plan, cards, context) for the selector and judge.
"""

from __future__ import annotations

import json
import socket
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image

from finder import state as S
from finder.geometry import camera_pose_look_at
from finder.models.openai_backend import _DOWN
from finder.scene.model import Frame, Intrinsics, Room, Scene

BOX_MIN, BOX_MAX = (-0.2, -0.2, 0.6), (0.2, 0.2, 1.0)  # the object every tiny_scene frame looks at


def completion(content: str, finish: str = "stop") -> dict:
    return {"id": "x", "object": "chat.completion", "created": 0, "model": "fake",
            "choices": [{"index": 0, "finish_reason": finish,
                         "message": {"role": "assistant", "content": content}}],
            "usage": {"prompt_tokens": 11, "completion_tokens": 7, "total_tokens": 18}}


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
                    return self._send(b["status"], json.dumps(b.get("body", {"error": {"message": "boom"}})).encode(),
                                      headers=b.get("headers", {}))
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


def tiny_scene(tmp: Path, n: int = 3, size=(64, 48)) -> Scene:
    """``n`` frames on a circle of radius 2 m, all looking at the box BOX_MIN..BOX_MAX."""
    w, h = size
    K = Intrinsics.from_fov(w, h, 70)
    frames = []
    for i in range(n):
        a = 2 * np.pi * i / n
        pose = camera_pose_look_at((2 * np.cos(a), 2 * np.sin(a), 1.2), (0, 0, 0.8))
        rgb = np.full((h, w, 3), 40 + 30 * i, np.uint8)
        cp, dp = tmp / f"c{i}.png", tmp / f"d{i}.png"
        Image.fromarray(rgb).save(cp)
        Image.fromarray(np.full((h, w), 2000, np.uint16)).save(dp)
        frames.append(Frame(index=i, color_path=cp, depth_path=dp, pose=pose, room="kitchen_1", floor=0))
    rooms = [Room(name="kitchen_1", category="kitchen", box=(-3, -3, 3, 3)),
             Room(name="bedroom_1", category="bedroom", box=(3, -3, 6, 3))]
    return Scene(name="tiny", root=tmp, frames=frames, color_intrinsics=K, depth_intrinsics=K, depth_scale=1000.0,
                 rooms=rooms)


def mug_plan() -> S.SearchPlan:
    return S.SearchPlan(
        primary=S.TargetSpec(name="mug", role="primary", phrases=["mug", "coffee cup"],
                             attributes=S.TargetAttributes(color="red")),
        supports=[S.TargetSpec(name="table", role="support", phrases=["table", "dining table"],
                               relation=S.RelationSpec(type="on", reference="table"),
                               support_policy=S.SupportPolicy(semantic_type="anchor", execution_mode="global",
                                                              expected_value=0.8))])


def card(key: str, label="mug", score=0.8, views=(0, 1, 2), centroid=(0.0, 0.0, 0.8)) -> S.EvidenceCard:
    return S.EvidenceCard(candidate_key=key, label=label, centroid=centroid, size=(0.4, 0.4, 0.4), height=0.6,
                          color_name="red", detection_score=score, label_similarity=score, n_views=len(views),
                          views=list(views), rank_score=score,
                          room_binding=S.RoomBinding(room="kitchen_1", floor=0, in_hard_scope=None),
                          support_relations=[S.SupportRelationEvidence(support_target="table", relation="on",
                                                                       satisfied=True, distance=0.01)])


def candidate(key: str, views=(0, 1, 2)) -> S.Candidate:
    return S.Candidate(key=key, target="mug", role="primary", label="mug", centroid=(0.0, 0.0, 0.8),
                       bbox_min=BOX_MIN, bbox_max=BOX_MAX, n_points=100, n_views=len(views), score=0.8,
                       frame_indices=list(views), representative_views=list(views))


def context(keys=("mug-0", "mug-1"), loop_index=0) -> S.LoopContext:
    cards = [card(k, score=0.9 - 0.2 * i, centroid=(0.0, 0.0, 0.8) if i == 0 else (1.0, 1.0, 0.8))
             for i, k in enumerate(keys)]
    return S.LoopContext(loop_index=loop_index, query="the red mug on the table", primary="mug", cards=cards,
                         support_detection_summary={"table": 1}, room_info=["kitchen_1: floor 0"])
