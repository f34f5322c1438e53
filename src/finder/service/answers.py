"""``POST /v1/jobs/{id}/answer``: answer the question of a job that ended "needs_clarification".

A job whose query fits several objects equally (config ``ask`` "auto") ends with status
"needs_clarification", its result holding ``question`` and numbered ``options``. The answer is an
option's number (``{"option": 2}``) or words read against the options only (``{"text": "the one
by the window"}``, ``finder.clarify.answer``); the job becomes "found" at the chosen object (and
joins its session). 409 for a job with no open question, 422 for an answer that picks no option.
"""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Path
from pydantic import Field, model_validator

from finder.service.jobs import JobManager
from finder.service.models import JobView, ServiceError, Strict
from finder.service.scenes import SceneRegistry


class AnswerBody(Strict):
    """The answer: an option's number, or words that tell the option apart (exactly one of them)."""

    option: Annotated[int, Field(ge=1, le=64)] | None = None
    text: Annotated[str, Field(min_length=1, max_length=500)] | None = None

    @model_validator(mode="after")
    def _one(self) -> AnswerBody:
        if (self.option is None) == (self.text is None):
            raise ValueError('give exactly one of "option" (a number) and "text" (words)')
        return self


def answer_routes(v1: APIRouter, jobs: JobManager, scenes: SceneRegistry) -> None:
    """Register ``POST /v1/jobs/{job_id}/answer`` on ``v1``."""
    from finder.service.app import _view

    @v1.post("/jobs/{job_id}/answer", response_model=JobView)
    def answer_job(body: AnswerBody, job_id: str = Path(..., min_length=1, max_length=64)):
        from finder.clarify import AnswerError, answer

        job = jobs.get(job_id)
        if job.status != "needs_clarification" or job.result is None:
            raise ServiceError(
                409,
                f"job {job_id} asks no question (status {job.status})",
                "job_id",
                fix="answer a job whose status is needs_clarification (config ask: auto)",
            )
        reply = body.option if body.option is not None else body.text
        assert reply is not None
        try:
            result = answer(scenes.get(job.scene), job.result, reply, job.config)
        except AnswerError as e:
            field = "option" if body.option is not None else "text"
            raise ServiceError(422, e.message, field, fix=e.fix or "answer with an option's number") from None
        return _view(jobs.answered(job, result), False)
