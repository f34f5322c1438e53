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
}
QUESTIONS_FILE = "questions.jsonl"
QUESTION_VERSION = 2  # 2: what_on questions; names and counts include more specific kinds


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
    scene: Scene, seed: int = 0, per_kind: int = 3, qc: QCConfig | None = None, what_on: bool = True
) -> list[Question]:
    """Up to ``per_kind`` questions of each kind (fewer where the scene offers fewer); ``what_on``
    False leaves that kind out (the question set of version 1)."""
    qc = qc or QCConfig()
    rng = random.Random(f"questions:{seed}:{scene.name}")
    tl = timeline(scene)
    day = scene.metadata.get("day") or {}
    clock0 = day.get("start_clock", "00:00")
    visits = day.get("visits") or [
        {"visit": 0, "start": min(f.timestamp or 0.0 for f in scene.frames), "frames": [0, len(scene.frames) - 1]}
    ]
    end = float(day.get("end") or max(f.timestamp or 0.0 for f in scene.frames))
    ts = {f.index: f.timestamp or 0.0 for f in scene.frames}
    seen = last_seen_frames(scene, qc)
    changed = changed_ids(scene)
    objs = {o.id: o for o in scene.objects if o.kind == "object"}
    named = {i: nm for i in objs if (nm := _name_of(scene, i))}
    visible = {i for i in named if len(seen.get(i, [])) >= qc.min_views}
    now = {i for i in visible if state_at(scene, i, end, tl) is not None}
    out: list[Question] = []

    def add(kind: QuestionKind, text: str, **kw: Any) -> None:
        out.append(
            Question(
                id=f"{scene.name}-qa{len(out):03d}",
                scene=scene.name,
                question=text,
                kind=kind,
                answer_type=ANSWER_TYPES[kind],
                **kw,
            )
        )

    def about(kind: QuestionKind, text: str, i: int, **kw: Any) -> None:  # a question about object i
        add(kind, text, target_id=i, category=objs[i].category, **kw)

    def placed(kind: QuestionKind, text: str, i: int, iv: dict[str, Any], **kw: Any) -> None:
        """A question about object i answered by interval iv: its room and place."""
        about(kind, text, i, answer=iv["room"], position=pos(iv), room=iv["room"], **kw)

    def about_now(kind: QuestionKind, template: str, **kw: Any) -> None:
        """``template`` (``{}``: the object's name) over objects present at the end of the day."""
        for i in order(now)[:per_kind]:
            iv = state_at(scene, i, end, tl)
            assert iv is not None
            placed(kind, template.format(named[i]), i, iv, temporal=i in changed, **kw)

    def order(ids) -> list[int]:  # changed objects first: they make the questions temporal
        ids = sorted(ids)
        rng.shuffle(ids)
        return sorted(ids, key=lambda i: i not in changed)

    def pos(iv: dict[str, Any]) -> tuple[float, float, float]:
        c = iv["centroid"]
        return (float(c[0]), float(c[1]), float(c[2]))

    # where is X now
    about_now("where_now", "where is {} now?", at=end)
    # where was X at a time: a moved object, a time inside or after one of its earlier intervals
    moved = [i for i in order(visible) if len(tl.get(i, [])) > 1]
    for i in moved[:per_kind]:
        iv = tl[i][0]
        ok_frames = [fi for fi in seen[i] if iv["start"] <= ts[fi] <= iv["end"]]
        if not ok_frames:
            continue
        t = ts[ok_frames[-1]] + rng.uniform(60.0, 600.0)
        t = min(t, iv["end"] - 60.0)
        if t < iv["start"]:
            continue
        placed(
            "where_at_time", f"where was {named[i]} at {format_clock(t, clock0)}?", i, iv, temporal=True, at=round(t, 1)
        )
    # where was X before I last went to room R
    if len(visits) > 1:
        lv = visits[-1]
        first_in: dict[str, float] = {}
        for f in scene.frames:
            if lv["frames"][0] <= f.index <= lv["frames"][1] and f.room and f.room not in first_in:
                first_in[f.room] = ts[f.index]
        n = 0
        for i in moved:
            if n >= per_kind:
                break
            for room, t_ev in sorted(first_in.items(), key=lambda kv: -kv[1]):
                before = [fi for fi in seen[i] if ts[fi] < t_ev]
                if not before:
                    continue
                was = state_at(scene, i, ts[before[-1]], tl)
                if was is None:
                    continue
                placed(
                    "where_before",
                    f"where was {named[i]} before I last went to the {_words(room)}?",
                    i,
                    was,
                    temporal=True,
                    at=round(t_ev, 1),
                    detail={"event_room": room},
                )
                n += 1
                break
    # when did I last see X: removed objects first (seen last in an earlier visit)
    gone = [i for i in order(visible) if i not in now]
    for i in (gone + [j for j in order(visible) if j not in gone])[:per_kind]:
        fi = seen[i][-1]
        about(
            "when_last_seen",
            f"when did I last see {named[i]}?",
            i,
            temporal=True,
            answer=round(ts[fi], 1),
            time=round(ts[fi], 1),
            detail={"frame": fi, "clock": format_clock(ts[fi], clock0)},
        )
    # how long was X in room R
    for i in moved[:per_kind]:
        rooms = sorted({iv["room"] for iv in tl[i]})
        room = rng.choice(rooms)
        minutes = sum(iv["end"] - iv["start"] for iv in tl[i] if iv["room"] == room) / 60.0
        about(
            "how_long",
            f"how long was {named[i]} in the {_words(room)}?",
            i,
            temporal=True,
            answer=round(minutes, 1),
            room=room,
        )
    # what colour is the <category> in <room> (unchanged objects whose category is unique in the room)
    static = [i for i in order(now) if i not in changed and objs[i].attributes.get("color")]
    n = 0
    for i in static:
        o = objs[i]
        if n >= per_kind:
            break
        if sum(p.category == o.category and p.room == o.room for p in scene.objects) != 1:
            continue
        about(
            "color",
            f"what colour is the {o.category} in the {_words(str(o.room))}?",
            i,
            answer=o.attributes["color"],
            position=tuple(o.centroid),
            room=o.room,
        )
        n += 1
    # which room is X in (now)
    about_now("which_room", "which room is {} in?")
    # what is on Y (now): furniture with exactly one category of small objects on it
    furn = [o for o in scene.objects if o.kind == "furniture" and _name_of(scene, o.id)]
    rng.shuffle(furn)
    n = 0
    for y in furn if what_on else []:
        if n >= per_kind:
            break
        on = [j for j in now if (st := state_at(scene, j, end, tl)) is not None and st["support"] == y.id]
        cats = sorted({objs[j].category for j in on})
        if not cats or len(cats) > 2:
            continue
        add(
            "what_on",
            f"what is on {_name_of(scene, y.id)}?",
            temporal=any(j in changed for j in on),
            target_id=y.id,
            category=y.category,
            answer=cats[0],
            accept=cats,
            position=tuple(y.centroid),
            room=y.room,
        )
        n += 1
    # is there an X in R / how many X in R (now)
    rooms = [r.name for r in scene.rooms]
    cats_changed = sorted({objs[i].category for i in changed if i in objs})
    cats_all = sorted({o.category for o in objs.values()})
    cand = cats_changed + [c for c in cats_all if c not in cats_changed]
    n_yes = n_count = 0
    for cat in cand:
        for room in rooms:
            here_now = [
                i
                for i in objs
                if kind_of(objs[i].category, cat) and (s := state_at(scene, i, end, tl)) and s["room"] == room
            ]
            ever = [
                i for i in objs if kind_of(objs[i].category, cat) and any(iv["room"] == room for iv in tl.get(i, []))
            ]
            if not ever:
                continue
            temporal = set(here_now) != set(ever)
            scope: dict[str, Any] = {"temporal": temporal, "category": cat, "room": room}
            if n_yes < per_kind and (temporal or n_yes < per_kind - 1):
                add("is_there", f"is there a {cat} in the {_words(room)}?", answer="yes" if here_now else "no", **scope)
                n_yes += 1
            elif n_count < per_kind and (temporal or n_count < per_kind - 1):
                add("count", f"how many {_plural(cat)} are in the {_words(room)}?", answer=len(here_now), **scope)
                n_count += 1
    return out


def _words(name: str) -> str:
    """A room name as words ("living_room" -> "living room")."""
    return name.replace("_", " ")


def _plural(cat: str) -> str:
    return cat + ("es" if cat.endswith(("s", "x", "ch", "sh")) else "s")


def read_questions(path) -> list[Question]:
    from finder.world.queries.basic import read_jsonl

    return read_jsonl(path, Question)
