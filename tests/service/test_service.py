"""``finder serve`` through HTTP against live uvicorn servers on 127.0.0.1 (threads, and one
``finder serve`` subprocess): find -> poll -> found, cancel, queue full, deadline, bad input with
the field at fault, unknown scenes, path traversal, bearer auth, sessions, the body limit, the
report, and a bounded schemathesis fuzz of /openapi.json (no 500, nothing opened outside the
data root)."""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
from contextlib import contextmanager
from pathlib import Path

import pytest

fastapi = pytest.importorskip("fastapi")
uvicorn = pytest.importorskip("uvicorn")
httpx = pytest.importorskip("httpx")

from finder.find_cli import demo_scene_path  # noqa: E402
from finder.service.app import create_app  # noqa: E402
from finder.service.models import ServiceSettings  # noqa: E402
from support.fake_openai import closed_port  # noqa: E402
from support.signals import interruptible  # noqa: E402

DEMO = demo_scene_path()
TOWEL = {"scene": "demo", "query": "the towel in the bathroom"}
ELEPHANT = {"scene": "demo", "query": "the purple elephant"}  # not in the scene: 3 loops, not_found
FINDER = str(Path(sys.executable).with_name("finder"))


@pytest.fixture(scope="module")
def tree(tmp_path_factory):
    """tmp/root: demo (a copy), outside_link -> the package's demo folder (outside the root),
    empty (no scene); tmp/outside: a secret file next to the root."""
    base = tmp_path_factory.mktemp("service")
    root = base / "root"
    root.mkdir()
    shutil.copytree(DEMO, root / "demo")
    (root / "outside_link").symlink_to(DEMO, target_is_directory=True)
    (root / "empty").mkdir()
    (base / "outside").mkdir()
    (base / "outside" / "secret.txt").write_text("secret")
    return base


class Live:
    def __init__(self, app, port: int):
        self.app, self.port = app, port
        self.url = f"http://127.0.0.1:{port}"
        self.client = httpx.Client(base_url=self.url, timeout=10)

    def find(self, body: dict, **kw) -> str:
        r = self.client.post("/v1/find", json=body, **kw)
        assert r.status_code == 202, r.text
        return r.json()["id"]

    def wait(self, job_id: str, until=("found", "not_found", "error", "cancelled"), timeout: float = 15, **kw):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            view = self.client.get(f"/v1/jobs/{job_id}", **kw).json()
            if view["status"] in until:
                return view
            time.sleep(0.02)
        raise AssertionError(f"job {job_id} still {view['status']} after {timeout} s")


@contextmanager
def live(root: Path, finder_factory=None, **settings):
    app = create_app(ServiceSettings(data_root=root, **settings), finder_factory=finder_factory)
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    server = uvicorn.Server(uvicorn.Config(app, log_level="warning", lifespan="on"))
    thread = threading.Thread(target=server.run, kwargs={"sockets": [sock]}, daemon=True)
    thread.start()
    end = time.monotonic() + 10
    while not server.started and time.monotonic() < end:
        time.sleep(0.01)
    assert server.started, "uvicorn did not start"
    srv = Live(app, sock.getsockname()[1])
    try:
        yield srv
    finally:
        srv.client.close()
        server.should_exit = True
        thread.join(10)
        sock.close()


class SlowPlanner:
    """Wraps a planner: each loop's plan takes ``delay`` seconds (so jobs can be cancelled)."""

    def __init__(self, inner, delay: float):
        self.inner, self.delay = inner, delay

    def plan(self, *args, **kw):
        time.sleep(self.delay)
        return self.inner.plan(*args, **kw)

    def __getattr__(self, name):
        return getattr(self.inner, name)


def slow_factory(delay: float):
    from finder.api import Finder

    def make(config):
        f = Finder(config)
        f.stages.planner = SlowPlanner(f.stages.planner, delay)
        return f

    return make


@pytest.fixture(scope="module")
def srv(tree):
    with live(tree / "root") as s:
        yield s


def err(r, status: int, field: str | None = "?"):
    assert r.status_code == status, (r.status_code, r.text)
    e = r.json()["error"]
    assert e["message"] and e["fix"], e  # every error says what is wrong and what to do
    if field != "?":
        assert e["field"] == field, e
    return e


# ---------------------------------------------------------------- happy path, scenes
def test_find_poll_found_towel_with_and_without_trace(srv):
    assert srv.client.get("/v1/scenes").json() == {"scenes": ["demo"]}  # no symlink out, no empty folder
    job = srv.find(TOWEL)
    view = srv.wait(job)
    assert view["status"] == "found" and view["result"]["label"] == "towel"
    assert view["result"]["trace"] == [] and not view["trace_included"]
    assert view["progress"] == {"loops_done": view["result"]["loops_used"], "max_loops": 3}
    full = srv.client.get(f"/v1/jobs/{job}", params={"trace": "true"}).json()
    assert full["trace_included"] and len(full["result"]["trace"]) == full["result"]["loops_used"]
    assert srv.client.get("/openapi.json").json() == srv.app.openapi()
    info = srv.client.get("/v1/scenes/demo").json()
    assert info["frames"] > 0 and "bathroom" in info["rooms"]
    nf = srv.wait(srv.find({**ELEPHANT, "preset": "single-shot"}))
    assert nf["status"] == "not_found" and nf["progress"] == {"loops_done": 1, "max_loops": 1}


def test_report_is_html_or_501_until_the_module_exists(srv):
    job = srv.find(TOWEL)
    srv.wait(job)
    r = srv.client.get(f"/v1/jobs/{job}/report")
    try:
        from finder.report import require_jinja2

        require_jinja2()
    except Exception:  # finder.report (being written) or its jinja2 missing: 501, said so
        err(r, 501, None)
        return
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/html") and "towel" in r.text


# ---------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    "body, status, field",
    [
        ({"scene": "demo"}, 422, "query"),
        ({**TOWEL, "query": "   "}, 422, "query"),
        ({**TOWEL, "bogus": 1}, 422, "bogus"),
        ({**TOWEL, "config": {"max_loops": 99}}, 422, "config.max_loops"),
        ({**TOWEL, "config": {"detector": "hf"}}, 422, "config.detector"),  # stage names are not overridable
        ({**TOWEL, "preset": "llm"}, 422, "preset"),  # model-backed presets are not served by default
        ({**TOWEL, "floor": "two"}, 422, "floor"),
        ({**TOWEL, "resolved_objects": [{"name": "x", "position": [1, 2]}]}, 422, "resolved_objects.0.position.2"),
        ({**TOWEL, "scene": "nowhere"}, 404, "scene"),
        ({**TOWEL, "scene": "empty"}, 422, "scene"),  # a folder, but no scene in it
        ({**TOWEL, "session_id": "nosuchsession"}, 404, "session_id"),
    ],
)
def test_bad_find_bodies_get_4xx_naming_the_field(srv, body, status, field):
    err(srv.client.post("/v1/find", json=body), status, field)


def test_malformed_requests_get_structured_4xx(srv):
    c = srv.client
    err(c.post("/v1/find", content=b"{not json", headers={"content-type": "application/json"}), 422, "body")
    err(c.post("/v1/find", json=[1, 2]), 422)
    err(c.get("/v1/jobs/abc", params={"trace": "maybe"}), 422, "trace")
    err(c.get("/v1/jobs/" + "a" * 65), 422, "job_id")
    err(c.get("/v1/jobs/abc"), 404, "job_id")
    err(c.delete("/v1/jobs/abc"), 404, "job_id")
    err(c.get("/v1/sessions/abc"), 404, "session_id")
    err(c.get("/v1/nothing-here"), 404, None)
    err(c.put("/v1/find", json=TOWEL), 405, None)
    big = {**TOWEL, "task_context": "x" * 70_000}
    err(c.post("/v1/find", json=big), 413, "body")
    chunks = (b'{"scene": "demo", "query": "' + b"x" * 8192 for _ in range(10))  # chunked: no Content-Length
    err(c.post("/v1/find", content=chunks, headers={"content-type": "application/json"}), 413, "body")


@pytest.mark.parametrize(
    "name, status",
    [
        ("../root/demo", 400),
        ("..", 400),
        ("/etc", 400),
        ("demo/../demo", 400),
        ("a\\b", 400),
        (".hidden", 400),
        ("outside_link", 403),  # a symlinked folder that resolves outside the data root
    ],
)
def test_path_traversal_names_are_refused(srv, name, status):
    err(srv.client.post("/v1/find", json={**TOWEL, "scene": name}), status, "scene")
    if "/" not in name:
        assert srv.client.get(f"/v1/scenes/{name}").status_code in (400, 403, 404)
    assert all(p.parent == srv.app.state.scenes.root for p in srv.app.state.scenes.resolved)


# ---------------------------------------------------------------- sessions
def test_sessions_inject_history_and_record_found_objects(srv):
    c = srv.client
    r = c.post("/v1/sessions")
    assert r.status_code == 201
    sid = r.json()["id"]
    first = srv.wait(srv.find({**TOWEL, "session_id": sid, "mentioned_entities": ["laundry basket"]}))
    assert first["status"] == "found" and first["request"]["resolved_objects"] == []
    mem = c.get(f"/v1/sessions/{sid}").json()
    assert mem["mentioned"] == ["laundry basket"]
    [obj] = mem["history"]
    assert obj["name"] == "towel" and obj["query"] == TOWEL["query"] and obj["room"] == "bathroom"
    assert obj["position"] == first["result"]["centroid"] and obj["views"] == first["result"]["views"]
    assert obj["job_id"] == first["id"] and obj["time"] > 0
    # a pronoun resolves through the injected history; without a session it is an input error
    again = srv.wait(srv.find({"scene": "demo", "query": "find it again", "session_id": sid}))
    assert again["status"] == "found" and again["result"]["label"] == "towel"
    assert again["request"]["resolved_objects"][0]["name"] == "towel"
    assert again["request"]["session_context"] == ["laundry basket"]
    alone = srv.wait(srv.find({"scene": "demo", "query": "find it again"}))
    assert alone["status"] == "error" and alone["result"]["error_kind"] == "input"
    assert len(c.get(f"/v1/sessions/{sid}").json()["history"]) == 2


# ---------------------------------------------------------------- jobs: cancel, queue, deadline
def test_cancel_running_and_queued_jobs_and_queue_full_429(tree):
    with live(tree / "root", slow_factory(0.3), workers=1, max_queue=1) as s:
        running = s.find(ELEPHANT)  # 3 loops of >= 0.3 s
        s.wait(running, until=("running",))
        queued = s.find(TOWEL)
        e = err(s.client.post("/v1/find", json=TOWEL), 429, None)
        assert "queue is full" in e["message"]
        r = s.client.delete(f"/v1/jobs/{queued}")
        assert r.status_code == 200 and r.json()["status"] == "cancelled"
        r = s.client.delete(f"/v1/jobs/{running}")
        assert r.status_code == 200 and r.json()["cancel_requested"]
        done = s.wait(running)
        assert done["status"] == "cancelled" and done["progress"]["loops_done"] < 3 and done["result"] is None
        time.sleep(0.4)  # the worker is free again: the cancelled queued job must not run
        q = s.client.get(f"/v1/jobs/{queued}").json()
        assert q["status"] == "cancelled" and q["started_at"] is None and q["progress"]["loops_done"] == 0
        err(s.client.delete(f"/v1/jobs/{s.wait(s.find(TOWEL))['id']}"), 409, "job_id")  # already found


def test_a_job_past_its_deadline_ends_as_error(tree):
    with live(tree / "root", slow_factory(0.25), job_timeout=0.1) as s:
        view = s.wait(s.find(ELEPHANT))
        assert view["status"] == "error" and "deadline exceeded" in view["error"]
        # checked inside the loop: the first loop's plan ran past the deadline, its route never ran
        assert view["progress"]["loops_done"] == 0 and "in loop 1, before route" in view["error"], view["error"]


class SlowDetector:
    """Wraps a detector: each call takes ``per_frame`` seconds per frame; records the calls."""

    def __init__(self, inner, per_frame: float):
        self.inner, self.per_frame, self.calls = inner, per_frame, []

    def detect(self, scene, frames, queries):
        self.calls.append(list(frames))
        time.sleep(self.per_frame * len(frames))
        return self.inner.detect(scene, frames, queries)

    def __getattr__(self, name):
        return getattr(self.inner, name)


def test_the_deadline_stops_a_job_inside_detection_between_chunks_of_frames(tree):
    from finder.api import Finder
    from finder.loop import CHECK_FRAMES

    made: list[SlowDetector] = []

    def factory(config):
        f = Finder(config.with_(detection_cache=False))
        made.append(SlowDetector(f.stages.detector, 0.02))
        f.stages.detector = made[-1]
        return f

    with live(tree / "root", factory, job_timeout=0.1, workers=1) as s:
        view = s.wait(s.find({**ELEPHANT, "preset": "single-shot"}))
        assert view["status"] == "error" and "in loop 1, before detect" in view["error"], view["error"]
        [det] = made
        # the first chunk (8 frames, 0.16 s) crossed the deadline: the loop stopped at the check
        # after it, inside detection, and the rest of the routed frames never reached the detector
        assert [len(c) for c in det.calls] == [CHECK_FRAMES], det.calls
        assert view["progress"]["loops_done"] == 0


def test_a_cancel_stops_a_running_job_inside_its_loop(tree):
    with live(tree / "root", slow_factory(0.4), workers=1) as s:
        job = s.find({**ELEPHANT, "preset": "single-shot"})  # one loop: no loop boundary to wait for
        s.wait(job, until=("running",))
        assert s.client.delete(f"/v1/jobs/{job}").status_code == 200
        view = s.wait(job)
        assert view["status"] == "cancelled" and "in loop 1, before route" in view["error"], view["error"]
        assert view["result"] is None


@pytest.mark.parametrize(
    "body, field, says",
    [
        ({**TOWEL, "query": "the towel " * 4000}, "query", "MAX_QUERY_CHARS"),  # 40,000 characters
        ({**TOWEL, "query": "x" * 1000}, "query", "MAX_WORD_CHARS"),
        ({**TOWEL, "mentioned_entities": ["y" * 500]}, "mentioned_entities.0", "MAX_WORD_CHARS"),
        ({**TOWEL, "future_steps": ["ok", "z " * 1500]}, "future_steps.1", "MAX_QUERY_CHARS"),
        ({**TOWEL, "resolved_objects": [{"name": "?"}]}, "resolved_objects.0.name", "holds no word"),
        ({**TOWEL, "query": "?!"}, "query", "holds no word"),
    ],
)
def test_over_long_or_wordless_texts_are_refused_at_submission_before_they_queue(srv, body, field, says):
    before = dict(srv.app.state.jobs.counts())
    e = err(srv.client.post("/v1/find", json=body), 422, field)
    assert says in e["message"], e
    assert srv.app.state.jobs.counts() == before  # nothing queued, no worker spent


def test_concurrent_jobs_all_finish_and_finished_jobs_and_sessions_are_bounded(tree):
    with live(tree / "root", max_finished_jobs=4, max_sessions=2) as s:
        ids = [s.find(TOWEL if i % 2 else {**ELEPHANT, "preset": "single-shot"}) for i in range(8)]
        end = time.monotonic() + 15
        while {"queued", "running"} & set(s.app.state.jobs.counts()) and time.monotonic() < end:
            time.sleep(0.02)
        # two workers finish jobs in any order: the 4 kept are the 4 that finished last
        order = list(s.app.state.jobs._finished)
        kept = {i: s.client.get(f"/v1/jobs/{i}") for i in ids}
        assert sorted(i for i, r in kept.items() if r.status_code == 200) == sorted(order[-4:])
        for i, r in kept.items():
            if r.status_code == 200:
                assert r.json()["status"] == ("found" if ids.index(i) % 2 else "not_found")
            else:
                err(r, 404, "job_id")  # evicted: the oldest finished
        assert len(order) == 4 and ids[0] not in order
        sessions = [s.client.post("/v1/sessions").json()["id"] for _ in range(3)]
        err(s.client.get(f"/v1/sessions/{sessions[0]}"), 404, "session_id")
        assert s.client.get(f"/v1/sessions/{sessions[2]}").status_code == 200


# ---------------------------------------------------------------- auth and the CLI
@pytest.mark.skipif(not Path(FINDER).exists(), reason="no installed `finder` script")
def test_finder_serve_with_a_token_file_needs_the_bearer_token(tree):
    token = tree / "token"
    token.write_text("s3cret-token\n")
    port = closed_port()
    env = {k: v for k, v in os.environ.items() if k != "FINDER_DEBUG"}
    proc = subprocess.Popen(
        [FINDER, "serve", "--data-root", str(tree / "root"), "--port", str(port), "--token-file", str(token)],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        preexec_fn=interruptible,
    )
    try:
        url = f"http://127.0.0.1:{port}"
        end = time.monotonic() + 30
        while True:
            try:
                if httpx.get(url + "/healthz", timeout=1).status_code == 200:
                    break
            except httpx.TransportError:
                assert proc.poll() is None and time.monotonic() < end, proc.communicate(timeout=5)
                time.sleep(0.1)
        err(httpx.get(url + "/v1/scenes"), 401, "Authorization")
        err(httpx.get(url + "/v1/scenes", headers={"Authorization": "Bearer wrong"}), 401, "Authorization")
        ok = httpx.get(url + "/v1/scenes", headers={"Authorization": "Bearer s3cret-token"})
        assert ok.status_code == 200 and ok.json() == {"scenes": ["demo"]}
        assert httpx.get(url + "/openapi.json").status_code == 200
    finally:
        proc.send_signal(signal.SIGINT)
        out, errs = proc.communicate(timeout=15)
    assert proc.returncode == 130 and b"Traceback" not in errs, errs  # Ctrl-C: the CLI contract's 130


@pytest.mark.skipif(not Path(FINDER).exists(), reason="no installed `finder` script")
@pytest.mark.parametrize(
    "args, says",
    [
        (["--host", "0.0.0.0"], "without authentication"),
        (["--data-root", "/nonexistent/scenes"], "does not exist"),
        (["--token-file", "/nonexistent/token"], "token file"),
        (["--workers", "0"], "--workers"),
    ],
)
def test_finder_serve_bad_options_exit_2(tree, args, says):
    if "--data-root" not in args:
        args = ["--data-root", str(tree / "root"), *args]
    cp = subprocess.run(
        [FINDER, "serve", "--port", str(closed_port()), *args],
        capture_output=True,
        text=True,
        timeout=60,
        stdin=subprocess.DEVNULL,
    )
    assert cp.returncode == 2 and says in cp.stderr and "Traceback" not in cp.stderr, cp.stderr


# ---------------------------------------------------------------- fuzz: schemathesis over /openapi.json
schemathesis = pytest.importorskip("schemathesis")
from hypothesis import HealthCheck, settings  # noqa: E402
from schemathesis.checks import not_a_server_error  # noqa: E402
from schemathesis.specs.openapi.checks import (  # noqa: E402
    content_type_conformance,
    response_schema_conformance,
    status_code_conformance,
)

CHECKS = [not_a_server_error, status_code_conformance, content_type_conformance, response_schema_conformance]

FUZZ = {"calls": 0, "opened": [], "active": False}
_guard = threading.local()


def _audit(event: str, args: tuple) -> None:
    """Records every file the server opens while the fuzz runs (any thread but the test's own: the
    uvicorn thread, its request threads, the job workers)."""
    if (
        not FUZZ["active"]
        or event != "open"
        or getattr(_guard, "busy", False)
        or not args
        or threading.current_thread() is threading.main_thread()
    ):  # the server's threads, not the client's
        return
    if not isinstance(args[0], (str, bytes, os.PathLike)):
        return
    _guard.busy = True
    try:
        FUZZ["opened"].append(os.path.realpath(os.fsdecode(args[0])))
    finally:
        _guard.busy = False


sys.addaudithook(_audit)  # cannot be removed: it does nothing unless FUZZ["active"]


@pytest.fixture(scope="module")
def fuzz_srv(tree):
    """A fresh server: the scene loads during the fuzz, under the audit."""
    with live(tree / "root") as s:
        yield s


@pytest.fixture
def audited(tree):
    FUZZ["active"] = True
    yield
    FUZZ["active"] = False


def test_the_audit_sees_the_server_load_a_scene_inside_the_root(tree):
    with live(tree / "root") as s:
        FUZZ["active"], FUZZ["opened"] = True, []
        try:
            assert s.wait(s.find(TOWEL))["status"] == "found"
        finally:
            FUZZ["active"] = False
        assert any(p.startswith(str((tree / "root" / "demo").resolve())) for p in FUZZ["opened"])
        assert _outside(tree) == []
        FUZZ["opened"] = []


# the schema of the app under test (the live servers serve the same one at /openapi.json; the
# lazy `from_fixture` loader of schemathesis 4.32 fails under pytest 9, so it is loaded here). The
# coverage phase alone makes ~400 bodies for POST /v1/find: off, so the fuzz stays ~200 requests
# (positive and negative examples, at most 30 per operation)
fuzz_schema = schemathesis.openapi.from_dict(
    create_app(ServiceSettings(data_root=DEMO.parent)).openapi(),
    config=schemathesis.Config.from_dict({"phases": {"coverage": {"enabled": False}}}),
)


@fuzz_schema.parametrize()
@settings(max_examples=30, deadline=None, database=None, derandomize=True, suppress_health_check=list(HealthCheck))
def test_fuzz_the_openapi_schema_no_500_and_nothing_opened_outside_the_root(case, fuzz_srv, tree, audited):
    srv = fuzz_srv
    FUZZ["calls"] += 1
    FUZZ.setdefault("ops", []).append(f"{case.method} {case.path}")
    resp = case.call(base_url=srv.url, timeout=10)
    assert resp.status_code < 500, (case.method, case.path, resp.status_code, resp.text[:300])
    case.validate_response(resp, checks=CHECKS)  # documented status, content type and body schema
    if resp.status_code >= 400:  # every error is the structured JSON error
        assert set(resp.json()) == {"error"} and resp.json()["error"]["message"], resp.text[:300]
    outside = _outside(tree)
    assert not outside, f"opened outside the data root: {outside[:5]}"


def _outside(tree: Path) -> list[str]:
    """Files opened that lie outside the data root and outside the code that runs (stdlib, venv,
    package sources), or inside the places a traversal would reach (the symlink's target, tmp/outside)."""
    root = str((tree / "root").resolve())
    forbidden = (str(DEMO.resolve()), str((tree / "outside").resolve()))
    code = (
        sys.prefix,
        sys.base_prefix,
        sys.exec_prefix,
        str(Path(__file__).resolve().parents[2] / "src"),
        "/dev/",
        "/proc/",
    )
    return [
        p
        for p in FUZZ["opened"]
        if not p.startswith(root + os.sep) and (p.startswith(forbidden) or not p.startswith(code))
    ]


def test_the_fuzz_stayed_bounded_and_audited(fuzz_srv, tree):
    if not FUZZ["calls"]:
        pytest.skip("the fuzz test did not run in this session")
    assert FUZZ["calls"] <= 35 * len(set(FUZZ["ops"]))  # max_examples (30) and the schema's examples a route
    assert all(p.parent == fuzz_srv.app.state.scenes.root for p in fuzz_srv.app.state.scenes.resolved)
    assert _outside(tree) == []
    n_root = sum(p.startswith(str(tree / "root")) for p in FUZZ["opened"])
    print(f"fuzz: {FUZZ['calls']} requests; {len(FUZZ['opened'])} files opened, {n_root} in the data root")
