"""OC-NaVQA-style object questions over a recorded day, with typed ground truth.

Kinds (``Question.kind``) and their answer types:

=================  =====================================================  ===========
kind               wording                                                answer
=================  =====================================================  ===========
where_now          where is the red mug?                                  position
where_at_time      where was the red mug at 12:31?                        position
where_before       where was the red mug before I last went to the bedroom?  position
when_last_seen     when did I last see the red mug?                       time
how_long           how long was the red mug in the kitchen?               duration
color              what colour is the mug in the kitchen?                 attribute
which_room         which room is the red mug in?                          attribute
what_on            what is on the coffee table?                           attribute (a category)
is_there           is there a mug in the kitchen?                         yes_no
count              how many mugs are in the kitchen?                      count
=================  =====================================================  ===========

Ground truth comes from the scene's ``object_timeline`` (:mod:`finder.world.days.visits`) and the
instance masks: "now" is the end of the recording; "at 12:31" the interval holding that time;
"before I last went to the bedroom" the place the object was last *seen* before the first frame
of the last visit that is in the bedroom; "last seen" the timestamp of the last frame showing at
least the QC pixel threshold of the object; durations the sum of the object's intervals in the
room (minutes). ``temporal`` marks questions whose answer depends on when (the object changed, or
the question names a time); questions over unchanged objects are the non-temporal control.
Questions are written to ``questions.jsonl``.
"""

from __future__ import annotations

import random
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from finder.harness.clock import format_clock
from finder.language.vocab import plural
from finder.scene.model import Scene
from finder.world.days.chains import changed_ids
from finder.world.days.visits import state_at, timeline
from finder.world.queries.qc import QCConfig

QuestionKind = Literal[
    "where_now",
    "where_at_time",
    "where_before",
    "when_last_seen",
    "how_long",
    "color",
    "which_room",
    "what_on",
    "is_there",
    "count",
    # the change kinds of question set version 3 (finder.world.days.change_questions)
    "what_moved",
    "new_since",
    "before_move",
    "room_more",
    "ever_left",
]
AnswerType = Literal["position", "time", "duration", "yes_no", "count", "attribute"]
ANSWER_TYPES: dict[str, AnswerType] = {
    "where_now": "position",
    "where_at_time": "position",
    "where_before": "position",
    "when_last_seen": "time",
    "how_long": "duration",
    "color": "attribute",
    "which_room": "attribute",
    "what_on": "attribute",
    "is_there": "yes_no",
    "count": "count",
    "what_moved": "attribute",
    "new_since": "attribute",
    "before_move": "position",
    "room_more": "attribute",
    "ever_left": "yes_no",
}
QUESTIONS_FILE = "questions.jsonl"
QUESTION_VERSION = 2  # 2: what_on questions; names and counts include more specific kinds
# 2: "what is on Y" accepts every visible object on Y, named or not (suites of tasks_version 2)
WHAT_ON_VERSION = 2


class Question(BaseModel):
    model_config = ConfigDict(extra="forbid")
    id: str
    scene: str
    question: str
    kind: QuestionKind
    answer_type: AnswerType
    temporal: bool = False
    target_id: int | None = None
    category: str = ""
    # typed answer: position -> None (see ``position``), time -> seconds, duration -> minutes,
    # yes_no -> "yes"/"no", count -> int, attribute -> str (a colour, room or category)
    answer: str | int | float | None = None
    accept: list[str] = Field(default_factory=list)  # other answers that count (what_on: any object on it)
    position: tuple[float, float, float] | None = None  # spatial supervision
    time: float | None = None  # temporal supervision (seconds since the day's start)
    room: str | None = None
    at: float | None = None  # the time the question names
    detail: dict[str, Any] = Field(default_factory=dict)


def kind_of(category: str, named: str) -> bool:
    """Whether an object of ``category`` answers to the name ``named``: the same category or a more
    specific kind of it (a floor lamp is a lamp, a coffee table a table), as a person reads names."""
    return category == named or category.endswith(" " + named)


def _name_of(scene: Scene, oid: int) -> str | None:
    """ "the red mug" when colour + category single it out in the whole recording, else "the mug"
    when the category does; None otherwise."""
    o = scene.object(oid)
    same = [p for p in scene.objects if kind_of(p.category, o.category)]
    col = o.attributes.get("color")
    if len(same) == 1:
        return f"the {o.category}"
    if col and sum(p.attributes.get("color") == col for p in same) == 1:
        return f"the {col} {o.category}"
    return None


def last_seen_frames(scene: Scene, qc: QCConfig) -> dict[int, list[int]]:
    """Per object the frames that show it at least at the QC pixel threshold, in time order."""
    from finder.world.queries.qc import instance_pixel_counts

    k = scene.color_intrinsics
    thr = qc.pixel_threshold(k.width, k.height, None)
    ts = {f.index: f.timestamp or 0.0 for f in scene.frames}
    out: dict[int, list[int]] = {}
    for oid, seen in instance_pixel_counts(scene).items():
        out[oid] = sorted((fi for fi, px in seen if px >= thr and fi in ts), key=lambda fi: ts[fi])
    return out


def generate_questions(
    scene: Scene,
    seed: int = 0,
    per_kind: int = 3,
    qc: QCConfig | None = None,
    what_on: bool = True,
    on_accepts_all: bool = False,
) -> list[Question]:
    """Up to ``per_kind`` questions of each kind (fewer where the scene offers fewer); ``what_on``
    False leaves that kind out (the question set of version 1). ``on_accepts_all`` (``WHAT_ON_VERSION``
    2): "what is on Y" accepts every object visible on Y at the end, also one whose category repeats
    in the home (a book on the sofa is on it though "the book" names no single one); the questions
    asked stay the same."""
    q = _Questions(scene, seed, per_kind, qc or QCConfig())
    q.on_accepts_all = on_accepts_all
    # the kinds in this order: each draws from the one random stream
    q.about_now("where_now", "where is {} now?", at=q.end)
    moved = [i for i in q.order(q.visible) if len(q.tl.get(i, [])) > 1]
    q.where_at_time(moved)
    q.where_before(moved)
    q.when_last_seen()
    q.how_long(moved)
    q.colour()
    q.about_now("which_room", "which room is {} in?")
    q.what_on(what_on)
    q.is_there_and_count()
    return q.out


class _Questions:
    """What the question kinds of ``generate_questions`` share: the day's timeline and visits, the
    frames showing each object, the random stream, and the questions written so far."""

    def __init__(self, scene: Scene, seed: int, per_kind: int, qc: QCConfig):
        self.scene, self.per_kind = scene, per_kind
        self.rng = random.Random(f"questions:{seed}:{scene.name}")
        self.tl = timeline(scene)
        day = scene.day
        self.clock0 = (day.start_clock if day is not None else None) or "00:00"
        visits = [v.as_dict() for v in day.visits] if day is not None and day.visits else []
        self.visits = visits or [
            {"visit": 0, "start": min(f.timestamp or 0.0 for f in scene.frames), "frames": [0, len(scene.frames) - 1]}
        ]
        self.end = float((day.end if day is not None else None) or max(f.timestamp or 0.0 for f in scene.frames))
        self.ts = {f.index: f.timestamp or 0.0 for f in scene.frames}
        self.seen = last_seen_frames(scene, qc)
        self.changed = changed_ids(scene)
        self.objs = {o.id: o for o in scene.objects if o.kind == "object"}
        self.named = {i: nm for i in self.objs if (nm := _name_of(scene, i))}
        self.visible = {i for i in self.named if len(self.seen.get(i, [])) >= qc.min_views}
        self.now = {i for i in self.visible if self.state(i, self.end) is not None}
        # every object shown well enough and present at the end, named or not
        self.present = {
            i for i in self.objs if len(self.seen.get(i, [])) >= qc.min_views and self.state(i, self.end) is not None
        }
        self.on_accepts_all = False
        self.out: list[Question] = []

    def state(self, i: int, t: float) -> dict[str, Any] | None:
        return state_at(self.scene, i, t, self.tl)

    def add(self, kind: QuestionKind, text: str, **kw: Any) -> None:
        self.out.append(
            Question(
                id=f"{self.scene.name}-qa{len(self.out):03d}",
                scene=self.scene.name,
                question=text,
                kind=kind,
                answer_type=ANSWER_TYPES[kind],
                **kw,
            )
        )

    def about(self, kind: QuestionKind, text: str, i: int, **kw: Any) -> None:  # a question about object i
        self.add(kind, text, target_id=i, category=self.objs[i].category, **kw)

    def placed(self, kind: QuestionKind, text: str, i: int, iv: dict[str, Any], **kw: Any) -> None:
        """A question about object i answered by interval iv: its room and place."""
        self.about(kind, text, i, answer=iv["room"], position=_pos(iv), room=iv["room"], **kw)

    def about_now(self, kind: QuestionKind, template: str, **kw: Any) -> None:
        """``template`` (``{}``: the object's name) over objects present at the end of the day."""
        for i in self.order(self.now)[: self.per_kind]:
            iv = self.state(i, self.end)
            assert iv is not None
            self.placed(kind, template.format(self.named[i]), i, iv, temporal=i in self.changed, **kw)

    def order(self, ids) -> list[int]:  # changed objects first: they make the questions temporal
        ids = sorted(ids)
        self.rng.shuffle(ids)
        return sorted(ids, key=lambda i: i not in self.changed)

    def where_at_time(self, moved: list[int]) -> None:
        """Where was X at a time: a moved object, a time inside or after one of its earlier intervals."""
        ts, rng = self.ts, self.rng
        for i in moved[: self.per_kind]:
            iv = self.tl[i][0]
            ok_frames = [fi for fi in self.seen[i] if iv["start"] <= ts[fi] <= iv["end"]]
            if not ok_frames:
                continue
            t = ts[ok_frames[-1]] + rng.uniform(60.0, 600.0)
            t = min(t, iv["end"] - 60.0)
            if t < iv["start"]:
                continue
            text = f"where was {self.named[i]} at {format_clock(t, self.clock0)}?"
            self.placed("where_at_time", text, i, iv, temporal=True, at=round(t, 1))

    def where_before(self, moved: list[int]) -> None:
        """Where was X before I last went to room R."""
        if len(self.visits) <= 1:
            return
        ts, lv = self.ts, self.visits[-1]
        first_in: dict[str, float] = {}
        for f in self.scene.frames:
            if lv["frames"][0] <= f.index <= lv["frames"][1] and f.room and f.room not in first_in:
                first_in[f.room] = ts[f.index]
        n = 0
        for i in moved:
            if n >= self.per_kind:
                break
            for room, t_ev in sorted(first_in.items(), key=lambda kv: -kv[1]):
                before = [fi for fi in self.seen[i] if ts[fi] < t_ev]
                if not before:
                    continue
                was = self.state(i, ts[before[-1]])
                if was is None:
                    continue
                self.placed(
                    "where_before",
                    f"where was {self.named[i]} before I last went to the {_words(room)}?",
                    i,
                    was,
                    temporal=True,
                    at=round(t_ev, 1),
                    detail={"event_room": room},
                )
                n += 1
                break

    def when_last_seen(self) -> None:
        """When did I last see X: removed objects first (seen last in an earlier visit)."""
        gone = [i for i in self.order(self.visible) if i not in self.now]
        for i in (gone + [j for j in self.order(self.visible) if j not in gone])[: self.per_kind]:
            fi = self.seen[i][-1]
            self.about(
                "when_last_seen",
                f"when did I last see {self.named[i]}?",
                i,
                temporal=True,
                answer=round(self.ts[fi], 1),
                time=round(self.ts[fi], 1),
                detail={"frame": fi, "clock": format_clock(self.ts[fi], self.clock0)},
            )

    def how_long(self, moved: list[int]) -> None:
        """How long was X in room R."""
        for i in moved[: self.per_kind]:
            rooms = sorted({iv["room"] for iv in self.tl[i]})
            room = self.rng.choice(rooms)
            minutes = sum(iv["end"] - iv["start"] for iv in self.tl[i] if iv["room"] == room) / 60.0
            self.about(
                "how_long",
                f"how long was {self.named[i]} in the {_words(room)}?",
                i,
                temporal=True,
                answer=round(minutes, 1),
                room=room,
            )

    def colour(self) -> None:
        """What colour is the <category> in <room>: unchanged objects whose category is unique in the room."""
        static = [i for i in self.order(self.now) if i not in self.changed and self.objs[i].attributes.get("color")]
        n = 0
        for i in static:
            o = self.objs[i]
            if n >= self.per_kind:
                break
            if sum(p.category == o.category and p.room == o.room for p in self.scene.objects) != 1:
                continue
            self.about(
                "color",
                f"what colour is the {o.category} in the {_words(str(o.room))}?",
                i,
                answer=o.attributes["color"],
                position=tuple(o.centroid),
                room=o.room,
            )
            n += 1

    def what_on(self, enabled: bool) -> None:
        """What is on Y (now): furniture with exactly one category of small objects on it (the
        furniture is shuffled even when the kind is left out: the random stream stays the same)."""
        scene = self.scene
        furn = [o for o in scene.objects if o.kind == "furniture" and _name_of(scene, o.id)]
        self.rng.shuffle(furn)
        n = 0
        for y in furn if enabled else []:
            if n >= self.per_kind:
                break
            on = [j for j in self.now if (st := self.state(j, self.end)) is not None and st["support"] == y.id]
            cats = sorted({self.objs[j].category for j in on})
            if not cats or len(cats) > 2:
                continue
            on_all = [j for j in self.present if self.state(j, self.end)["support"] == y.id]  # type: ignore[index]
            accept = sorted({self.objs[j].category for j in on_all}) if self.on_accepts_all else cats
            self.add(
                "what_on",
                f"what is on {_name_of(scene, y.id)}?",
                temporal=any(j in self.changed for j in on),
                target_id=y.id,
                category=y.category,
                answer=cats[0],
                accept=accept,
                position=tuple(y.centroid),
                room=y.room,
            )
            n += 1

    def is_there_and_count(self) -> None:
        """Is there an X in R / how many X in R (now): changed categories first."""
        objs, per_kind = self.objs, self.per_kind
        rooms = [r.name for r in self.scene.rooms]
        cats_changed = sorted({objs[i].category for i in self.changed if i in objs})
        cats_all = sorted({o.category for o in objs.values()})
        cand = cats_changed + [c for c in cats_all if c not in cats_changed]
        n_yes = n_count = 0
        for cat in cand:
            for room in rooms:
                here_now = [
                    i
                    for i in objs
                    if kind_of(objs[i].category, cat) and (s := self.state(i, self.end)) and s["room"] == room
                ]
                ever = [
                    i
                    for i in objs
                    if kind_of(objs[i].category, cat) and any(iv["room"] == room for iv in self.tl.get(i, []))
                ]
                if not ever:
                    continue
                temporal = set(here_now) != set(ever)
                scope: dict[str, Any] = {"temporal": temporal, "category": cat, "room": room}
                if n_yes < per_kind and (temporal or n_yes < per_kind - 1):
                    text = f"is there a {cat} in the {_words(room)}?"
                    self.add("is_there", text, answer="yes" if here_now else "no", **scope)
                    n_yes += 1
                elif n_count < per_kind and (temporal or n_count < per_kind - 1):
                    text = f"how many {plural(cat)} are in the {_words(room)}?"
                    self.add("count", text, answer=len(here_now), **scope)
                    n_count += 1


def _pos(iv: dict[str, Any]) -> tuple[float, float, float]:
    c = iv["centroid"]
    return (float(c[0]), float(c[1]), float(c[2]))


def _words(name: str) -> str:
    """A room name as words ("living_room" -> "living room")."""
    return name.replace("_", " ")


def read_questions(path) -> list[Question]:
    from finder.world.queries.basic import read_jsonl

    return read_jsonl(path, Question)
