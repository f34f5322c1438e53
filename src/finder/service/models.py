"""Pydantic models of the HTTP service: settings, request bodies, responses (all extra="forbid")."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator

from finder.config import PRESETS, SupportExecution
from finder.state import FinderRequest, FinderResult, ResolvedObject

# Presets a request may name by default: those that run rule stages only (the model-backed ones
# reach model servers or load local weights; an operator can allow them in ServiceSettings.presets).
# (A preset's stage with options is a mapping {"name": ..., <option>: ...}; those are the model stages.)
SAFE_PRESETS: tuple[str, ...] = tuple(
    n for n, p in PRESETS.items() if not any(isinstance(v, Mapping) for v in p.values())
)

JobStatus = Literal["queued", "running", "found", "not_found", "error", "cancelled", "needs_clarification"]
# "needs_clarification" ends the episode too: the job waits for POST /v1/jobs/{id}/answer (finder.service.answers)
FINAL_STATUSES: frozenset[str] = frozenset({"found", "not_found", "error", "cancelled", "needs_clarification"})
Id = Annotated[str, Field(min_length=1, max_length=64)]


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class ServiceSettings(Strict):
    """Everything ``finder serve`` is configured with (the CLI's options)."""

    data_root: Path
    host: str = "127.0.0.1"
    port: int = Field(8000, ge=0, le=65535)
    workers: int = Field(2, ge=1, le=64)
    max_queue: int = Field(16, ge=1, le=10_000)  # queued (not yet running) jobs; more -> 429
    job_timeout: float = Field(300.0, gt=0, le=86_400)  # seconds of running, checked before every stage
    token: str | None = Field(None, repr=False)  # bearer token; None: no auth (loopback only, enforced by the CLI)
    max_body_bytes: int = Field(64 * 1024, ge=1024, le=16 * 2**20)
    max_finished_jobs: int = Field(1000, ge=1, le=1_000_000)  # oldest finished evicted first
    max_sessions: int = Field(256, ge=1, le=100_000)  # least recently used evicted first
    max_session_history: int = Field(32, ge=1, le=1000)
    max_cached_scenes: int = Field(8, ge=1, le=1000)
    # live scenes (POST /v1/scenes, .../frames): held in memory, so bounded in number and in frames
    max_live_scenes: int = Field(4, ge=0, le=1000)
    max_live_frames: int = Field(20_000, ge=1, le=1_000_000)  # per live scene
    max_frame_bytes: int = Field(16 * 2**20, ge=1024, le=256 * 2**20)  # a POST .../frames body
    presets: tuple[str, ...] = SAFE_PRESETS

    @field_validator("presets")
    @classmethod
    def _known(cls, v: tuple[str, ...]) -> tuple[str, ...]:
        unknown = [p for p in v if p not in PRESETS]
        if unknown:
            raise ValueError(f"unknown presets {unknown}; known: {sorted(PRESETS)}")
        return v


class ConfigOverrides(Strict):
    """The FinderConfig fields a request may change (budgets only: no stage names, options or paths)."""

    max_loops: int | None = Field(None, ge=1, le=20)
    frame_cap: int | None = Field(None, ge=1, le=10_000)
    frame_stride: int | None = Field(None, ge=1, le=100_000)
    shortlist_size: int | None = Field(None, ge=1, le=32)
    views_per_candidate: int | None = Field(None, ge=1, le=24)
    support_execution: SupportExecution | None = None
    feedback: bool | None = None
    seed: int | None = Field(None, ge=0, le=2**31 - 1)
    ask: Literal["auto", "never"] | None = None  # "auto": a tie ends the job needs_clarification


class FindBody(FinderRequest):
    """POST /v1/find: the FinderRequest fields plus the scene (a name), a preset and overrides."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {"scene": "demo", "query": "the towel in the bathroom"},
                {
                    "scene": "demo",
                    "query": "find it again",
                    "session_id": "<id from POST /v1/sessions>",
                    "preset": "single-shot",
                    "config": {"max_loops": 2},
                },
            ]
        }
    )

    scene: str = Field(..., min_length=1, max_length=128, description="a scene name from GET /v1/scenes")
    session_id: Id | None = Field(None, description="a session from POST /v1/sessions")
    preset: str = Field("adaptive", min_length=1, max_length=64, description="a preset the server allows")
    config: ConfigOverrides | None = None

    @field_validator("query")
    @classmethod
    def _not_blank(cls, v: str) -> str:
        if not v.strip():
            raise ValueError("the query is blank: say what to find, e.g. 'the towel in the bathroom'")
        return v

    def finder_request(self) -> FinderRequest:
        return FinderRequest(**self.model_dump(include=set(FinderRequest.model_fields)))


class JobProgress(Strict):
    loops_done: int = 0  # loops finished so far ("loop k of n": k = loops_done)
    max_loops: int


class JobAccepted(Strict):
    id: str
    status: JobStatus
    url: str


class JobView(Strict):
    id: str
    status: JobStatus
    scene: str
    preset: str
    session_id: str | None = None
    progress: JobProgress
    submitted_at: float
    started_at: float | None = None
    finished_at: float | None = None
    cancel_requested: bool = False
    error: str | None = None  # for status "error" / "cancelled": why
    request: FinderRequest  # the request as run (with the session's history injected)
    result: FinderResult | None = None  # when done; its trace only with ?trace=true
    trace_included: bool = False


class SceneList(Strict):
    scenes: list[str]


class SceneInfo(Strict):
    name: str
    frames: int
    rooms: list[str]
    format: str | None = None


class SessionObject(ResolvedObject):
    """A ResolvedObject as a session records it: plus the query, the views and when."""

    query: str
    views: list[int] = Field(default_factory=list)
    time: float
    job_id: str

    def resolved(self) -> ResolvedObject:
        return ResolvedObject(**self.model_dump(include=set(ResolvedObject.model_fields)))


class SessionMemory(Strict):
    """What a session remembers: objects found so far (injected as resolved_objects) and entities
    mentioned so far (injected into session_context)."""

    id: str
    created_at: float
    history: list[SessionObject] = Field(default_factory=list)
    mentioned: list[str] = Field(default_factory=list)


class ErrorDetail(Strict):
    message: str
    field: str | None = None
    fix: str | None = None  # what to change in the request (or do instead)


class ErrorBody(Strict):
    error: ErrorDetail


class ServiceError(Exception):
    """An error answered as ``{"error": {"message", "field", "fix"}}`` with an HTTP status (4xx;
    501/503): what is wrong, the input at fault, and what to do about it."""

    def __init__(self, status: int, message: str, field: str | None = None, headers: dict | None = None, *, fix: str):
        super().__init__(message)
        self.status, self.message, self.field, self.headers, self.fix = status, message, field, headers, fix
