"""Reading a free answer against the options (issue 31, ``finder.clarify_reading``): what lies on
a landmark is not what is "near" it, the clearly nearer landmark is the one meant, a colour said
that no option is measured as picks the option that looks nearest it; the parts of one object
are one candidate (``finder.clarify_parts``); two facts are said together where one is not enough
(``finder.evidence.describe.combined``)."""

import pytest

from finder.clarify_reading import held_by, nearest, nearest_colour
from finder.state import Candidate, EvidenceCard


def _cand(key, lo, hi) -> Candidate:
    centre = tuple((a + b) / 2 for a, b in zip(lo, hi))
    return Candidate(
        key=key, target="bag", role="primary", label="bag", centroid=centre, bbox_min=lo, bbox_max=hi,
        n_points=100, n_views=2, score=0.8,
    )  # fmt: skip


BED = _cand("bed", (0.0, 0.0, 0.0), (2.0, 1.6, 1.0))  # its box reaches the headboard's top


def test_a_bag_on_the_mattress_is_held_by_the_bed_one_beside_it_is_not():
    on = _cand("on", (0.5, 0.5, 0.5), (0.9, 0.9, 0.9))  # on the mattress, below the headboard's top
    beside = _cand("beside", (2.3, 0.5, 0.0), (2.7, 0.9, 0.4))
    under = _cand("under", (0.5, 0.5, 0.0), (0.9, 0.9, 0.3))  # on the floor under it: not raised
    half = _cand("half", (1.8, 0.5, 0.5), (2.4, 0.9, 0.9))  # a third of its footprint over the bed
    assert held_by(on, BED) and not held_by(beside, BED) and not held_by(under, BED) and not held_by(half, BED)
    assert not held_by(_cand("above", (0.5, 0.5, 1.5), (0.9, 0.9, 1.9)), BED)  # over it, off its height


def _card(key, rgb, name) -> EvidenceCard:
    return EvidenceCard(
        candidate_key=key, label="picture frame", centroid=(0.0, 0.0, 1.0), size=(0.3, 0.02, 0.4), height=1.0,
        detection_score=0.8, color_rgb=rgb, color_name=name,
    )  # fmt: skip


def test_a_colour_said_picks_the_option_that_looks_clearly_nearest_it():
    grey, white = _card("a", (128, 120, 110), "gray"), _card("b", (250, 250, 250), "white")
    assert nearest_colour([grey, white], ["a", "b"], "brown") == ["a"]
    assert nearest_colour([grey, white], ["a", "b"], "silver white") == ["b"]
    light = _card("c", (240, 240, 240), "white")
    assert nearest_colour([white, light], ["b", "c"], "brown") == []  # neither clearly nearer
    assert nearest_colour([grey, white], ["a", "b"], None) == []  # no colour said
    assert nearest_colour([grey], ["a"], "brown") == []  # one option measured: nothing to compare


def _part(key, lo, hi, frames, label="chair", points=100) -> Candidate:
    return _cand(key, lo, hi).model_copy(
        update={"label": label, "frame_indices": frames, "n_points": points, "representative_views": frames[:1]}
    )


def test_the_parts_of_one_chair_lifted_apart_by_different_frames_are_one_candidate():
    from finder.clarify_parts import join_parts, parts_of_one

    seat = _part("seat", (0.0, 0.0, 0.3), (0.5, 0.5, 0.5), [20], points=300)
    back = _part("back", (0.0, 0.5, 0.5), (0.5, 0.53, 0.9), [21, 31])  # touches the seat's edge
    other = _part("other", (0.0, 0.56, 0.3), (0.5, 1.0, 0.9), [40])  # 3 cm from the back: touching too
    assert parts_of_one(seat, back) and parts_of_one(back, other)
    assert not parts_of_one(seat, back.model_copy(update={"frame_indices": [20, 21]}))  # seen together: two
    assert not parts_of_one(seat, _part("far", (2.0, 0.0, 0.3), (2.5, 0.5, 0.5), [33]))  # apart
    assert not parts_of_one(seat, back.model_copy(update={"label": "table"}))  # another category
    cands, made = join_parts([seat, back, _part("far", (2.0, 0.0, 0.3), (2.5, 0.5, 0.5), [33])])
    assert [c.key for c in cands] == ["seat+back", "far"] and made == [cands[0]]
    whole = cands[0]
    assert whole.bbox_min == (0.0, 0.0, 0.3) and whole.bbox_max == (0.5, 0.53, 0.9)
    assert whole.frame_indices == [20, 21, 31] and whole.n_points == 400
    assert whole.centroid[2] == pytest.approx((300 * 0.4 + 100 * 0.7) / 400)  # weighted by points


def test_between_two_options_the_clearly_nearer_landmark_is_the_one_meant():
    from finder.state import SupportRelationEvidence

    def near(key, d):
        rel = SupportRelationEvidence(support_target="picture frame", relation="next_to", satisfied=True, distance=d)
        return _card(key, (0, 0, 0), "black").model_copy(update={"support_relations": [rel]})

    assert nearest([near("a", 0.32), near("b", 0.14)], ["a", "b"]) == ["b"]  # under half as far
    assert nearest([near("a", 1.3), near("b", 1.1)], ["a", "b"]) == []  # not clearly nearer
    assert nearest([near("a", 0.05), near("b", 0.0)], ["a", "b"]) == []  # both touching it
    assert nearest([near("a", 1.6), near("b", 1.2)], ["a", "b"]) == ["b"]  # 0.4 m nearer


class _Readings:
    """A pool with canned readings: (selected, excluded) per text, one card for every text."""

    def __init__(self, readings, card):
        self.readings, self._card, self.keys = readings, card, ["a", "b", "c"]

    def read(self, text):
        from finder.evidence.readback import Reading

        sel, exc = self.readings.get(text, ([], []))
        return Reading(text, None, selected=sel, excluded=exc)

    def card(self, key, text):
        return self._card


def test_two_facts_are_said_together_where_each_leaves_in_what_the_other_excludes():
    from finder.evidence.describe import combined
    from finder.state import RoomBinding

    card = _card("a", (20, 30, 200), "blue").model_copy(update={"room_binding": RoomBinding(room="kitchen")})
    pool = _Readings(
        {
            "the mug in the kitchen": ([], ["c"]),  # c is in another room
            "the blue mug": (["a", "c"], ["b"]),  # b is another colour
            "the highest mug": (["a"], ["b"]),  # leaves c in: the room excludes it
            "the mug near the sink": (["a"], ["c"]),  # leaves b in: the colour excludes it
            "the mug on the left": ([], ["b", "c"]),  # not true of a: nothing to add to
            "the smallest mug": (["a"], []),  # leaves b and c in: neither fact excludes both
        },
        card,
    )
    cand = _cand("a", (0.0, 0.0, 0.9), (0.1, 0.1, 1.0))
    tried = ["the highest mug", "the mug near the sink", "the mug on the left", "the smallest mug"]
    assert combined(pool, cand, "mug", tried) == ["the highest mug in the kitchen", "the blue mug near the sink"]


class _Landmarks:
    """A pool holding candidates and the landmark candidates of one name."""

    def __init__(self, candidates, landmarks):
        self.candidates, self._landmarks = candidates, landmarks

    def landmarks(self, name, phrases=()):
        return self._landmarks


def _on(key, target="bookshelf", lm="shelf-far", d=1.8):
    from finder.state import SupportRelationEvidence

    rel = SupportRelationEvidence(
        support_target=target, relation="on", satisfied=False, distance=d, support_candidate_key=lm
    )
    return _card(key, (0, 0, 0), "green").model_copy(update={"support_relations": [rel]})


def test_on_a_landmark_none_is_measured_on_the_one_inside_its_box_is_meant():
    from finder.clarify_reading import nearest_box

    shelf = _cand("shelf", (5.1, 1.9, 0.06), (5.4, 2.8, 1.9))
    inside = _cand("in", (5.15, 1.95, 0.08), (5.27, 2.1, 0.33))  # at the bookshelf's foot: not "on" it
    away = _cand("away", (3.5, 1.9, 0.0), (3.7, 2.1, 0.3))  # 1.4 m from it
    pool = _Landmarks([inside, away], [shelf])
    cards = [_on("in", d=1.82), _on("away", d=1.2)]  # the height above its top favours the wrong one
    assert nearest(cards, ["in", "away"]) == ["away"]
    assert nearest_box(pool, cards, ["in", "away"]) == ["in"]
    near = _cand("near", (5.45, 1.95, 0.0), (5.6, 2.1, 0.3))  # 5 cm beside it: not clearly farther
    assert nearest_box(_Landmarks([inside, near], [shelf]), [_on("in"), _on("near")], ["in", "near"]) == []
    unmeasured = _on("away").model_copy(update={"support_relations": []})
    assert nearest_box(pool, [_on("in"), unmeasured], ["in", "away"]) == []  # no landmark said of one


class _Coloured:
    """A pool of candidates whose plain reading measures each its colour."""

    def __init__(self, colours):
        self.colours = colours
        self.candidates = [_cand(k, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1)) for k in colours]

    def card(self, key, text):
        return _card(key, (0, 0, 0), self.colours[key])


def test_a_candidate_is_placed_against_the_others_of_another_colour_named_by_it():
    from finder.evidence.describe_among import RELATIONS, beside_others, ordinal_sizes

    pool = _Coloured({"a": "gray", "b": "purple", "c": "gray", "d": "yellow"})
    said = beside_others(pool, pool.candidates[0], "book", "gray")
    assert said[: len(RELATIONS)] == [f"the gray book {r} the purple book" for r in RELATIONS]
    assert len(said) == 2 * len(RELATIONS) and not any("the gray book" in s[13:] for s in said)  # not its own colour
    assert "the book left of the gray book" in beside_others(pool, pool.candidates[0], "book", None)  # no own colour
    assert ordinal_sizes("book", 2) == []  # the second of two is the smaller: no ordinal
    assert ordinal_sizes("book", 6)[-1] == "the fourth lowest book" and "the second largest book" in ordinal_sizes(
        "book", 3
    )


def _by(key, relation, lm, d, vertical=0.0, target="counter"):
    from finder.state import SupportRelationEvidence

    rel = SupportRelationEvidence(
        support_target=target, relation=relation, satisfied=True, distance=d, support_candidate_key=lm,
        metrics={"vertical_overlap": vertical},
    )  # fmt: skip
    return _card(key, (0, 0, 0), "red").model_copy(update={"support_relations": [rel]})


def test_right_next_to_a_landmark_is_at_its_side_not_on_the_shelf_above_it():
    from finder.clarify_reading import side_by_side

    level, above = _by("level", "next_to", "book", 0.22, 0.2), _by("above", "next_to", "book", 0.09, -0.09)
    assert nearest([level, above], ["level", "above"]) == ["above"]  # the box gap alone favours the wrong one
    assert side_by_side([level, above], ["level", "above"]) == ["level"]
    assert side_by_side([level, _by("b", "beside", "book", 0.3, 0.1)], ["level", "b"]) == []  # both at its side
    assert side_by_side([level, _by("n", "near", "book", 0.1, -0.5)], ["level", "n"]) == []  # "near": any height


class _Measured(_Landmarks):
    class evidence:
        from finder.evidence.relations import RelationThresholds

        thresholds = RelationThresholds()


def test_a_mug_on_a_counter_is_near_another_counter_it_does_not_stand_on():
    from finder.clarify_reading import not_on

    left, right = _cand("c1", (0.0, 0.0, 0.0), (1.0, 0.6, 0.88)), _cand("c2", (1.0, 0.0, 0.0), (2.0, 0.6, 0.88))
    far = _cand("c3", (0.0, 4.0, 0.0), (1.0, 4.6, 0.88))  # its measured top 2 cm below the mugs' bottoms
    at_seam = _cand("seam", (0.8, 0.2, 0.9), (0.9, 0.3, 1.0))  # on c1, 10 cm from c2
    alone = _cand("alone", (0.2, 4.2, 0.9), (0.3, 4.3, 1.0))  # on c3, 3.4 m from the others
    table = _cand("table", (3.0, 2.0, 0.75), (3.1, 2.1, 0.85))  # on a table, 1 m from c2
    assert held_by(at_seam, left) and held_by(alone, far) and not held_by(at_seam, right)
    pool = _Measured([at_seam, alone, table], [left, right, far])
    cards = [_by("seam", "near", "c1", 0.0), _by("alone", "near", "c3", 0.0), _by("table", "near", "c2", 1.0)]
    assert not_on(pool, cards, ["seam", "alone", "table"]) == ["seam", "table"]  # "alone" is only on its counter
    assert not_on(pool, cards[1:], ["alone", "table"]) == ["table"]
    assert not_on(pool, cards[:1] + cards[2:], ["seam", "table"]) == []  # neither only on a counter


def test_close_to_the_chair_is_not_the_one_by_the_armchair():
    from finder.clarify_reading import named_exactly

    chair = _cand("chair", (0.0, 0.0, 0.0), (0.5, 0.5, 0.9)).model_copy(update={"label": "chair"})
    arm = _cand("arm", (3.0, 0.0, 0.0), (3.8, 0.8, 0.9)).model_copy(update={"label": "armchair"})
    pool = _Landmarks([], [chair, arm])
    by_chair, by_arm = _by("a", "near", "chair", 0.38, target="chair"), _by("b", "near", "arm", 0.25, target="chair")
    assert nearest([by_chair, by_arm], ["a", "b"]) == []  # not clearly nearer either
    assert named_exactly(pool, [by_chair, by_arm], ["a", "b"]) == ["a"]
    assert named_exactly(pool, [by_chair, by_chair.model_copy(update={"candidate_key": "c"})], ["a", "c"]) == []
    unmeasured = by_arm.model_copy(update={"support_relations": []})
    assert named_exactly(pool, [by_chair, unmeasured], ["a", "b"]) == []  # one landmark not measured


def test_by_the_purple_candle_is_not_the_one_by_the_pink_candle(monkeypatch):
    import finder.clarify_reading as cr
    from finder.cli import plan_query
    from finder.evidence.readback import Reading

    colours = {"purple": "purple", "pink": "pink"}
    monkeypatch.setattr(cr, "candidate_color", lambda scene, lm, views, points: (colours.get(lm.key), None))
    purple = _cand("purple", (0.0, 0.0, 1.2), (0.1, 0.1, 1.4)).model_copy(update={"label": "candle"})
    pink = _cand("pink", (1.0, 0.0, 0.4), (1.1, 0.1, 0.6)).model_copy(update={"label": "candle"})
    pool = _Measured([], [purple, pink])
    pool.scene, pool.points = None, {}
    plan = plan_query("the book at the side of the purple candle")
    a, b = _by("a", "beside", "purple", 0.11, target="candle"), _by("b", "beside", "pink", 0.2, target="candle")
    r = Reading("", plan, cards=[a, b], selected=["a", "b"])
    assert cr.landmark_colour(pool, r, ["a", "b"]) == ["a"]
    assert cr.landmark_colour(pool, r, ["b"]) == []  # none by a purple one
    plain = Reading("", plan_query("the book at the side of the candle"), cards=[a, b], selected=["a", "b"])
    assert cr.landmark_colour(pool, plain, ["a", "b"]) == []  # no colour said of the landmark
