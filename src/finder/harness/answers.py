"""Typed answers of object questions, and how a prediction is scored against the ground truth.

Scoring (``finder bench qa``): a position answer is correct within ``POS_OK`` metres of the
ground-truth position; a time within ``TIME_OK`` seconds; a duration within max(``DUR_OK_MIN``
minutes, 20 %); yes/no, counts and attributes (colour, room, category) must match exactly (room
names and categories compared canonically).
"""

from __future__ import annotations

import math

from pydantic import BaseModel, ConfigDict, Field

from finder.language import vocab as V
from finder.state import Vec3

POS_OK = 1.0  # m
TIME_OK = 120.0  # s
DUR_OK_MIN = 5.0  # min


class Answer(BaseModel):
    """A typed answer: ``type`` position | time | duration | yes_no | count | attribute."""

    model_config = ConfigDict(extra="forbid")

    type: str
    value: str | int | float | None = None  # time: s, duration: min, yes_no: "yes"/"no"
    position: Vec3 | None = None
    time: float | None = None
    room: str | None = None
    requests: int = 0  # grounding requests the answer took
    evidence: list[str] = Field(default_factory=list)

    def text(self, clock: str | None = None) -> str:
        from finder.harness.clock import format_clock

        if self.type == "position":
            if self.position is None:
                return "unknown"
            where = f" in the {self.room.replace('_', ' ')}" if self.room else ""
            return f"at ({self.position[0]:.2f}, {self.position[1]:.2f}, {self.position[2]:.2f}){where}"
        if self.type == "time":
            return "never" if self.time is None else (format_clock(self.time, clock) if clock else f"{self.time:.0f} s")
        if self.type == "duration":
            return "unknown" if self.value is None else f"{float(self.value):.1f} min"
        return "unknown" if self.value is None else str(self.value).replace("_", " ")


def _same(a: object, b: object) -> bool:
    if a is None or b is None:
        return False
    sa, sb = V.normalize(str(a)), V.normalize(str(b))
    return sa == sb or (V.canonical(sa) or sa) == (V.canonical(sb) or sb)


def correct(answer: Answer, question) -> bool:
    """Whether ``answer`` matches ``question``'s ground truth (a finder.world.days.questions.Question)."""
    t = question.answer_type
    if t == "position":
        return pos_error(answer, question) is not None and pos_error(answer, question) <= POS_OK  # type: ignore[operator]
    if t == "time":
        return answer.time is not None and question.time is not None and abs(answer.time - question.time) <= TIME_OK
    if t == "duration":
        if answer.value is None or question.answer is None:
            return False
        gt = float(question.answer)
        return abs(float(answer.value) - gt) <= max(DUR_OK_MIN, 0.2 * gt)
    if t == "count":
        return answer.value is not None and int(answer.value) == int(question.answer)
    if t == "attribute" and question.accept:
        return any(_same(answer.value, a) for a in question.accept)
    return _same(answer.value, question.answer)


def pos_error(answer: Answer, question) -> float | None:
    if question.position is None:
        return None
    if answer.position is None:
        return None
    return math.dist(answer.position, question.position)


def temp_error_min(answer: Answer, question) -> float | None:
    """|t^ - t*| in minutes for questions with temporal supervision (None: no supervision / no answer)."""
    if question.time is None or answer.time is None:
        return None
    return abs(answer.time - question.time) / 60.0
