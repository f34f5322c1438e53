"""Answer steps of the day questions (issue 29): "how long" per visit over the whole home, "when
did I last see the <colour> X" by the track whose colour agrees, and look-alikes told apart by
colour distance. The loop is replaced by a scripted finder: what it would ground in each visit."""

from __future__ import annotations

from finder.harness.answers import Answer
from finder.harness.qa import Segment, _Asker, _how_long
from finder.state import EvidenceCard, FinderResult, LoopContext, LoopSnapshot, TimeWindow

SEGS = [Segment(0.0, 100.0), Segment(1000.0, 1100.0), Segment(2000.0, 2100.0)]


def card(key: str, xyz, colour: str, rgb=(0, 0, 0), room: str = "kitchen", label: str = "mug") -> EvidenceCard:
    from finder.state import RoomBinding

    return EvidenceCard(
        candidate_key=key, label=label, centroid=tuple(xyz), size=(0.1, 0.1, 0.1), height=0.8,
        color_name=colour, color_rgb=rgb, detection_score=0.9, room_binding=RoomBinding(room=room),
    )  # fmt: skip


def found(c: EvidenceCard, t: float = 0.0, cards: list[EvidenceCard] | None = None) -> FinderResult:
    trace = []
    if cards is not None:
        ctx = LoopContext(loop_index=0, query="q", primary=c.label, cards=cards)
        trace = [LoopSnapshot.model_construct(context=ctx)]
    return FinderResult(
        status="found", query="q", reason="", centroid=c.centroid, label=c.label, evidence=c,
        candidate_key=c.candidate_key, last_seen=t, trace=trace,
    )  # fmt: skip


class Scripted:
    """A finder answering a request by its window's start and its room (None: the whole home)."""

    def __init__(self, answers: dict[tuple[float, str | None], FinderResult | None]):
        self.answers, self.asked = answers, []

    def find(self, scene, req):
        w: TimeWindow = req.time_window
        self.asked.append((w.start if w else None, req.room))
        return self.answers.get((w.start if w else None, req.room)) or FinderResult(
            status="not_found", query=req.query, reason="none"
        )


def asker(finder: Scripted, query: str) -> _Asker:
    return _Asker(finder, None, "q?", query, "mug", Answer(type="duration"), None, True, None)  # type: ignore[arg-type]


def test_how_long_counts_the_visits_the_object_is_found_in_the_room():
    red, black = card("a", (1, 1, 1), "red"), card("b", (5, 5, 1), "black", room="kitchen")
    f = Scripted(
        {
            (0.0, None): found(red),  # visit 1: the red mug in the kitchen
            (1000.0, None): found(card("a", (9, 9, 1), "red", room="office")),  # visit 2: in the office
            (2000.0, None): found(black),  # visit 3: only a black mug found over the home ...
            (2000.0, "kitchen"): found(card("c", (2, 2, 1), "red")),  # ... the red one is in the kitchen
        }
    )
    a = _how_long(asker(f, "the red mug"), SEGS, "kitchen")
    # visit 1 counts until visit 2 starts (1000 s), visit 3 until its end (100 s); the office visit not
    assert a.value == round(1100.0 / 60.0, 1)
    assert (1000.0, "kitchen") not in f.asked  # found elsewhere in the asked colour: no room-restricted look


def test_how_long_does_not_count_a_look_alike_of_another_colour():
    f = Scripted({(s.start, "kitchen"): found(card("b", (5, 5, 1), "black")) for s in SEGS})
    assert _how_long(asker(f, "the red mug"), SEGS, "kitchen").value == 0.0


def test_tracks_group_sightings_by_place_and_the_colour_that_agrees_wins():
    from finder.harness.tracks import best_track, tracks_of

    gone = card("t", (5.7, 1.7, 0.5), "black", (15, 15, 16))
    alike = [card("x", (6.7, 0.2, 0.6), c, rgb) for c, rgb in (("black", (50, 51, 50)), ("gray", (99, 101, 102)))]
    f = Scripted(
        {
            (0.0, None): found(alike[1], 50.0),  # the look-alike, read gray here
            (1000.0, None): found(gone, 1050.0),
            (2000.0, None): found(alike[0], 2050.0),  # and black in the newest visit: not the one asked
        }
    )
    windows = [TimeWindow(start=s.start, end=s.end) for s in reversed(SEGS)]  # newest first
    res, used = best_track(asker(f, "the black mug"), windows, "black")
    assert res is not None and res.candidate_key == "t" and used is not None and used.start == 1000.0
    tracks = tracks_of([(0, found(alike[0])), (1, found(gone)), (2, found(alike[1]))])
    assert [len(t.sightings) for t in tracks] == [2, 1]
    # a moved object of the asked colour: the newer track (a tie) answers
    moved = Scripted({(0.0, None): found(card("m", (1, 1, 1), "black")), (2000.0, None): found(gone, 2050.0)})
    res, used = best_track(asker(moved, "the black mug"), windows, "black")
    assert res is not None and res.last_seen == 2050.0


def test_closest_colour_picks_the_look_alike_nearer_the_asked_colour():
    from finder.harness.colours import closest_colour, colour_distance

    dark = card("g", (4.6, 2.2, 0.5), "gray", (83, 83, 83), label="kitchen counter")
    light = card("w", (7.3, 2.2, 0.5), "gray", (151, 151, 147), label="kitchen counter")
    brown = card("b", (5.6, 2.2, 0.5), "brown", (88, 60, 35), label="kitchen counter")
    res = found(dark, cards=[dark, light, brown])
    d_dark, d_light = colour_distance(dark.color_rgb, "white"), colour_distance(light.color_rgb, "white")
    assert d_dark is not None and d_light is not None and d_light < d_dark
    assert closest_colour(res, "white").candidate_key == "w"
    assert closest_colour(res, "gray").candidate_key == "g"  # a strong match stays
    assert closest_colour(res, None).candidate_key == "g"
    near = card("n", (7.3, 2.2, 0.5), "gray", (90, 90, 90), label="kitchen counter")
    assert closest_colour(found(dark, cards=[dark, near]), "white").candidate_key == "g"  # within the margin


def test_a_reading_named_otherwise_but_close_in_colour_is_a_near_colour():
    from finder.harness.tracks import _level
    from finder.language import vocab as V

    shaded = found(card("p", (1, 1, 1), "green", (130, 140, 40), label="jar"))
    assert V.colour_level("green", "yellow") == "mismatch"
    assert _level(shaded, "yellow") == "partial"  # named green, a few delta E from a dark yellow
    assert _level(found(card("q", (1, 1, 1), "blue", (30, 60, 200))), "orange") == "mismatch"
    assert _level(found(card("r", (1, 1, 1), "orange", (240, 130, 30))), "orange") == "strong"


def test_ever_left_reads_each_visit_as_how_long_does():
    from finder.harness.changes import ChangeQuestion, answer_change

    red = card("a", (1, 1, 1), "red")
    f = Scripted(
        {
            (0.0, None): found(red),
            (1000.0, None): found(card("b", (9, 9, 1), "black", room="office")),  # a black mug elsewhere
            (1000.0, "kitchen"): found(red),  # the red one stayed in the kitchen
            (2000.0, None): found(red),
        }
    )
    cq = ChangeQuestion(kind="ever_left", object="the red mug", rooms=["kitchen"])
    assert answer_change(asker(f, "the red mug"), cq, SEGS).value == "no"
    f.answers[(2000.0, None)] = found(card("a", (9, 9, 1), "red", room="office"))  # then it was moved out
    assert answer_change(asker(f, "the red mug"), cq, SEGS).value == "yes"


def test_held_in_is_inside_the_box_not_beside_or_above_it():
    from finder.harness.surfaces import held_in
    from finder.state import Candidate

    def box(lo, hi) -> Candidate:
        mid = tuple((a + b) / 2 for a, b in zip(lo, hi, strict=True))
        return Candidate(key="k", target="t", role="primary", label="t", centroid=mid, bbox_min=lo, bbox_max=hi,
                         n_points=0, n_views=0, score=1.0)  # fmt: skip

    rack = box((3.45, 5.81, 0.0), (4.23, 6.14, 0.52))
    assert held_in(box((3.74, 5.94, 0.02), (4.03, 6.02, 0.11)), rack)  # a shoe on its bottom shelf
    assert not held_in(box((4.5, 5.94, 0.02), (4.7, 6.02, 0.11)), rack)  # beside it on the floor
    assert not held_in(box((3.74, 5.94, 0.52), (4.03, 6.02, 0.7)), rack)  # on its top: the on relation's case


def test_a_track_is_looked_for_again_where_it_was_before_it_ends():
    from finder.harness.tracks import best_track

    mug = card("t", (5.7, 1.7, 0.5), "gray", (128, 128, 128))
    alike = card("x", (2.2, 5.9, 0.9), "black", (28, 30, 28))
    windows = [TimeWindow(start=s.start, end=s.end) for s in reversed(SEGS)]
    f = Scripted(
        {
            (0.0, None): found(mug, 50.0),
            (1000.0, None): found(alike, 1050.0),  # the whole-home search routes no view of the small mug
            (1000.0, "kitchen"): found(card("t2", (5.72, 1.7, 0.5), "gray", (126, 126, 126)), 1040.0),  # where it was
            (2000.0, "kitchen"): found(card("y", (8.0, 1.0, 0.5), "gray", (126, 126, 126)), 2040.0),  # elsewhere
        }
    )
    a = asker(f, "the gray mug")
    res, used = best_track(a, windows, "gray")
    assert res is not None and res.last_seen == 1040.0 and used is not None and used.start == 1000.0
    assert (1000.0, "kitchen") in f.asked and (2000.0, "kitchen") in f.asked  # visit 3: another place, not it
    assert "seen again where it was in visit(s) 2" in a.ans.evidence[-1]


def test_tracks_agreeing_equally_by_name_are_told_apart_by_colour_distance():
    from finder.harness.tracks import best_track

    shaded_white = card("w", (7.5, 4.8, 0.6), "gray", (195, 195, 186), label="plant")
    mid_gray = card("g", (8.4, 1.7, 0.2), "gray", (122, 111, 101), label="plant")
    windows = [TimeWindow(start=s.start, end=s.end) for s in reversed(SEGS)]
    f = Scripted({(0.0, None): found(shaded_white, 60.0), (2000.0, None): found(mid_gray, 2060.0)})
    res, _ = best_track(asker(f, "the white plant"), windows, "white")  # both "near" white by name
    assert res is not None and res.candidate_key == "w"
