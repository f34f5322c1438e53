"""The harness on the change questions and errands of issue 29: reading them (wordings the
generator does not use too), comparing inventories, "the other one" and "the one I used this
morning", and the answers on a small generated day."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from finder.harness.changes import Seen, changed_between, read_change, segment_of
from finder.harness.context import resolve_step
from finder.harness.session import HistoryEntry, Session
from finder.state import FinderResult

ROOMS = SimpleNamespace(
    rooms=[SimpleNamespace(name=n) for n in ("kitchen", "living_room", "bedroom", "bedroom_2")],
    day=SimpleNamespace(start_clock="07:00"),
)


@pytest.mark.parametrize(
    "text,kind,obj,rooms,times,inverse",
    [
        ("What moved between 8:00 and 12:30?", "what_moved", "", [], ["08:00", "12:30"], False),
        ("which things changed place since this morning", "what_moved", "", [], ["morning"], False),
        ("What's new since 7 pm?", "new_since", "", [], ["19:00"], False),
        ("what showed up after the morning?", "new_since", "", [], ["morning"], False),
        ("Where was the red mug before someone moved it?", "before_move", "the red mug", [], [], False),
        ("where did the blue book sit at first?", "before_move", "the blue book", [], [], False),
        ("Which room has more mugs: the kitchen or the living room?", "room_more", "mug", ["kitchen", "living_room"], [], False),
        ("are there more books in bedroom 2 or in the bedroom", "room_more", "book", ["bedroom_2", "bedroom"], [], False),
        ("did the green cup ever leave the kitchen?", "ever_left", "the green cup", ["kitchen"], [], False),
        ("Did the lamp stay in the bedroom all day?", "ever_left", "the lamp", ["bedroom"], [], True),
        ("has the vase remained in the living room the entire day", "ever_left", "the vase", ["living_room"], [], True),
    ],
)  # fmt: skip
def test_change_questions_are_read_by_their_cues(text, kind, obj, rooms, times, inverse):
    cq = read_change(text, ROOMS)
    assert cq is not None and cq.kind == kind and cq.object == obj and cq.rooms == rooms
    assert [v for _, v in cq.times] == times and cq.inverse == inverse


@pytest.mark.parametrize(
    "text",
    [
        "where is the red mug now?",
        "where was the red mug at 12:31?",
        "where was the red mug before I last went to the bedroom?",
        "when did I last see the red mug?",
        "how long was the red mug in the kitchen?",
        "what colour is the mug in the kitchen?",
        "which room is the red mug in?",
        "what is on the coffee table?",
        "is there a mug in the kitchen?",
        "how many mugs are in the kitchen?",
        "was the red mug in the kitchen this morning?",
    ],
)
def test_other_questions_are_not_read_as_change_questions(text):
    assert read_change(text, ROOMS) is None


def test_segment_of_a_clock_time_and_a_part_of_the_day():
    from finder.harness.qa import Segment

    segs = [Segment(3600.0, 3700.0), Segment(5.5 * 3600, 5.5 * 3600 + 100), Segment(12 * 3600, 12 * 3600 + 100)]
    assert segment_of(ROOMS, segs, ("clock", "08:00")) == 0
    assert segment_of(ROOMS, segs, ("clock", "12:45")) == 1  # the visit last started before it
    assert segment_of(ROOMS, segs, ("part", "morning")) == 0
    assert segment_of(ROOMS, segs, ("part", "evening")) == 2
    assert segment_of(ROOMS, segs, ("part", "afternoon")) == 1


def test_inventories_tell_moved_from_new():
    before = [Seen("mug", (0.0, 0.0, 0.9), "red", "kitchen", 0.9), Seen("book", (3.0, 0.0, 0.5), "blue", "office", 0.8)]
    after = [
        Seen("mug", (2.0, 1.0, 0.9), "red", "office", 0.9),  # the mug's place is empty: it moved
        Seen("book", (3.05, 0.0, 0.5), "blue", "office", 0.8),  # where it was
        Seen("vase", (5.0, 5.0, 0.7), "white", "office", 0.7),  # nothing like it before: new
    ]
    moved, new = changed_between(before, after)
    assert [s.category for s in moved] == ["mug"] and [s.category for s in new] == ["vase"]
    moved, new = changed_between(before, after, looked=lambda s: s.category != "vase")
    assert new == []  # a place the earlier visit did not see is no evidence
    # a pillow moved off the bed while another pillow stays beside its old place: moved, not new
    pillows = [
        Seen("pillow", (1.98, 1.28, 0.7), "red", "bedroom", 0.9),
        Seen("pillow", (2.3, 1.33, 0.7), "black", "bedroom", 0.9),
    ]
    later = [
        Seen("pillow", (0.51, 1.23, 0.6), "red", "bedroom", 0.9),
        pillows[1],
        Seen("bottle", (4, 4, 1), "white", "kitchen", 0.5),
    ]
    moved, new = changed_between(pillows, later)
    assert [s.category for s in moved] == ["pillow"] and [s.category for s in new] == ["bottle"]


def _session() -> Session:
    s = Session()
    s.add(HistoryEntry(name="mug", query="the red mug", step=1, position=(1.0, 1.0, 0.9), room="kitchen", role="held"))
    s.add(HistoryEntry(name="table", query="the table", step=2, position=(4.0, 1.0, 0.4), room="living_room"))
    s.add(HistoryEntry(name="desk", query="the desk", step=3, position=(6.0, 2.0, 0.4), room="bedroom"))
    return s


def test_the_other_one_and_the_one_used_this_morning_resolve_through_the_session():
    s = _session()
    for text in ("no, the other mug instead", "pick up the other mug", "not that one, the other one"):
        ctx = resolve_step(text, s, step=4)
        assert ctx.reference == "other" and ctx.query == "the mug", text
        assert ctx.exclude is s.history[0]
    ctx = resolve_step("bring me the mug I had earlier", s, step=4)
    assert ctx.reference == "used_earlier" and ctx.query == "the mug"
    assert ctx.request is not None and ctx.request.memory_hints[0].position == (1.0, 1.0, 0.9)
    # "where it was": the first sighting of the same object (category and place), not a candidate key
    s.add(
        HistoryEntry(name="mug", query="it", step=5, position=(1.05, 1.0, 0.9), role="held", candidate_key="L0-mug-0")
    )
    ctx = resolve_step("return it to where it was", s, step=6)
    assert ctx.memory_only and ctx.referent is s.history[0]


class _TwoMugs:
    """Stands in for Finder: "the mug" is the kitchen one unless the request names another room."""

    def __init__(self):
        self.requests = []

    def find(self, scene, req):
        self.requests.append(req)
        if "mug" not in req.query:
            return FinderResult(status="found", query=req.query, reason="ok", centroid=(4.0, 1.0, 0.4), label="table")
        if req.room == "bedroom":
            return FinderResult(status="found", query=req.query, reason="ok", centroid=(6.0, 2.0, 0.9), label="mug")
        if req.room in (None, "kitchen"):
            return FinderResult(status="found", query=req.query, reason="ok", centroid=(1.0, 1.0, 0.9), label="mug")
        return FinderResult(status="not_found", query=req.query, reason="none here")


def test_the_other_one_is_looked_for_elsewhere_and_becomes_it():
    from finder.harness.sequential import run_chain

    scene = SimpleNamespace(name="two-mugs", rooms=ROOMS.rooms)
    steps = ["pick up the mug in the kitchen", "no, the other one", "put it on the table", "put it back where it was"]
    out = run_chain(_TwoMugs(), scene, steps)  # type: ignore[arg-type]
    assert out[0].position == (1.0, 1.0, 0.9)
    assert out[1].reference == "other" and out[1].position == (6.0, 2.0, 0.9)
    assert any("bedroom" in n for n in out[1].notes)
    assert out[3].status == "memory" and out[3].position == (6.0, 2.0, 0.9)  # the other one is held now


# ---------------------------------------------------------------- a small generated day
@pytest.fixture(scope="module")
def ranged_scene(tmp_path_factory):
    pytest.importorskip("embreex")
    from finder.scene import load_scene
    from finder.world.days.visits import DaySpec, generate_day_scene
    from finder.world.scenes.generate import WorldSpec

    out = tmp_path_factory.mktemp("ranged") / "scene"
    day = DaySpec(visits=("08:00", "10:30", "14:00", "19:00"), within_room=0.5, returns=1, clutter=1, lights_off=1)
    generate_day_scene(7, out, WorldSpec(rooms=4, frames=40, width=160, height=120), day)
    return load_scene(out)


def test_change_questions_of_a_generated_day_are_answered(ranged_scene):
    from finder.api import Finder
    from finder.harness.answers import correct
    from finder.harness.qa import answer_question
    from finder.world.days.change_questions import generate_change_questions
    from finder.world.days.questions import generate_questions

    assert all(read_change(q.question, ranged_scene) is None for q in generate_questions(ranged_scene, 7, 3))
    qs = generate_change_questions(ranged_scene, 7, 3)
    assert len({q.kind for q in qs}) >= 4
    f = Finder()
    ok = {}
    for q in qs:
        cq = read_change(q.question, ranged_scene)
        assert cq is not None and cq.kind == q.kind, q.question
        a = answer_question(f, ranged_scene, q.question, session=Session(scene=ranged_scene.name))
        ok.setdefault(q.kind, []).append(correct(a, q))
    n = sum(map(sum, ok.values()))
    assert n >= 0.7 * len(qs), ok
    # isolated: the recording as one segment sees no change
    iso = answer_question(f, ranged_scene, next(q.question for q in qs if q.kind == "what_moved"), inject=False)
    assert iso.value is None


# ---------------------------------------------------------------- chains that recover
def _desk_result(pos, other, score=0.55, other_score=0.5) -> FinderResult:
    """A found desk whose loop also ranked another desk (``other``) close behind."""
    from finder.state import EvidenceCard, LoopContext, LoopSnapshot, SearchPlan, TargetSpec

    def card(key, c, s):
        return EvidenceCard(candidate_key=key, label="desk", centroid=c, size=(1.0, 0.6, 0.75), height=0.0,
                            detection_score=0.9, rank_score=s)  # fmt: skip

    ctx = LoopContext(
        loop_index=0, query="the desk", primary="desk", cards=[card("A", pos, score), card("B", other, other_score)]
    )
    plan = SearchPlan(primary=TargetSpec(name="desk", role="primary", phrases=["desk", "desks"]))
    return FinderResult(status="found", query="the desk", reason="ok", centroid=pos, label="desk", candidate_key="A",
                        trace=[LoopSnapshot(loop_index=0, plan=plan, context=ctx)])  # fmt: skip


class _TwoDesks:
    """Stands in for Finder: the loop picks desk A first; the mug is on desk B, found only when the
    remembered desk is B; "the same desk" is the desk nearest the referent hint."""

    A, B = (1.0, 1.0, 0.4), (5.0, 1.0, 0.4)

    def __init__(self, margin: float):
        self.margin = margin

    def find(self, scene, req):
        if "mug" in req.query:
            desk = next((o.position for o in req.resolved_objects if o.name == "desk"), None)
            if desk is not None and abs(desk[0] - self.B[0]) < 0.5:
                return FinderResult(status="found", query=req.query, reason="ok", centroid=(5.1, 1.0, 0.8), label="mug")
            return FinderResult(status="not_found", query=req.query, reason="no mug on that desk")
        hint = next((h.position for h in req.memory_hints if h.position is not None), None)
        if hint is not None:
            near = min((self.A, self.B), key=lambda p: abs(p[0] - hint[0]))
            return FinderResult(status="found", query=req.query, reason="ok", centroid=near, label="desk")
        return _desk_result(self.A, self.B, 0.55, 0.55 - self.margin)


@pytest.mark.parametrize("margin,recovers", [(0.05, True), (0.3, False)])
def test_a_weak_step_is_reopened_by_a_contradicting_one(margin, recovers):
    from finder.harness.sequential import run_chain

    scene = SimpleNamespace(name="two-desks", rooms=[])
    session = Session()
    steps = ["go to the desk", "pick up the mug on it", "go back to the same desk"]
    out = run_chain(_TwoDesks(margin), scene, steps, session=session)  # type: ignore[arg-type]
    assert out[0].position == _TwoDesks.A  # the first choice is kept in its own step's outcome
    assert bool(session.history[0].alternatives) == recovers  # a close runner-up: marked uncertain
    if recovers:
        assert out[1].status == "found" and any("re-grounded step 1" in n for n in out[1].notes)
        assert session.history[0].position == _TwoDesks.B and any("re-grounded" in n for n in session.notes)
        assert not session.history[0].uncertain  # settled by the contradicting step
        assert out[2].position == _TwoDesks.B  # "the same desk" follows the re-grounded choice
    else:  # a clear choice is not re-opened: the step stays not found
        assert out[1].status == "not_found" and out[2].position == _TwoDesks.A


class _ForgetfulDesks(_TwoDesks):
    """The loop finds the other desk for "the same desk" (or nothing)."""

    def __init__(self, same):
        super().__init__(0.3)
        self.same = same

    def find(self, scene, req):
        if "same" in req.query:
            if self.same is None:
                return FinderResult(status="not_found", query=req.query, reason="none")
            return FinderResult(status="found", query=req.query, reason="ok", centroid=self.same, label="desk")
        return super().find(scene, req)


@pytest.mark.parametrize("same", [None, _TwoDesks.B])
def test_the_same_one_is_the_remembered_one(same):
    from finder.harness.sequential import run_chain

    scene = SimpleNamespace(name="two-desks", rooms=[])
    out = run_chain(_ForgetfulDesks(same), scene, ["go to the desk", "go back to the same desk"])  # type: ignore[arg-type]
    assert out[1].position == _TwoDesks.A and out[1].status == "found"
    assert any("kept the desk of step 1" in n for n in out[1].notes)
