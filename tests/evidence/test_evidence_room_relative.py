"""The room as a landmark, measured (issue 26, item 7): in_middle from the room's footprint,
against_wall to an object landmark's wall ("along the wall with the window"), and the cards
that carry them."""

from __future__ import annotations

import numpy as np
import pytest

from finder.config import FinderConfig
from finder.evidence import relations as rel
from finder.evidence.cards import GeometricEvidenceBuilder
from finder.scene.model import Intrinsics, Room
from finder.state import (
    FinderRequest,
    RelationSpec,
    ScopePlan,
    SearchPlan,
    SupportPolicy,
    TargetSpec,
)
from support.scenes import fake_scene
from support.stage_inputs import box_candidate

T = rel.RelationThresholds()
ROOM = np.array([[0.0, 0.0], [6.0, 0.0], [6.0, 4.0], [0.0, 4.0]])  # 6 m x 4 m: half-extents 3 m, 2 m


def box(key, cx, cy, w=0.4, d=0.4, h=0.8, target="plant", role="primary"):
    return box_candidate(key, (cx - w / 2, cy - d / 2, 0.0), (cx + w / 2, cy + d / 2, h), target, role)


# ---------------------------------------------------------------- in_middle
def test_the_centre_of_the_room_is_its_middle():
    ok, dist, m = rel.middle(box("a", 3.0, 2.0), ROOM, T)
    assert ok is True and dist == pytest.approx(0.0)
    assert m["centre_wall_distance"] == pytest.approx(2.0)
    assert m["room_inradius"] == pytest.approx(2.0, abs=0.05)  # half the short side
    assert m["middle_needed"] == pytest.approx(1.0)  # middle_gap: the room is large enough


def test_by_a_wall_is_not_the_middle():
    ok, dist, _ = rel.middle(box("a", 0.3, 2.0), ROOM, T)
    assert ok is False and dist == pytest.approx(0.7)
    assert rel.middle(box("a", 3.0, 3.7), ROOM, T)[0] is False  # against the far long wall


@pytest.mark.parametrize(
    "clearance, want",
    [
        (1.5, True),
        (1.0, True),  # middle_gap itself: the open floor a metre out from every wall
        (0.9, None),  # short of it: a partial box, too close to call
        (0.62, None),  # just above middle_floor x the gap
        (0.5, False),  # by the wall
    ],
)
def test_the_clearance_boundary(clearance, want):
    # out from the x = 6 wall, 2 m from the long walls
    assert rel.middle(box("a", 6.0 - clearance, 2.0, w=0.2, d=0.2), ROOM, T)[0] is want


@pytest.mark.parametrize(
    "clearance, want",
    [
        (0.9, True),  # a 2.4 m wide room: 0.75 of its largest clearance (1.2 m) is needed
        (0.6, None),
        (0.5, False),
    ],
)
def test_a_small_room_needs_a_share_of_its_clearance(clearance, want):
    room = np.array([[0.0, 0.0], [2.4, 0.0], [2.4, 2.4], [0.0, 2.4]])
    ok, _, m = rel.middle(box("a", 1.2, clearance, w=0.2, d=0.2), room, T)
    assert ok is want and m["middle_needed"] == pytest.approx(0.9)


def test_a_large_rug_centred_in_the_room_is_in_its_middle():
    rug = box("rug", 3.0, 2.0, w=4.6, d=3.0, h=0.02, target="rug")  # its edges 0.5 m from the walls
    assert rel.middle(rug, ROOM, T)[0] is True


def test_the_notch_of_an_l_shaped_room_is_not_its_middle():
    ell = np.array([[0, 0], [6, 0], [6, 2], [2, 2], [2, 6], [0, 6]], float)
    assert rel.middle(box("a", 4.0, 4.0), ell, T)[0] is False  # in the notch: outside the room
    assert rel.middle(box("a", 1.0, 1.0), ell, T)[0] is True  # where the arms meet: 1 m from every wall


def test_the_tolerances_are_thresholds_fields():
    loose = rel.RelationThresholds(middle_gap=0.4)
    assert rel.middle(box("a", 5.5, 2.0, w=0.2, d=0.2), ROOM, loose)[0] is True
    assert rel.middle(box("a", 3.0, 2.0), None, T) == (None, None, {})
    assert rel.MEASURES["middle"] is rel.middle


# ---------------------------------------------------------------- against the wall a landmark is on
WALLS = (ROOM, np.roll(ROOM, -1, axis=0))  # the room's four edges as segments


def test_against_the_wall_the_window_is_on():
    shelf = box("shelf", 0.25, 1.5, w=0.4, d=1.0, h=1.8, target="shelf")  # against the x = 0 wall
    window = box("w", 0.0, 3.2, w=0.1, d=1.0, h=1.0, target="window", role="support")  # set in that wall
    other = box("w2", 3.0, 4.0, w=1.0, d=0.1, h=1.0, target="window", role="support")  # the y = 4 wall
    ok, dist, m = rel.same_wall(shelf, window, WALLS, T)
    assert ok is True and m["wall_distance"] == pytest.approx(0.05)
    assert rel.same_wall(shelf, other, WALLS, T)[0] is False
    sup, (best, _, _) = rel.best_same_wall(shelf, [other, window], WALLS, T)
    assert sup.key == "w" and best is True


def test_a_wall_split_by_a_doorway_is_one_wall():
    # the x = 0 wall in two segments, a doorway between y 2.6 and 3.4
    segs = (np.array([[0.0, 0.0], [0.0, 3.4]]), np.array([[0.0, 2.6], [0.0, 4.0]]))
    shelf = box("shelf", 0.25, 1.0, w=0.4, d=1.0, target="shelf")
    picture = box("p", 0.03, 3.7, w=0.05, d=0.5, target="picture", role="support")
    assert rel.same_wall(shelf, picture, segs, T)[0] is True


def test_not_against_any_wall_is_not_along_the_windows_wall():
    table = box("table", 3.0, 2.0, w=1.0, d=1.0, target="table")
    window = box("w", 0.0, 2.0, w=0.1, d=1.0, target="window", role="support")
    assert rel.same_wall(table, window, WALLS, T)[0] is False
    assert rel.same_wall(table, window, (np.zeros((0, 2)), np.zeros((0, 2))), T) == (None, None, {})


# ---------------------------------------------------------------- cards
K = Intrinsics(fx=300.0, fy=300.0, cx=159.5, cy=119.5, width=320, height=240)
ROOMS = [
    Room(name="living_1", category="living room", box=(0, 0, 6, 4), z_range=(0.0, 2.6)),
    Room(name="hall_1", category="hall", box=(6, 0, 8, 4), z_range=(0.0, 2.6)),
]


def _plan(primary_relation=None, *supports):
    primary = TargetSpec(name="plant", role="primary", phrases=["plant", "potted plant"], relation=primary_relation)
    return SearchPlan(primary=primary, supports=list(supports), scope_plan=ScopePlan())


def _build(p, primaries, supports, rooms=ROOMS):
    scene = fake_scene([], K, name="t", rooms=list(rooms))
    req = FinderRequest(query="the plant in the middle of the room")
    return GeometricEvidenceBuilder().build(scene, req, p, primaries, supports, 0, FinderConfig())


def test_cards_measure_in_middle_against_the_candidates_own_room():
    p = _plan(RelationSpec(type="in_middle", reference="room"))
    centre, by_wall, hall = box("c", 3.0, 2.0), box("w", 0.3, 2.0), box("h", 7.0, 2.0)
    by = {c.candidate_key: c.support_relations[0] for c in _build(p, [by_wall, centre, hall], {}).cards}
    assert (by["c"].relation, by["c"].satisfied, by["c"].source) == ("in_middle", True, "geometry")
    assert by["w"].satisfied is False
    assert by["h"].satisfied is True  # the middle of the hall, its own room (2 m x 4 m)
    none = _build(p, [centre], {}, rooms=[]).cards[0].support_relations[0]
    assert none.satisfied is None and none.source == "unavailable"


def test_cards_negate_in_middle_and_rank_by_it():
    p = _plan(RelationSpec(type="in_middle", reference="room", negated=True))
    cards = _build(p, [box("c", 3.0, 2.0), box("w", 0.3, 2.0)], {}).cards
    by = {c.candidate_key: c for c in cards}
    assert by["w"].support_relations[0].satisfied is True and by["c"].support_relations[0].satisfied is False
    assert cards[0].candidate_key == "w"


def test_cards_measure_against_the_wall_of_a_landmark():
    window = TargetSpec(
        name="window",
        role="support",
        phrases=["window", "window"],
        relation=RelationSpec(type="against_wall", reference="window"),
        support_policy=SupportPolicy(semantic_type="verifier", execution_mode="global", expected_value=0.5),
    )
    p = _plan(None, window)
    on_it = box("s1", 0.25, 1.5, w=0.4, d=1.0, target="plant")
    other_wall = box("s2", 3.0, 0.25, w=1.0, d=0.4, target="plant")
    win = box("win", 0.0, 3.2, w=0.1, d=1.0, target="window", role="support")
    by = {c.candidate_key: c.support_relations[0] for c in _build(p, [on_it, other_wall], {"window": [win]}).cards}
    assert (by["s1"].satisfied, by["s1"].support_candidate_key, by["s1"].source) == (True, "win", "detected")
    assert by["s2"].satisfied is False
    gone = _build(p, [on_it], {"window": []}).cards[0].support_relations[0]
    assert gone.satisfied is None and gone.source == "unavailable"


# ---------------------------------------------------------------- in_corner
@pytest.mark.parametrize(
    "x, want",
    [
        (0.4, True),  # its far side 0.4 m + 0.2 from the x = 0 wall: the box within corner_gap of both
        (0.6, None),  # 0.5 m from the second wall: a partial box may fall short of the corner
        (1.2, False),  # 1.0 m: along one wall, not in the corner
    ],
)
def test_in_corner_just_past_the_gap_is_too_close_to_call(x, want):
    plant = box("p", x, 0.25, w=0.2, d=0.4)  # against the y = 0 wall
    ok, gap, m = rel.corner(plant, WALLS, T)
    assert ok is want and gap == pytest.approx(m["corner_gap"])
