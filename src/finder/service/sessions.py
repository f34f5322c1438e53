"""Sessions: what a conversation resolved so far, injected into its later requests.

A request with a ``session_id`` gets the session's found objects prepended to
``FinderRequest.resolved_objects`` and the entities mentioned so far prepended to
``session_context``; its own ``mentioned_entities`` join the session's list when it is submitted,
and a found result appends a SessionObject (label, position, room, views, the query, the time).
Sessions are bounded in number (least recently used evicted) and in history (oldest dropped).
"""

from __future__ import annotations

import threading
import time
import uuid
from collections import OrderedDict

from finder.service.models import ServiceError, SessionMemory, SessionObject
from finder.state import FinderRequest, FinderResult


class SessionStore:
    def __init__(self, max_sessions: int = 256, max_history: int = 32):
        self.max_sessions = max_sessions
        self.max_history = max_history
        self._items: OrderedDict[str, SessionMemory] = OrderedDict()
        self._lock = threading.Lock()

    def create(self) -> SessionMemory:
        mem = SessionMemory(id=uuid.uuid4().hex, created_at=time.time())
        with self._lock:
            self._items[mem.id] = mem
            while len(self._items) > self.max_sessions:
                self._items.popitem(last=False)
            return mem.model_copy(deep=True)

    def _get(self, session_id: str) -> SessionMemory:
        mem = self._items.get(session_id)
        if mem is None:
            raise ServiceError(
                404,
                f"unknown session {session_id!r:.80} (expired or never created)",
                "session_id",
                fix="create one with POST /v1/sessions and pass its id",
            )
        self._items.move_to_end(session_id)
        return mem

    def get(self, session_id: str) -> SessionMemory:
        with self._lock:
            return self._get(session_id).model_copy(deep=True)

    def inject(self, session_id: str, request: FinderRequest) -> FinderRequest:
        """``request`` with the session's memory injected (the session is not changed)."""
        with self._lock:
            mem = self._get(session_id)
            resolved = [o.resolved() for o in mem.history]
            context = [m for m in mem.mentioned if m not in request.session_context]
        return request.model_copy(
            update={
                "resolved_objects": [*resolved, *request.resolved_objects],
                "session_context": [*context, *request.session_context],
            }
        )

    def mention(self, session_id: str, entities: list[str]) -> None:
        """Remember a submitted request's mentioned entities (oldest dropped beyond the bound)."""
        with self._lock:
            mem = self._items.get(session_id)
            if mem is None:
                return
            mem.mentioned.extend(e for e in dict.fromkeys(entities) if e not in mem.mentioned)
            del mem.mentioned[: max(0, len(mem.mentioned) - self.max_history)]

    def record(self, session_id: str, job_id: str, request: FinderRequest, result: FinderResult) -> None:
        """Append a found result to the session's history (a session evicted meanwhile is skipped)."""
        if result.status != "found":
            return
        room = result.evidence.room_binding.room if result.evidence is not None else None
        with self._lock:
            mem = self._items.get(session_id)
            if mem is None:
                return
            mem.history.append(
                SessionObject(
                    name=result.label or request.query,
                    position=result.centroid,
                    room=room or request.room,
                    step=(mem.history[-1].step or 0) + 1 if mem.history else 0,
                    candidate_key=result.candidate_key,
                    query=request.query,
                    views=list(result.views),
                    time=time.time(),
                    job_id=job_id,
                )
            )
            del mem.history[: max(0, len(mem.history) - self.max_history)]
