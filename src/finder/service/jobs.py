"""The job manager: a bounded queue in front of a fixed pool of worker threads.

- ``submit`` queues a job or refuses (429) when ``max_queue`` jobs already wait;
- a worker runs ``Finder.find`` with an ``on_loop`` callback that records progress (loop k of n),
  inside ``finder.loop.checkpoints``: the loop checks the job before each of its stages and
  between chunks of frames in detection, and stops the episode cooperatively there when the job
  is cancelled or has run past its deadline (``job_timeout`` seconds from its start: status
  "error", "deadline exceeded"), so a deadline is kept inside a loop, not only between loops;
- ``cancel``: a queued job is removed and never runs; a running one ends "cancelled" at its next
  checkpoint;
- finished jobs are kept for lookup, the oldest evicted beyond ``max_finished_jobs``.

Each worker thread keeps its own Finder per configuration (stages hold per-episode state and are
not shared between threads; keeping them keeps their in-memory detection cache warm).
"""

from __future__ import annotations

import threading
import time
import uuid
from collections import OrderedDict, deque
from collections.abc import Callable
from dataclasses import dataclass, field

from finder.config import FinderConfig
from finder.errors import FinderError
from finder.service.models import FINAL_STATUSES, ServiceError, ServiceSettings
from finder.service.scenes import SceneRegistry
from finder.service.sessions import SessionStore
from finder.state import FinderRequest, FinderResult, LoopSnapshot

FINDERS_PER_THREAD = 4
_BUILD = threading.Lock()  # stage construction looks up registries, which are not thread-safe


@dataclass
class Job:
    id: str
    scene: str
    preset: str
    config: FinderConfig
    request: FinderRequest
    session_id: str | None = None
    status: str = "queued"
    loops_done: int = 0
    submitted_at: float = field(default_factory=time.time)
    started_at: float | None = None
    finished_at: float | None = None
    deadline: float | None = None  # time.monotonic() after which the job stops
    cancel_requested: bool = False
    error: str | None = None
    result: FinderResult | None = None

    @property
    def done(self) -> bool:
        return self.status in FINAL_STATUSES


class _Stop(Exception):
    def __init__(self, status: str, reason: str):
        super().__init__(reason)
        self.status, self.reason = status, reason


def default_finder_factory(config: FinderConfig):
    from finder.api import Finder

    return Finder(config)


class JobManager:
    def __init__(
        self,
        settings: ServiceSettings,
        scenes: SceneRegistry,
        sessions: SessionStore,
        finder_factory: Callable[[FinderConfig], object] | None = None,
    ):
        self.settings = settings
        self.scenes = scenes
        self.sessions = sessions
        self.finder_factory = finder_factory or default_finder_factory
        self._jobs: OrderedDict[str, Job] = OrderedDict()
        self._queue: deque[Job] = deque()
        self._finished: deque[str] = deque()
        self._cv = threading.Condition()
        self._threads: list[threading.Thread] = []
        self._stopping = False
        self._local = threading.local()

    # ------------------------------------------------------------ lifecycle
    def start(self) -> None:
        with self._cv:
            if self._threads:
                return
            self._stopping = False
            for i in range(self.settings.workers):
                t = threading.Thread(target=self._work, name=f"finder-job-{i}", daemon=True)
                t.start()
                self._threads.append(t)

    def stop(self, timeout: float = 10.0) -> None:
        """Cancel what is queued, ask running jobs to stop at their next checkpoint, join the workers."""
        with self._cv:
            self._stopping = True
            while self._queue:
                self._finish(self._queue.popleft(), "cancelled", error="server shut down before the job ran")
            for job in self._jobs.values():
                if job.status == "running":
                    job.cancel_requested = True
            self._cv.notify_all()
            threads, self._threads = self._threads, []
        end = time.monotonic() + timeout
        for t in threads:
            t.join(max(0.0, end - time.monotonic()))

    # ------------------------------------------------------------ API
    def submit(
        self, scene: str, preset: str, config: FinderConfig, request: FinderRequest, session_id: str | None = None
    ) -> Job:
        job = Job(
            id=uuid.uuid4().hex, scene=scene, preset=preset, config=config, request=request, session_id=session_id
        )
        with self._cv:
            if self._stopping:
                raise ServiceError(503, "the server is shutting down", fix="retry once the server is back")
            if len(self._queue) >= self.settings.max_queue:
                raise ServiceError(
                    429,
                    f"the job queue is full ({self.settings.max_queue} jobs waiting)",
                    headers={"Retry-After": "1"},
                    fix="retry after the Retry-After seconds, or cancel a queued job (DELETE /v1/jobs/{id})",
                )
            self._jobs[job.id] = job
            self._queue.append(job)
            self._cv.notify()
        return job

    def get(self, job_id: str) -> Job:
        with self._cv:
            job = self._jobs.get(job_id)
        if job is None:
            raise ServiceError(
                404,
                f"unknown job {job_id!r:.80} (never submitted, or evicted)",
                "job_id",
                fix="use the id POST /v1/find answered; finished jobs are kept for a while, the oldest evicted first",
            )
        return job

    def cancel(self, job_id: str) -> Job:
        with self._cv:
            job = self.get(job_id)
            if job.status == "queued":
                self._queue.remove(job)
                self._finish(job, "cancelled", error="cancelled before it ran")
            elif job.status == "running":
                job.cancel_requested = True
            elif job.status != "cancelled":
                raise ServiceError(
                    409,
                    f"job {job_id} already ended ({job.status}); nothing to cancel",
                    "job_id",
                    fix=f"read its result: GET /v1/jobs/{job_id}",
                )
        return job

    def answered(self, job: Job, result: FinderResult) -> Job:
        """Record the result an answer to the job's question ended at (``finder.service.answers``);
        a found one joins the job's session as any found result does."""
        with self._cv:
            job.status, job.result, job.finished_at = result.status, result, time.time()
        if job.session_id:
            self.sessions.record(job.session_id, job.id, job.request, result)
        return job

    def counts(self) -> dict[str, int]:
        with self._cv:
            out: dict[str, int] = {}
            for j in self._jobs.values():
                out[j.status] = out.get(j.status, 0) + 1
            return out

    # ------------------------------------------------------------ workers
    def _work(self) -> None:
        while True:
            with self._cv:
                while not self._queue and not self._stopping:
                    self._cv.wait()
                if self._stopping:
                    return
                job = self._queue.popleft()
                job.status, job.started_at = "running", time.time()
                job.deadline = time.monotonic() + self.settings.job_timeout
            self._run(job)

    def _finder(self, config: FinderConfig):
        cache: OrderedDict = getattr(self._local, "finders", None) or OrderedDict()
        self._local.finders = cache
        key = config.model_dump_json()
        if key not in cache:
            with _BUILD:
                cache[key] = self.finder_factory(config)
            while len(cache) > FINDERS_PER_THREAD:
                cache.popitem(last=False)
        cache.move_to_end(key)
        return cache[key]

    def _on_loop(self, job: Job, snap: LoopSnapshot) -> None:
        with self._cv:
            job.loops_done = snap.loop_index + 1

    def _check(self, job: Job, where: str) -> None:
        """The loop's checkpoint (``finder.loop.checkpoints``): stop a cancelled or late job."""
        with self._cv:
            at = f"in loop {job.loops_done + 1}, before {where}"
            if job.cancel_requested:
                raise _Stop("cancelled", f"cancelled {at}")
            if job.deadline is not None and time.monotonic() > job.deadline:
                raise _Stop(
                    "error",
                    f"deadline exceeded ({self.settings.job_timeout:g} s) {at}; lower config.max_loops or "
                    "config.frame_cap, or ask the operator for a longer --job-timeout",
                )

    def _run(self, job: Job) -> None:
        from finder.loop import checkpoints

        error: str | None
        try:
            scene = self.scenes.get(job.scene)
            finder = self._finder(job.config)
            with checkpoints(lambda where: self._check(job, where)):
                result = finder.find(scene, job.request, on_loop=lambda snap: self._on_loop(job, snap))
        except _Stop as s:
            status, error, result = s.status, s.reason, None
        except ServiceError as e:
            status, error, result = "error", e.message, None
        except FinderError as e:
            status, error, result = "error", str(e), None
        except Exception as e:  # a bug in a stage: the job fails, the worker lives on
            status, error, result = "error", f"internal error: {type(e).__name__}: {e}", None
        else:
            status = result.status
            error = None if status != "error" else result.reason + (f" ({result.fix})" if result.fix else "")
        if result is not None and job.session_id:
            self.sessions.record(job.session_id, job.id, job.request, result)
        with self._cv:
            self._finish(job, status, error=error, result=result)

    def _finish(self, job: Job, status: str, *, error: str | None = None, result: FinderResult | None = None) -> None:
        """Called with the lock held."""
        job.status, job.error, job.result, job.finished_at = status, error, result, time.time()
        self._finished.append(job.id)
        while len(self._finished) > self.settings.max_finished_jobs:
            self._jobs.pop(self._finished.popleft(), None)
        self._cv.notify_all()
