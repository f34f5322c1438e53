"""Object-centric QA: a question -> grounding requests with injected constraints -> a typed answer.

:func:`parse_question` reads the question's kind, object phrase and constraints (a clock time ->
a ``TimeWindow``; "before I last went to the bedroom" -> a window ending at the first frame of the
last visit in the bedroom; a room -> ``FinderRequest.room``); the object becomes a mentioned
entity. :func:`answer_question` then runs one or more grounding requests, newest recording segment
first (segments: the recording split where the timestamps jump by more than ``gap_s``), each with a
*restricting* time window, and answers from the first found result (its position, ``last_seen``,
evidence card colour and room binding, or the cards of its accepted loop for counts).
``inject=False`` is the isolated baseline: one request with the question's object phrase, no time
window, answered from that one result. Two kinds look at every segment: "how long was X in R"
(where X is in each segment: ``_room_in``) and "when did I last see the <colour> X" (the object
followed by place and colour over the segments: ``finder.harness.tracks``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from finder.errors import FinderError
from finder.harness.answers import Answer
from finder.harness.session import Session
from finder.language import vocab as V
from finder.state import FinderRequest, FinderResult, TimeWindow

if TYPE_CHECKING:
    from collections.abc import Callable

    from finder.api import Finder
    from finder.scene import Scene

_ROOM = r"(?:the\s+)?(?P<room>[a-z][a-z ]*?)"
PATTERNS: list[tuple[str, str]] = [
    ("where_at_time", r"^where (?:was|were) (?P<obj>.+?) at (?P<clock>\d{1,2}:\d{2})"),
    ("where_before", r"^where (?:was|were) (?P<obj>.+?) before i (?:last )?went to " + _ROOM + r"$"),
    ("where_now", r"^where (?:is|are) (?P<obj>.+?)(?: now)?$"),
    ("when_last_seen", r"^when did i (?:last )?see (?P<obj>.+?)(?: last)?$"),
    ("how_long", r"^how long (?:was|were) (?P<obj>.+?) in " + _ROOM + r"$"),
    ("color", r"^what colou?r is (?P<obj>.+?)$"),
    ("which_room", r"^which room is (?P<obj>.+?) in(?: now)?$"),
    ("what_on", r"^what is on (?P<obj>.+?)$"),
    ("is_there", r"^is there (?:a|an|any) (?P<obj>.+?) in " + _ROOM + r"$"),
    ("count", r"^how many (?P<obj>.+?) (?:are|is) (?:there )?in " + _ROOM + r"$"),
]


@dataclass
class ParsedQuestion:
    kind: str
    object: str  # "the red mug"
    room: str | None = None
    clock: str | None = None
    event_room: str | None = None


@dataclass
class Segment:
    start: float
    end: float
    frames: list[int] = field(default_factory=list)


# the general reading: the question's kind from cue words anywhere, in this order
KIND_CUES: list[tuple[str, str]] = [
    ("count", r"\bhow many\b|\bnumber of\b"),
    ("how_long", r"\bhow long\b|\bhow much time\b"),
    ("when_last_seen", r"\b(?:when|what time)\b.*\b(?:see|seen|saw|spot|spotted|notice|noticed)\b|\blast time\b"),
    ("color", r"\b(?:what|which) colou?r\b"),
    ("which_room", r"\b(?:which|what) room\b"),
    ("what_on", r"\bwhat(?: is|s)? (?:on|on top of|lying on|sitting on)\b"),
    (
        "is_there",
        r"^(?:is|are) there\b|^(?:is|are|was|were) (?:the|my|a|an|any)\b.*\b(?:in|inside)\b|^(?:do|did) (?:i|we|you) have\b",
    ),
]
_LEAD_Q = (
    r"^(?:(?:can|could) you (?:tell me|say)\s+)?(?:please\s+)?"
    r"(?:how many|how long (?:was|were|did|has|have)?|when was the (?:last )?time (?:i|we|you) (?:saw|spotted|noticed)|"
    r"(?:when|what time) did (?:i|we|you) (?:last )?"
    r"(?:see|spot|notice)|what colou?r (?:is|are|was|were)|which colou?r (?:is|are|was)|(?:which|what|in which) room "
    r"(?:is|are|was|were|has|have)|is there (?:a|an|any)|are there (?:any)?|is|are|was|were|where (?:is|are|was|were|"
    r"did (?:i|we) (?:leave|put|see))|have (?:you|i) seen|did (?:you|i) see|do (?:i|we|you) have)\s+"
)
_CLOCK = re.compile(r"\b(?:at|around|about)\s+(\d{1,2})(?::(\d{2}))?\s*(am|pm|a\.m\.|p\.m\.)?(?=\s|$)")
_BEFORE = re.compile(
    r"\bbefore (?:i|we) (?:last )?(?:went|walked|got|came|was|were)\s+(?:into|inside|back to|in|to)?\s*(?:the )?(?P<room>.+)$"
)
_TRAIL = re.compile(r"\b(?:now|still|currently|last|anywhere|today|been|this (?:morning|afternoon|evening))\b")
_ON = re.compile(r"\bwhat(?: is|s)? (?:on top of|lying on|sitting on|on)\s+")


def _general(t: str) -> ParsedQuestion:
    """Questions the templates do not match: the kind from ``KIND_CUES``, a clock time ("at 10:30",
    "around 7 pm"), an event ("before I went to the bedroom"), and the object and room read by
    Finder's own query parser from what remains."""
    from finder.plan.parse import parse_query  # the harness sits above the planner

    event = clock = None
    m = _BEFORE.search(t)
    if m:
        event, t = m.group("room").strip(), t[: m.start()].strip()
    c = _CLOCK.search(t)
    if c:
        hour, half = int(c.group(1)), c.group(3) or ""
        if half:  # "7 pm" -> 19, "12 am" -> 0; a bare hour is taken as said
            hour = hour % 12 + (12 if half.startswith("p") else 0)
        clock, t = f"{hour:02d}:{c.group(2) or '00'}", (t[: c.start()] + t[c.end() :]).strip()
    kind = next((k for k, cue in KIND_CUES if re.search(cue, t)), None)
    if kind is None:
        kind = "where_before" if event else ("where_at_time" if clock else "where_now")
    on = _ON.search(t) if kind == "what_on" else None
    rest = t[on.end() :] if on else re.sub(_LEAD_Q, "", t)
    obj = re.sub(r"\s+", " ", _TRAIL.sub(" ", rest)).strip()
    obj = re.sub(r"\s+(?:did (?:you|i|we) (?:see|spot)|(?:are|is) there|do you see)\b", "", obj).strip()
    parsed = parse_query(obj)
    room = parsed.hard_rooms[0] if parsed.hard_rooms else None
    if room:  # the room is a constraint of the question, not part of the object's description
        obj = re.sub(r"\s+(?:in|inside|within|of)\s+(?:the\s+)?" + re.escape(room) + r"\b.*$", "", obj).strip()
    if kind == "count":
        obj = V.singular_phrase(obj)
    if kind == "where_before":
        return ParsedQuestion(kind, obj, event_room=event)
    return ParsedQuestion(kind, obj, room=room, clock=clock, event_room=event)


def parse_question(text: str) -> ParsedQuestion:
    """The question's kind, object phrase and constraints: the exact templates first, then the
    general cue-word reading (``_general``) for other wordings."""
    t = re.sub(r"\s+", " ", text.strip().lower().rstrip("?.! "))
    for kind, pat in PATTERNS:
        m = re.match(pat, t)
        if m:
            g = m.groupdict()
            obj = g["obj"].strip()
            if kind == "count":
                obj = V.singular_phrase(obj)
            room = g.get("room")
            if kind == "where_before":
                return ParsedQuestion(kind, obj, event_room=room)
            return ParsedQuestion(kind, obj, room=room, clock=g.get("clock"))
    return _general(t)


def segments(scene: Scene, gap_s: float = 300.0) -> list[Segment]:
    """The recording split at timestamp jumps over ``gap_s`` (visits), in time order."""
    fr = sorted((f for f in scene.frames if f.timestamp is not None), key=lambda f: f.timestamp or 0.0)
    out: list[Segment] = []
    for f in fr:
        t = float(f.timestamp or 0.0)
        if out and t - out[-1].end <= gap_s:
            out[-1].end = t
            out[-1].frames.append(f.index)
        else:
            out.append(Segment(t, t, [f.index]))
    return out


def _room_name(scene: Scene, words: str | None) -> str | None:
    if not words:
        return None
    from finder.plan.rooms import resolve_room, scene_rooms

    found = resolve_room(words.replace(" ", "_"), scene_rooms(scene)) or resolve_room(words, scene_rooms(scene))
    return found[0] if found else words.replace(" ", "_")


def _seconds(scene: Scene, clock: str) -> float:
    from finder.harness.clock import clock_seconds

    start = (scene.day.start_clock if scene.day is not None else None) or "00:00"
    return clock_seconds(clock) - clock_seconds(start)


def _count(res: FinderResult, category: str, room: str | None) -> int:
    """Distinct accepted-loop cards of ``category`` (in ``room``) - what the loop's evidence shows."""
    if res.status != "found" or not res.trace:
        return 0
    key = V.canonical(category) or category
    ctx = next((s.context for s in reversed(res.trace) if s.context is not None), None)
    if ctx is None:
        return 1
    n = 0
    for c in ctx.cards:
        if (V.canonical(c.label) or c.label) != key:
            continue
        if room is not None and c.room_binding.room is not None and c.room_binding.room != room:
            continue
        n += 1
    return max(n, 1)


_ANSWER_TYPES = {
    "where_now": "position",
    "where_at_time": "position",
    "where_before": "position",
    "when_last_seen": "time",
    "how_long": "duration",
    "is_there": "yes_no",
    "count": "count",
}


_TRACKED = ("when_last_seen",)  # a where-question keeps the newest-first search (measured no better tracked)


def answer_question(
    finder: Finder,
    scene: Scene,
    question: str,
    *,
    session: Session | None = None,
    inject: bool = True,
    on_request=None,
) -> Answer:
    """Answer ``question`` with grounding requests through ``finder`` (see module docstring)."""
    from finder.harness.changes import read_change

    cq = read_change(question, scene)
    if cq is not None:  # what moved, what is new, before it moved, which room has more, did it leave
        return _change(finder, scene, question, cq, session, inject, on_request)
    pq = parse_question(question)
    atype = _ANSWER_TYPES.get(pq.kind, "attribute")
    room = _room_name(scene, pq.room)
    obj = pq.object
    query = obj if not (room and pq.kind in ("is_there", "count")) else f"{obj} in the {room.replace('_', ' ')}"
    ans = Answer(type=atype, evidence=[f"kind {pq.kind}, object {obj!r}" + (f", room {room}" if room else "")])
    from finder.plan.parse import parse_query

    head = parse_query(obj).primary
    bare = re.sub(r"^(the|a|an) ", "", obj)
    entity = (head.name if head is not None and head.name else None) or V.canonical(bare) or bare
    if session is not None and inject:
        session.mention(entity)
    asker = _Asker(finder, scene, question, query, entity, ans, session, inject, on_request)
    segs = segments(scene)
    if pq.kind == "how_long":
        return _how_long(asker, segs, room)
    if pq.kind == "color" and inject and len(segs) > 1:  # the colour most visits show
        from finder.harness.changes import colour_over_visits

        return colour_over_visits(asker, segs, room)
    windows: list[TimeWindow | None] = _windows(scene, pq, segs) if inject and segs else [None]
    want = head.attributes.color if head is not None else None
    if pq.kind in _TRACKED and want and len(windows) > 1:  # follow it by place and colour over visits
        from finder.harness.tracks import best_track

        res, used = best_track(asker, windows, want)
    else:
        res, used = _search(asker, windows, want)
    return _fill(asker, pq, res, used, room)


def _change(finder: Finder, scene: Scene, question: str, cq, session, inject: bool, on_request) -> Answer:
    """A change question (finder.harness.changes): the object grounded per recording segment, or
    the segments' inventories compared; isolated (``inject`` False): the recording as one segment."""
    from finder.harness.changes import answer_change

    atype = {"before_move": "position", "ever_left": "yes_no"}.get(cq.kind, "attribute")
    ans = Answer(type=atype)
    entity = V.canonical(re.sub(r"^(the|a|an) ", "", cq.object)) or cq.object or "object"
    if session is not None and inject and cq.object:
        session.mention(entity)
    asker = _Asker(finder, scene, question, cq.object or entity, entity, ans, session, inject, on_request)
    segs = segments(scene)
    if not inject and segs:
        segs = [Segment(segs[0].start, segs[-1].end, [i for s in segs for i in s.frames])]
    return answer_change(asker, cq, segs)


@dataclass
class _Asker:
    """One question's grounding requests: how each is made and run (counted in ``ans``)."""

    finder: Finder
    scene: Scene
    question: str
    query: str
    entity: str
    ans: Answer
    session: Session | None
    inject: bool
    on_request: Callable | None

    def run(self, req: FinderRequest) -> FinderResult | None:
        self.ans.requests += 1
        try:
            res = self.finder.find(self.scene, req)
        except FinderError as e:
            self.ans.evidence.append(f"request {req.query!r}: error {e}")
            return None
        if self.on_request is not None:
            self.on_request(req, res)
        if res.status == "found" and self.session is not None and self.inject:
            self.session.record(res, req.query)
        return res

    def request(self, w: TimeWindow | None, r: str | None = None) -> FinderRequest:
        if not self.inject:
            return FinderRequest(query=self.query)
        return FinderRequest(
            query=self.query,
            room=r,
            time_window=w,
            mentioned_entities=[self.entity],
            task_context=f"question: {self.question}",
            session_context=self.session.summary_lines() if self.session is not None else [],
        )


def _windows(scene: Scene, pq: ParsedQuestion, segs: list[Segment]) -> list[TimeWindow | None]:
    """The windows to try, newest first: the recording's segments, cut at the time the question names."""
    t_ref: float | None = None
    reason = ""
    if pq.kind == "where_at_time" and pq.clock:
        t_ref, reason = _seconds(scene, pq.clock), f"at {pq.clock}"
    elif pq.kind == "where_before" and pq.event_room:
        ev_room = _room_name(scene, pq.event_room)
        last = [s for s in segs if any(scene.frame(i).room == ev_room for i in s.frames)]
        if last:
            t_ref = min(scene.frame(i).timestamp or 0.0 for i in last[-1].frames if scene.frame(i).room == ev_room)
            t_ref -= 1e-3
            reason = f"before I last went to the {pq.event_room} (t={t_ref:.0f} s)"
    windows: list[TimeWindow | None] = []
    for s in reversed(segs):
        if t_ref is not None and s.start > t_ref:
            continue
        end = s.end if t_ref is None else min(s.end, t_ref)
        windows.append(TimeWindow(start=s.start, end=end, mode="restrict", reason=reason or "recording segment"))
    if pq.kind in ("is_there", "count", "color", "which_room", "what_on"):
        windows = windows[:1]  # "now": the latest segment only
    return windows


def _how_long(asker: _Asker, segs: list[Segment], room: str | None) -> Answer:
    """Minutes in ``room``: the object grounded in every segment over the whole home first (a
    request restricted to the room alone finds the room's nearest look-alike when the object is
    elsewhere: ``_room_in``), each segment it is in the room counting until the next one starts
    (isolated: one request)."""
    ans = asker.ans
    if not asker.inject:
        res = asker.run(asker.request(None))
        if res is None or res.status != "found":
            ans.value = 0.0
            return ans
        in_room = res.evidence is not None and res.evidence.room_binding.room == room
        ans.value = round(((res.last_seen or 0) - (res.first_seen or 0)) / 60.0, 1) if in_room else 0.0
        return ans
    total = 0.0
    rooms = [_room_in(asker, s, room) for s in segs]
    for k, (s, r) in enumerate(zip(segs, rooms, strict=True)):
        if r == room:
            total += (segs[k + 1].start if k + 1 < len(segs) else s.end) - s.start
    ans.evidence.append("rooms per visit: " + ", ".join(r or "-" for r in rooms))
    ans.value = round(total / 60.0, 1)
    ans.room = room
    return ans


def _room_in(asker: _Asker, s: Segment, room: str | None) -> str | None:
    """The room the object is in during segment ``s``: grounded over the whole home first; when
    that finds nothing, or one of another colour than asked, looked for inside ``room`` alone."""
    from finder.harness.changes import _room_of
    from finder.plan.parse import parse_query

    head = parse_query(asker.query).primary
    want = head.attributes.color if head is not None else None

    def usable(r: FinderResult | None) -> bool:
        got = r.evidence.color_name if r is not None and r.evidence is not None else None
        return r is not None and r.status == "found" and not (want and got and V.colour_level(got, want) == "mismatch")

    w = TimeWindow(start=s.start, end=s.end, mode="restrict", reason="recording segment")
    res = asker.run(asker.request(w))
    if usable(res):
        return _room_of(res)
    res = asker.run(asker.request(w, room)) if room else None
    return _room_of(res) if usable(res) else None


def _search(
    asker: _Asker, windows: list[TimeWindow | None], want_colour: str | None
) -> tuple[FinderResult | None, TimeWindow | None]:
    """The result to answer from and its window: newest window first; a colour mismatch looks
    earlier, and so does a near colour (a purple book for "the blue book"), which is kept unless an
    earlier window shows the asked colour."""
    ans = asker.ans

    def colour_of(r: FinderResult) -> str:
        """How the accepted card's colour matches the asked one (the judge accepts near colours)."""
        got = r.evidence.color_name if r.evidence is not None else None
        return V.colour_level(got, want_colour) if want_colour and got else "unclear"

    res = None
    used: TimeWindow | None = None
    near: tuple[FinderResult, TimeWindow | None] | None = None
    for k, w in enumerate(windows):
        res = asker.run(asker.request(w))
        if res is None or res.status != "found":
            continue
        level, more = colour_of(res), k + 1 < len(windows)
        span = f"window [{w.start:.0f}, {w.end:.0f}] s" if w is not None else "the recording"
        got = res.evidence.color_name if res.evidence is not None else None
        if more and level in ("mismatch", "partial"):
            ans.evidence.append(f"{span}: only a {got} one, looking earlier")
            if level == "partial" and near is None:
                near = (res, w)
            continue
        used = w
        if w is not None:
            ans.evidence.append(f"found in {span} ({w.reason})")
        break
    if near is not None and (res is None or res.status != "found" or colour_of(res) != "strong"):
        res, used = near
        ans.evidence.append(f"no {want_colour} one earlier: answering with the {colour_of(res)} colour match")
    return res, used


def _fill(
    asker: _Asker, pq: ParsedQuestion, res: FinderResult | None, used: TimeWindow | None, room: str | None
) -> Answer:
    """The answer of the question's kind from the result ``res`` (found in window ``used``)."""
    ans = asker.ans
    found = res is not None and res.status == "found"
    if pq.kind in ("is_there",):
        ans.value = "yes" if found else "no"
        return ans
    if pq.kind == "count":
        ans.value = _count(res, asker.entity, room) if res is not None and found else 0
        return ans
    if not found or res is None:
        return ans
    ev = res.evidence
    ans.position = res.centroid
    ans.room = ev.room_binding.room if ev is not None else None
    ans.time = res.last_seen
    if pq.kind == "what_on":
        from finder.harness.surfaces import objects_on

        on_it = objects_on(asker.finder, asker.scene, res, used)
        ans.value = on_it[0].category if on_it else None
        ans.evidence.append("on it: " + (", ".join(f"{o.category} ({o.score:.2f})" for o in on_it) or "nothing found"))
    elif pq.kind == "when_last_seen":
        ans.value = res.last_seen
    elif pq.kind == "color":
        ans.value = ev.color_name if ev is not None else None
    elif pq.kind == "which_room":
        ans.value = ans.room
    elif pq.kind.startswith("where"):
        ans.value = ans.room
    if _ANSWER_TYPES.get(pq.kind, "attribute") != "time":
        ans.time = None
    return ans
