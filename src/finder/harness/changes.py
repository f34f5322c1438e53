"""Questions about what changed over a recorded day, read from the question and answered by looking.

:func:`read_change` reads a question by its cue words (no template of the question generator):
what moved (between two times, or since one), what is new since a time, where an object was before
it moved, which of two rooms has more of a category, and whether an object ever left a room (or,
asked the other way round, stayed in it). Times are clock times ("8:00", "7 pm") or parts of the
day ("this morning"); each names the recording segment (visit) that holds or last started before it.

Answers come from the recording: "what moved" / "what is new" compare the *inventories* of two
segments (every small category of the shared vocabulary detected in the segment's frames and lifted
by the configured candidate builder: :func:`inventory`); "before it moved" and "did it leave" ground
the object once per segment (the session records every result, so the object is followed across
visits), and "which room has more" counts the latest segment's inventory per room.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from finder.harness.answers import Answer
from finder.language import vocab as V
from finder.state import FinderResult, TimeWindow

if TYPE_CHECKING:
    from finder.api import Finder
    from finder.harness.qa import Segment, _Asker
    from finder.scene import Scene

NEAR_M = 0.4  # two sightings of one category this close are one object in one place
MOVED_M = 0.5  # a grounded object this far from where it is now was elsewhere
INVENTORY_FRAMES = 90  # most frames of a segment the inventory detects in

CHANGE_CUES: list[tuple[str, str]] = [
    ("before_move", r"\bbefore (?:it|they|somebody|someone|anybody|anyone|you|i|we) (?:was |were |got |had )?(?:been )?mov"
     r"|\boriginally\b|\bat first\b|\bused to (?:be|stand|sit|lie)\b|\bin the first place\b"),
    ("room_more", r"\bmore\b.+\bor\b"),
    ("ever_left", r"\b(?:leave|left|out of|away from)\b.*\b(?:ever|any (?:time|point|moment)|today)\b"
     r"|\bever (?:leave|left|been out)\b|\b(?:stay|stayed|remain|remained)\b|\b(?:all|the whole|the entire) day\b"),
    ("new_since", r"^(?:what|which)\b.*(?:\bnew\b|\bappeared?\b|\bshowed up\b|\bturned up\b|\bnot there\b|\bwasn'?t there\b)"),
    ("what_moved", r"^(?:what|which)\b.*(?:\bmoved?\b|\bchanged? (?:place|position)s?\b|\bin (?:another|a different) place\b"
     r"|\bsomewhere else\b)"),
]  # fmt: skip
_STAY = re.compile(r"\b(?:stay|stayed|remain|remained|all day|whole day|entire day|always)\b")
_CLOCK = re.compile(r"\b(\d{1,2})(?::(\d{2}))?\s*(am|pm|a\.m\.|p\.m\.)?(?=[\s,?]|$)")
_PART = re.compile(r"\b(?:this|the|in the)\s+(morning|afternoon|evening)\b|\b(tonight|noon|midday)\b")
PARTS = {"morning": (5, 12), "afternoon": (12, 17), "evening": (17, 24), "tonight": (17, 24), "noon": (11, 14)}
PARTS["midday"] = PARTS["noon"]


@dataclass
class ChangeQuestion:
    kind: str
    object: str = ""  # "the red mug" (a category for room_more)
    rooms: list[str] = field(default_factory=list)  # scene room names the question names, in order
    times: list[tuple[str, str]] = field(default_factory=list)  # ("clock", "08:00") | ("part", "morning")
    inverse: bool = False  # ever_left asked as "did it stay": yes means it never left


def read_change(text: str, scene: Scene) -> ChangeQuestion | None:
    """The change question ``text`` asks (module docstring), or None for any other question."""
    t = re.sub(r"\s+", " ", text.strip().lower().rstrip("?.! "))
    kind = next((k for k, cue in CHANGE_CUES if re.search(cue, t)), None)
    if kind is None:
        return None
    q = ChangeQuestion(kind, rooms=_rooms_in(t, scene), times=_times(t))
    if kind == "room_more":
        m = re.search(r"\bmore\s+(.+?)(?:[,:;]|\s+(?:in|now|there|or|the|than|between)\b|$)", t)
        q.object = V.singular_phrase(m.group(1)) if m else ""
        return q if len(q.rooms) >= 2 and q.object else None
    if kind in ("before_move", "ever_left"):
        q.object = _object_of(t, kind, q.rooms)
        q.inverse = kind == "ever_left" and bool(_STAY.search(t)) and not re.search(r"\bever (?:leave|left)\b", t)
        return q if q.object and (kind == "before_move" or q.rooms) else None
    return q


def _rooms_in(t: str, scene: Scene) -> list[str]:
    """The scene's rooms named in ``t`` ("living room" -> living_room), in the order said; a name
    inside a longer one ("bedroom" in "bedroom 2") is the longer one's."""
    spans = []
    for r in scene.rooms:
        for m in re.finditer(r"\b" + re.escape(r.name.replace("_", " ")) + r"\b", t):
            spans.append((m.start(), m.end(), r.name))
    keep = [a for a in spans if not any(b != a and b[0] <= a[0] and a[1] <= b[1] for b in spans)]
    return list(dict.fromkeys(name for _, _, name in sorted(keep)))


def _times(t: str) -> list[tuple[str, str]]:
    out: list[tuple[int, tuple[str, str]]] = []
    for m in _CLOCK.finditer(t):
        if m.group(2) is None and m.group(3) is None:
            continue  # a bare number is no time
        hour, half = int(m.group(1)), m.group(3) or ""
        if half:
            hour = hour % 12 + (12 if half.startswith("p") else 0)
        out.append((m.start(), ("clock", f"{hour:02d}:{m.group(2) or '00'}")))
    for m in _PART.finditer(t):
        out.append((m.start(), ("part", m.group(1) or m.group(2))))
    return [x for _, x in sorted(out)]


def _object_of(t: str, kind: str, rooms: list[str]) -> str:
    """The object phrase of a before_move / ever_left question."""
    t = re.sub(r"^(?:(?:can|could) you tell me\s+)?(?:where|did|does|has|have|had|was|were|is|are)\s+", "", t)
    t = re.sub(r"^(?:did|was|were|had)\s+", "", t)
    if kind == "before_move":
        t = re.sub(r"\s+(?:before|originally|at first|used to|in the first place)\b.*$", "", t)
        t = re.sub(r"\s+(?:stand|sit|lie|lay|be|stay|go)$", "", t)
    else:
        t = re.sub(r"\s+(?:ever|been|in|inside|stay|stayed|remain|remained|leave|left|out of|away)\b.*$", "", t)
    return t.strip()


def segment_of(scene: Scene, segs: list[Segment], ref: tuple[str, str]) -> int | None:
    """The segment a time names: the one holding a clock time or last started before it (a minute's
    slack); for a part of the day the first segment starting in it."""
    from finder.harness.qa import _seconds

    kind, value = ref
    if kind == "clock":
        t = _seconds(scene, value)
        before = [k for k, s in enumerate(segs) if s.start <= t + 60.0]
        return before[-1] if before else 0
    lo, hi = PARTS[value]
    start = (scene.day.start_clock if scene.day is not None else None) or "00:00"
    from finder.harness.clock import clock_seconds

    t0 = clock_seconds(start)
    inside = [k for k, s in enumerate(segs) if lo * 3600 <= t0 + s.start < hi * 3600]
    return inside[0] if inside else None


# ---------------------------------------------------------------- inventories
@dataclass
class Seen:
    """One object of a segment's inventory."""

    category: str
    centroid: tuple[float, float, float]
    color: str | None
    room: str | None
    score: float


_INVENTORIES: dict[tuple, list[Seen]] = {}


def inventory_frames(seg: Segment) -> list[int]:
    """The frames of segment ``seg`` its inventory detects in: at most ``INVENTORY_FRAMES``, evenly spread."""
    return list(seg.frames[:: max(1, math.ceil(len(seg.frames) / INVENTORY_FRAMES))])


def inventory(finder: Finder, scene: Scene, seg: Segment) -> list[Seen]:
    """The small objects seen in segment ``seg`` (cached per scene, segment and Finder)."""
    key = (id(finder), id(scene), scene.name, seg.start, seg.end)
    if key in _INVENTORIES:
        return _INVENTORIES[key]
    from finder.evidence.color import candidate_color
    from finder.evidence.relations import same_object
    from finder.harness.surfaces import portable_categories
    from finder.plan.rooms import room_at
    from finder.stages import PhraseQuery

    frames = inventory_frames(seg)
    queries = [PhraseQuery(c, "primary", c) for c in portable_categories()]
    stages = finder.stages
    dets = stages.detector.detect(scene, frames, queries)
    stages.candidates.reset()
    cands = stages.candidates.build(scene, dets, finder.config, 0)
    stages.candidates.reset()
    cands.sort(key=lambda c: -c.score * min(1.0, c.n_views / 2))
    kept: list = []
    for c in cands:
        if not any(same_object(c, k) for k in kept):
            kept.append(c)
    out = []
    for c in kept:
        colour, _ = candidate_color(scene, c, (c.representative_views or c.frame_indices)[:4])
        cat = V.canonical(c.target) or c.target
        out.append(Seen(cat, c.centroid, colour, room_at(c.centroid, scene), c.score * min(1.0, c.n_views / 2)))
    if len(_INVENTORIES) > 64:
        _INVENTORIES.clear()
    _INVENTORIES[key] = out
    return out


def _near(s: Seen, inv: list[Seen]) -> bool:
    return any(o.category == s.category and math.dist(o.centroid, s.centroid) <= NEAR_M for o in inv)


def changed_between(before: list[Seen], after: list[Seen], looked=None) -> tuple[list[Seen], list[Seen]]:
    """(moved, new): objects of ``after`` not where anything of their category was in ``before``
    (and whose place ``looked(seen)`` says the earlier segment saw, when given); moved when a place
    of the category was emptied since (the same colour first: a dark room changes colours), or when
    the category holds no more objects than before (a pillow moved off a bed where another pillow
    stays near its old place: no place looks emptied, yet nothing of its kind is new); new
    otherwise. Best scored first."""
    left = [b for b in before if not _near(b, after)]  # places emptied since
    grew = {
        c: sum(a.category == c for a in after) - sum(b.category == c for b in before)
        for c in {a.category for a in after}
    }
    moved: list[Seen] = []
    new: list[Seen] = []
    for s in sorted(after, key=lambda s: -s.score):
        if _near(s, before) or (looked is not None and not looked(s)):
            continue
        same = [b for b in left if b.category == s.category]
        if same or grew[s.category] <= 0:
            moved.append(s)
        else:
            new.append(s)
            grew[s.category] -= 1
    moved.sort(key=lambda s: not any(b.category == s.category and b.color == s.color for b in left))
    return moved, new


def _looked(scene: Scene, seg: Segment):
    """Whether the frames segment ``seg``'s inventory searched (``inventory_frames``) saw the place
    of a sighting (at least two of them): an object the inventory had no view of is not new."""
    import numpy as np

    from finder.scene.views import frames_viewing

    searched = inventory_frames(seg)

    def looked(s: Seen) -> bool:
        return len(frames_viewing(scene, np.asarray([s.centroid]), 0.1, 4, only=searched)) >= 2

    return looked


# ---------------------------------------------------------------- answers
def answer_change(asker: _Asker, cq: ChangeQuestion, segs: list[Segment]) -> Answer:
    """The answer to change question ``cq`` (module docstring); ``asker`` runs the requests."""
    ans = asker.ans
    ans.evidence.append(f"change question {cq.kind}: object {cq.object!r}, rooms {cq.rooms}, times {cq.times}")
    if not segs:
        return ans
    if cq.kind in ("what_moved", "new_since"):
        return _compare(asker, cq, segs)
    if cq.kind == "room_more":
        return _room_more(asker, cq, segs)
    if cq.kind == "ever_left":  # per visit: over the whole home, else inside the room (qa._room_in)
        from finder.harness.qa import _room_in

        room = cq.rooms[0] if cq.rooms else None
        if not asker.inject:  # isolated: the one request's room
            return _ever_left(ans, cq, [_room_of(r) for r in _per_segment(asker, segs)])
        return _ever_left(ans, cq, [_room_in(asker, s, room) for s in segs])
    return _before_move(ans, _per_segment(asker, segs))


def _compare(asker: _Asker, cq: ChangeQuestion, segs: list[Segment]) -> Answer:
    ans = asker.ans
    idx = [k for k in (segment_of(asker.scene, segs, r) for r in cq.times) if k is not None]
    a = idx[0] if idx else 0
    b = idx[1] if len(idx) > 1 and idx[1] > a else len(segs) - 1
    if a >= b:
        a, b = max(0, b - 1), b
    before, after = (inventory(asker.finder, asker.scene, segs[k]) for k in (a, b))
    asker.ans.requests += 2
    moved, new = changed_between(before, after, _looked(asker.scene, segs[a]))
    pick = moved if cq.kind == "what_moved" else new
    ans.evidence.append(
        f"segments {a} -> {b}: {len(before)} / {len(after)} objects; moved "
        + (", ".join(s.category for s in moved) or "none")
        + "; new "
        + (", ".join(s.category for s in new) or "none")
    )
    if not pick and cq.kind == "what_moved":
        pick = new  # a move the inventory read as a new object is still what changed
    ans.value = pick[0].category if pick else None
    if pick:
        ans.position, ans.room = pick[0].centroid, pick[0].room
    return ans


def _room_more(asker: _Asker, cq: ChangeQuestion, segs: list[Segment]) -> Answer:
    ans = asker.ans
    key = V.canonical(cq.object) or cq.object
    inv = inventory(asker.finder, asker.scene, segs[-1])
    asker.ans.requests += 1
    rooms = cq.rooms[:2]
    count = {
        r: [s.score for s in inv if s.room == r and (s.category == key or s.category.endswith(" " + key))]
        for r in rooms
    }
    ans.evidence.append("now: " + ", ".join(f"{len(v)} in the {r}" for r, v in count.items()))
    ans.value = max(rooms, key=lambda r: (len(count[r]), sum(count[r])))
    ans.room = str(ans.value)
    return ans


def _per_segment(asker: _Asker, segs: list[Segment]) -> list[FinderResult | None]:
    """The object grounded in every segment, oldest first: the found result, or None."""
    out: list[FinderResult | None] = []
    for k, s in enumerate(segs):
        w = TimeWindow(start=s.start, end=s.end, mode="restrict", reason=f"visit {k + 1}")
        res = asker.run(asker.request(w))
        out.append(res if res is not None and res.status == "found" and res.centroid is not None else None)
    return out


def _room_of(r: FinderResult | None) -> str | None:
    return r.evidence.room_binding.room if r is not None and r.evidence is not None else None


def _before_move(ans: Answer, found: list[FinderResult | None]) -> Answer:
    """Where the object was before it moved: the latest earlier sighting away from where it is now
    (none: its first sighting)."""
    seen = [r for r in found if r is not None and r.centroid is not None]
    if not seen:
        return ans
    now = seen[-1].centroid
    assert now is not None
    earlier = next((r for r in reversed(seen[:-1]) if r.centroid and math.dist(r.centroid, now) > MOVED_M), None)
    pick = earlier or seen[0]
    ans.position = pick.centroid
    ans.room = _room_of(pick)
    ans.value = ans.room
    ans.evidence.append(
        "the place before: " + ("an earlier visit's" if earlier else "no move seen, the first sighting")
    )
    return ans


def _ever_left(ans: Answer, cq: ChangeQuestion, rooms: list[str | None]) -> Answer:
    """Whether the object was ever elsewhere (or not there) after it was first seen in the room
    (``rooms``: where it was in each visit, oldest first; None: not found)."""
    room = cq.rooms[0]
    first = next((k for k, r in enumerate(rooms) if r == room), None)
    if first is None:
        left = any(r is not None for r in rooms)  # only ever seen elsewhere
    else:
        left = any(r != room for r in rooms[first:])  # elsewhere, or not there, after it was in the room
    ans.evidence.append("rooms per visit: " + ", ".join(r or "-" for r in rooms))
    ans.value = "yes" if left != cq.inverse else "no"
    return ans


def colour_over_visits(asker: _Asker, segs: list[Segment], room: str | None) -> Answer:
    """ "what colour is X": X grounded in every visit (newest first) and the colour most visits
    show (a room left dark in one visit changes how it looks there); ties go to the newest."""
    from collections import Counter

    ans = asker.ans
    seen: list[str] = []
    first: FinderResult | None = None
    for k in range(len(segs) - 1, -1, -1):
        s = segs[k]
        w = TimeWindow(start=s.start, end=s.end, mode="restrict", reason=f"visit {k + 1}")
        res = asker.run(asker.request(w, room))
        if res is None or res.status != "found" or res.evidence is None or not res.evidence.color_name:
            continue
        first = first or res
        seen.append(res.evidence.color_name)
    if first is None:
        return ans
    votes = Counter(seen)
    best = max(votes.values())
    ans.value = next(c for c in seen if votes[c] == best)  # the newest of the most seen
    ans.position, ans.room = first.centroid, _room_of(first)
    ans.evidence.append("colours per visit, newest first: " + ", ".join(seen))
    return ans
