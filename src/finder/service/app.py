"""``create_app(settings) -> FastAPI``: the routes of ``finder serve``.

Every 4xx answers ``{"error": {"message": ..., "field": ..., "fix": ...}}`` (``field``: the input
at fault, e.g. "config.max_loops", "scene", "job_id"; ``fix``: what to do about it); bodies over
``max_body_bytes`` get 413 before any parsing; a query (or another text the planner reads) over
the limits of ``finder.limits`` gets 422 at submission, before it queues; with a token every /v1
route needs ``Authorization: Bearer <token>`` (401 otherwise; /openapi.json, /docs and /healthz
stay open). ``GET /v1/jobs/{id}`` leaves the per-loop trace out unless ``?trace=true``.
"""

from __future__ import annotations

import hmac
from collections.abc import Callable
from contextlib import asynccontextmanager
from typing import Any

from fastapi import APIRouter, Depends, FastAPI, Path, Query, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import HTMLResponse, JSONResponse
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer
from pydantic import ValidationError
from starlette.exceptions import HTTPException as StarletteHTTPException

from finder.config import FinderConfig, preset
from finder.errors import ConfigError
from finder.service.answers import answer_routes
from finder.service.jobs import Job, JobManager
from finder.service.live import live_scene_routes
from finder.service.models import (
    ErrorBody,
    FindBody,
    JobAccepted,
    JobProgress,
    JobView,
    SceneInfo,
    SceneList,
    ServiceError,
    ServiceSettings,
    SessionMemory,
)
from finder.service.scenes import SceneRegistry
from finder.service.sessions import SessionStore

ERRORS: dict[int | str, dict[str, Any]] = {
    code: {"model": ErrorBody} for code in (400, 401, 403, 404, 409, 413, 422, 429, 501, 503)
}
JobId = Path(..., min_length=1, max_length=64, description="a job id from POST /v1/find")


def _error(
    status: int, message: str, field: str | None = None, headers: dict | None = None, *, fix: str
) -> JSONResponse:
    return JSONResponse(
        {"error": {"message": message, "field": field, "fix": fix}}, status_code=status, headers=headers
    )


def _validation_field(err: dict) -> str:
    loc = [str(x) for x in err.get("loc", ())]
    if err.get("type") == "json_invalid" or not loc:
        return "body"
    return ".".join(loc[1:]) or loc[0]


def install_error_handlers(app: FastAPI) -> None:
    @app.exception_handler(ServiceError)
    async def _service(_: Request, e: ServiceError):
        return _error(e.status, e.message, e.field, e.headers, fix=e.fix)

    @app.exception_handler(RequestValidationError)
    async def _invalid(request: Request, e: RequestValidationError):
        errs = list(e.errors())
        parts = [f"{_validation_field(x)}: {x.get('msg', 'invalid')}" for x in errs[:5]]
        more = f" (and {len(errs) - 5} more)" if len(errs) > 5 else ""
        return _error(
            422,
            "invalid request: " + "; ".join(parts) + more,
            _validation_field(errs[0]) if errs else None,
            fix=f"send what the schema of {request.method} {request.url.path} asks for (GET /openapi.json)",
        )

    @app.exception_handler(StarletteHTTPException)
    async def _http(request: Request, e: StarletteHTTPException):
        message = {
            404: f"no route {request.method} {request.url.path}",
            405: f"method {request.method} not allowed on {request.url.path}",
        }.get(e.status_code, str(e.detail))
        return _error(
            e.status_code, message, None, getattr(e, "headers", None), fix="see the routes in GET /openapi.json"
        )

    @app.exception_handler(Exception)
    async def _bug(_: Request, e: Exception):
        return _error(
            500, f"internal error: {type(e).__name__}", None, fix="report it, with the request that caused it"
        )


class BodyLimit:
    """ASGI middleware: 413 for a body over ``limit`` bytes (declared or streamed), else replay it;
    a POST of a frame (a path ending "/frames") may hold ``frame_limit`` bytes."""

    def __init__(self, app, limit: int, frame_limit: int | None = None):
        self.app, self.limit, self.frame_limit = app, limit, frame_limit or limit

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        limit = self.frame_limit if str(scope.get("path", "")).endswith("/frames") else self.limit
        too_big = _error(413, f"request body over {limit} bytes", "body", fix="send a smaller body")
        declared = dict(scope.get("headers") or ()).get(b"content-length")
        if declared is not None and declared.isdigit() and int(declared) > limit:
            return await too_big(scope, receive, send)
        chunks, size, more = [], 0, True
        while more:
            msg = await receive()
            if msg["type"] == "http.disconnect":
                return
            chunks.append(msg.get("body", b""))
            size += len(chunks[-1])
            if size > limit:
                return await too_big(scope, receive, send)
            more = msg.get("more_body", False)
        replayed = False

        async def replay():
            nonlocal replayed
            if not replayed:
                replayed = True
                return {"type": "http.request", "body": b"".join(chunks), "more_body": False}
            return await receive()

        await self.app(scope, replay, send)


def _auth(token: str | None) -> list:
    if token is None:
        return []
    bearer = HTTPBearer(auto_error=False, description="the token of --token-file")
    expected = token.encode()

    def check(creds: HTTPAuthorizationCredentials | None = Depends(bearer)) -> None:
        if creds is None or not hmac.compare_digest(creds.credentials.encode(), expected):
            raise ServiceError(
                401,
                "missing or wrong bearer token",
                "Authorization",
                headers={"WWW-Authenticate": "Bearer"},
                fix="send 'Authorization: Bearer <token>' with the token of the server's --token-file",
            )

    return [Depends(check)]


def _view(job: Job, trace: bool) -> JobView:
    result = job.result
    if result is not None and not trace:
        result = result.model_copy(update={"trace": []})
    return JobView(
        id=job.id,
        status=job.status,
        scene=job.scene,
        preset=job.preset,
        session_id=job.session_id,
        progress=JobProgress(loops_done=job.loops_done, max_loops=job.config.max_loops),
        submitted_at=job.submitted_at,
        started_at=job.started_at,
        finished_at=job.finished_at,
        cancel_requested=job.cancel_requested,
        error=job.error,
        request=job.request,
        result=result,
        trace_included=trace and result is not None,
    )


def _config(body: FindBody, settings: ServiceSettings) -> FinderConfig:
    if body.preset not in settings.presets:
        raise ServiceError(
            422,
            f"preset {body.preset!r:.80} is not served here",
            "preset",
            fix=f"name one of the presets served: {', '.join(settings.presets)}",
        )
    overrides = body.config.model_dump(exclude_none=True) if body.config else {}
    try:
        return preset(body.preset, **overrides)
    except (ConfigError, ValidationError) as e:
        raise ServiceError(
            422, f"invalid configuration: {e}", "config", fix="change only budgets in config (see GET /openapi.json)"
        ) from None


def _check_texts(body: FindBody) -> None:
    """The limits of ``finder.limits.check_query`` on every text of the request the planner reads
    (422 naming the field), before the job queues: a worker never spends its time on them."""
    from finder.limits import check_query

    # (field, text, whether it must hold a word): a name or a query of punctuation only names nothing
    texts: list[tuple[str, str, bool]] = [("query", body.query, True), ("task_context", body.task_context, False)]
    texts += [("step_label", body.step_label, False)] if body.step_label else []
    for name in ("session_context", "future_steps", "mentioned_entities"):
        texts += [(f"{name}.{i}", t, name == "mentioned_entities") for i, t in enumerate(getattr(body, name))]
    texts += [(f"resolved_objects.{i}.name", o.name, True) for i, o in enumerate(body.resolved_objects)]
    for where, text, named in texts:
        what = f"the {where.split('.')[0].replace('_', ' ')}"
        if named and not any(c.isalnum() for c in text):
            raise ServiceError(
                422, f"{where} holds no word ({text[:20]!r})", where, fix="name the object in words, e.g. 'the red mug'"
            )
        try:
            check_query(text, what)
        except ConfigError as e:
            raise ServiceError(422, e.message, where, fix=e.fix or "say it in fewer words") from None


def warm_registries() -> None:
    """Load every registry once, here, in one thread: ``finder.registry`` marks a kind loaded before
    its modules finish importing, so threads racing on a first lookup can see it empty."""
    from finder.loop import STAGE_KINDS
    from finder.registry import available

    for kind in (*STAGE_KINDS, "scene_format", "model"):
        available(kind)


def create_app(settings: ServiceSettings, *, finder_factory: Callable | None = None) -> FastAPI:
    """The service app. ``finder_factory(config) -> Finder`` replaces how jobs build their Finder."""
    warm_registries()
    scenes = SceneRegistry(settings.data_root, settings.max_cached_scenes)
    sessions = SessionStore(settings.max_sessions, settings.max_session_history)
    jobs = JobManager(settings, scenes, sessions, finder_factory)

    @asynccontextmanager
    async def lifespan(_: FastAPI):
        jobs.start()
        try:
            yield
        finally:
            jobs.stop()

    app = FastAPI(
        title="Finder service",
        version="1",
        lifespan=lifespan,
        description="Find objects in posed RGB-D scenes registered under the server's data root.",
    )
    app.state.scenes, app.state.sessions, app.state.jobs = scenes, sessions, jobs
    install_error_handlers(app)
    app.add_middleware(BodyLimit, limit=settings.max_body_bytes, frame_limit=settings.max_frame_bytes)
    v1 = APIRouter(prefix="/v1", dependencies=_auth(settings.token), responses=ERRORS)
    _scene_routes(v1, scenes)
    _job_routes(v1, settings, scenes, sessions, jobs)
    answer_routes(v1, jobs, scenes)  # POST /v1/jobs/{id}/answer (finder.service.answers)
    _session_routes(v1, sessions)
    live_scene_routes(v1, settings, scenes)  # POST /v1/scenes, .../frames: a live scene (finder.service.live)
    app.include_router(v1)

    @app.get("/healthz")
    def health():
        return {"status": "ok"}

    return app


def _scene_routes(v1: APIRouter, scenes: SceneRegistry) -> None:
    """``/v1/scenes``: the registered scenes and one scene's summary."""

    @v1.get("/scenes", response_model=SceneList)
    def list_scenes():
        return SceneList(scenes=scenes.names())

    @v1.get("/scenes/{name}", response_model=SceneInfo)
    def scene_info(name: str = Path(..., min_length=1, max_length=128)):
        scene = scenes.get(name)
        return SceneInfo(
            name=name, frames=len(scene.frames), rooms=[r.name for r in scene.rooms], format=scene.source_format
        )


def _job_routes(
    v1: APIRouter, settings: ServiceSettings, scenes: SceneRegistry, sessions: SessionStore, jobs: JobManager
) -> None:
    """``/v1/find`` submits a job; ``/v1/jobs/{id}`` shows or cancels it, ``.../report`` renders its result."""

    @v1.post("/find", status_code=202, response_model=JobAccepted)
    def find(body: FindBody):
        _check_texts(body)
        config = _config(body, settings)
        scenes.get(body.scene)  # 400/403/404/422 now, not as a failed job later
        request = body.finder_request()
        if body.session_id is not None:
            request = sessions.inject(body.session_id, request)
        job = jobs.submit(body.scene, body.preset, config, request, body.session_id)
        if body.session_id is not None:
            sessions.mention(body.session_id, body.mentioned_entities)
        return JobAccepted(id=job.id, status=job.status, url=f"/v1/jobs/{job.id}")

    @v1.get("/jobs/{job_id}", response_model=JobView)
    def job_status(job_id: str = JobId, trace: bool = Query(False, description="include the per-loop trace")):
        return _view(jobs.get(job_id), trace)

    @v1.delete("/jobs/{job_id}", response_model=JobView)
    def cancel_job(job_id: str = JobId):
        return _view(jobs.cancel(job_id), False)

    @v1.get(
        "/jobs/{job_id}/report",
        response_model=None,
        responses={
            200: {
                "description": "the HTML report of the job's result",
                "content": {"text/html": {"schema": {"type": "string"}}},
            }
        },
    )
    def job_report(job_id: str = JobId):
        job = jobs.get(job_id)
        if job.result is None:
            raise ServiceError(
                409,
                f"job {job_id} has no result to report (status {job.status})",
                "job_id",
                fix=f"wait until GET /v1/jobs/{job_id} says found or not_found",
            )
        try:
            from finder.report import render_report

            html = render_report(job.result, scenes.cached(job.scene) or scenes.get(job.scene))
        except (ImportError, ConfigError) as e:  # finder.report or its jinja2 not installed
            raise ServiceError(
                501,
                f"HTML reports are not available in this installation ({e})",
                fix='read the result as JSON (GET /v1/jobs/{id}), or install "finder-grounding[report]"',
            ) from None
        return HTMLResponse(html)


def _session_routes(v1: APIRouter, sessions: SessionStore) -> None:
    """``/v1/sessions``: create a session and read its memory."""

    @v1.post("/sessions", status_code=201, response_model=SessionMemory)
    def create_session():
        return sessions.create()

    @v1.get("/sessions/{session_id}", response_model=SessionMemory)
    def get_session(session_id: str = Path(..., min_length=1, max_length=64)):
        return sessions.get(session_id)
