"""A harness session: what was resolved, mentioned and searched so far, persisted as JSON.

The session is the harness's memory across requests (paper Sec. 3.5, Appendix A: "previously
resolved objects, selected regions and known context objects enter only as structured
planner/judge hints"). It never reaches into the loop: :meth:`Session.context` turns it into
``FinderRequest`` fields (``resolved_objects``, ``memory_hints``, ``mentioned_entities``,
``session_context``), and :meth:`Session.record` adds a ``FinderResult`` to the history.
"""

from __future__ import annotations

import datetime as _dt
import json
import uuid
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, field_validator

from finder.language import vocab as V
from finder.state import ClarifyOption, FinderResult, MemoryHint, ResolvedObject, Vec3

SESSION_VERSION = 1


class HistoryEntry(BaseModel):
    """One resolved object: what, where, when (recording time and wall clock), and the evidence."""

    model_config = ConfigDict(extra="forbid")

    name: str  # the category the loop grounded ("mug")
    query: str
    step: int | None = None
    step_label: str | None = None
    position: Vec3 | None = None
    bbox_min: Vec3 | None = None
    bbox_max: Vec3 | None = None
    room: str | None = None
    color: str | None = None
    first_seen: float | None = None  # recording time (s) of the frames that showed it
    last_seen: float | None = None
    views: list[int] = Field(default_factory=list)
    candidate_key: str | None = None
    confidence: float = 0.0
    source: str = "loop"  # "loop" | "memory" (answered from the history, no loop run)
    role: str = "object"  # "held" for an object picked up, "place" for where something goes
    resolved_at: str = ""  # wall-clock ISO time of the resolution
    evidence: str = ""  # the judge's reason
    # what frames appended to a live scene later showed (finder.harness.recheck): "confirmed"
    # (still there) or "moved" (its place seen, it not); None: not re-checked. And the last such frame
    recheck: str | None = None
    recheck_frame: int | None = None
    # a weak grounding (finder.harness.recover): low margin over another instance of its category,
    # whose positions a later contradicting step may re-open the choice with
    uncertain: bool = False
    alternatives: list[Vec3] = Field(default_factory=list)

    @field_validator("name")
    @classmethod
    def _named(cls, v: str) -> str:
        if not any(c.isalnum() for c in v):
            raise ValueError("an entry needs the name of what was resolved (a word, e.g. 'mug')")
        return v


class AskedQuestion(BaseModel):
    """The last question Finder asked back (a "needs_clarification" result) and the option the
    answer chose: "the other one" later means an option not chosen (``Session.other``)."""

    model_config = ConfigDict(extra="forbid")

    query: str
    question: str
    options: list[ClarifyOption] = Field(default_factory=list)
    chosen: int | None = None  # the chosen option's number


class Session(BaseModel):
    """Session memory of the outer harness (see module docstring)."""

    model_config = ConfigDict(extra="forbid")

    version: int = SESSION_VERSION
    id: str = Field(default_factory=lambda: uuid.uuid4().hex[:12])
    scene: str | None = None  # scene folder or name the session is about
    task: str = ""
    history: list[HistoryEntry] = Field(default_factory=list)
    mentioned_entities: list[str] = Field(default_factory=list)
    selected_regions: list[str] = Field(default_factory=list)  # rooms searched / named so far
    context_objects: list[str] = Field(default_factory=list)  # known context objects (supports, landmarks)
    holding: int | None = Field(None, ge=0)  # index in history of the object currently held ("it")
    notes: list[str] = Field(default_factory=list)
    asked: AskedQuestion | None = None  # the last question asked back, and what the answer chose

    # ------------------------------------------------------------ persistence
    def save(self, path: Path | str) -> Path:
        """Write the session as JSON (atomically: a crash never leaves half a file); a file that
        cannot be written raises ``OutputError`` (exit 3) naming the path."""
        from finder.errors import OutputError, write_after_work

        path = Path(path)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise OutputError(
                f"the folder of session file {path} cannot be created ({e.strerror or e})",
                "choose another path or fix the permissions",
            ) from None
        write_after_work(path, self.model_dump_json(indent=1) + "\n", "session file")
        return path

    @classmethod
    def load(cls, path: Path | str) -> Session:
        """The session in the file ``path``; ConfigError (exit 2) for a file that is missing,
        unreadable, not JSON, nested deeper than ``finder.limits.MAX_JSON_DEPTH``, of another
        session version, or not a session."""
        from pydantic import ValidationError

        from finder.errors import ConfigError
        from finder.limits import loads_json, read_text_file

        path = Path(path)
        new = f"start one: finder session new {path} --scene DIR (--force to replace a bad file)"
        text = read_text_file(path, "session file", "pass the session's JSON file", missing_fix=new)
        data = loads_json(text, f"session file {path}", new)
        if not isinstance(data, dict):
            raise ConfigError(f"session file {path} holds a JSON {type(data).__name__}, not a session object", new)
        version = data.get("version", SESSION_VERSION)
        if version != SESSION_VERSION:
            raise ConfigError(
                f"session file {path} is of session version {version!r:.20}; "
                f"this finder reads version {SESSION_VERSION}",
                new,
            )
        try:
            return cls.model_validate(data)
        except ValidationError as e:
            first = e.errors()[0]
            where = ".".join(map(str, first["loc"])) or "session"
            raise ConfigError(f"session file {path} is not a finder session: {where}: {first['msg']}", new) from None

    @classmethod
    def open(cls, path: Path | str, scene: str | None = None) -> Session:
        """The session at ``path``, or a new one when the file does not exist."""
        p = Path(path)
        return cls.load(p) if p.exists() else cls(scene=scene)

    # ------------------------------------------------------------ updates
    def record(
        self,
        result: FinderResult,
        query: str,
        *,
        step: int | None = None,
        step_label: str | None = None,
        role: str = "object",
    ) -> HistoryEntry | None:
        """Add a found result to the history (and return the entry); not-found results add nothing."""
        if result.status != "found" or result.centroid is None:
            return None
        ev = result.evidence
        name = V.canonical(result.label or "") or (result.label or "object")
        entry = HistoryEntry(
            name=name if any(c.isalnum() for c in name) else "object",
            query=query,
            step=step,
            step_label=step_label,
            position=result.centroid,
            bbox_min=result.bbox_min,
            bbox_max=result.bbox_max,
            room=ev.room_binding.room if ev is not None else None,
            color=ev.color_name if ev is not None else None,
            first_seen=result.first_seen,
            last_seen=result.last_seen,
            views=list(result.views[:8]),
            candidate_key=result.candidate_key,
            confidence=result.confidence,
            role=role,
            resolved_at=_dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
            evidence=result.reason[:200],
        )
        self.add(entry)
        return entry

    def record_answer(self, asked: FinderResult, answered: FinderResult | None = None) -> HistoryEntry | None:
        """Keep the question of ``asked`` (a "needs_clarification" result) and, when ``answered``
        (the result the answer ended at) is found, the chosen option, recorded as any found result."""
        chosen = next((o.number for o in asked.options if answered and o.candidate_key == answered.candidate_key), None)
        self.asked = AskedQuestion(
            query=asked.query, question=asked.question or "", options=list(asked.options), chosen=chosen
        )
        return self.record(answered, asked.query) if answered is not None else None

    def other(self) -> ClarifyOption | None:
        """The option of the last question that "the other one" means: the one not chosen when the
        question offered two; None when no question was answered, or several are left."""
        if self.asked is None or self.asked.chosen is None:
            return None
        rest = [o for o in self.asked.options if o.number != self.asked.chosen]
        return rest[0] if len(rest) == 1 else None

    def add(self, entry: HistoryEntry) -> None:
        self.history.append(entry)
        if entry.role == "held":
            self.holding = len(self.history) - 1
        if entry.room and entry.room not in self.selected_regions:
            self.selected_regions.append(entry.room)
        if entry.name not in self.mentioned_entities:
            self.mentioned_entities.append(entry.name)

    def mention(self, *entities: str) -> None:
        for e in entities:
            if e and e not in self.mentioned_entities:
                self.mentioned_entities.append(e)

    # ------------------------------------------------------------ lookups
    def last(self, category: str | None = None, role: str | None = None) -> HistoryEntry | None:
        """The latest entry (of ``category`` / ``role`` when given)."""
        key = (V.canonical(category) or category) if category else None
        for e in reversed(self.history):
            if (key is None or e.name == key) and (role is None or e.role == role):
                return e
        return None

    def first(self, category: str) -> HistoryEntry | None:
        key = V.canonical(category) or category
        return next((e for e in self.history if e.name == key), None)

    @property
    def held(self) -> HistoryEntry | None:
        return self.history[self.holding] if self.holding is not None and self.holding < len(self.history) else None

    def resolved_objects(self, referent: HistoryEntry | None = None) -> list[ResolvedObject]:
        """The history as ``FinderRequest.resolved_objects``; ``referent`` goes last (the planner
        resolves "it" to the last one)."""
        order = [e for e in self.history if e is not referent] + ([referent] if referent is not None else [])
        return [
            ResolvedObject(
                name=e.name,
                position=e.position,
                room=e.room,
                step=e.step,
                candidate_key=e.candidate_key,
                bbox_min=e.bbox_min,
                bbox_max=e.bbox_max,
            )
            for e in order
        ]

    def memory_hints(self) -> list[MemoryHint]:
        """Every resolved object as a memory hint (where it was seen; a hint, not truth)."""
        return [
            MemoryHint(label=e.name, position=e.position, room=e.room, frame_indices=e.views, source="session")
            for e in self.history
            if e.position is not None
        ]

    def summary_lines(self) -> list[str]:
        """Short lines for ``FinderRequest.session_context`` (and the LLM planner's prompt)."""
        out = []
        for e in self.history[-6:]:
            where = f" in the {e.room}" if e.room else ""
            pos = f" at ({e.position[0]:.2f}, {e.position[1]:.2f}, {e.position[2]:.2f})" if e.position else ""
            step = f"step {e.step}: " if e.step is not None else ""
            out.append(f"{step}{e.name}{where}{pos}")
        return out

    def to_dict(self) -> dict[str, Any]:
        return json.loads(self.model_dump_json())
