"""A room named by what is in it ("the pillow in the room with the sofa"): the same_room relation,
read from the room's forms (``plan.room_places``) and measured on the candidates' rooms."""

from __future__ import annotations

import pytest

from finder.api import Finder
from finder.config import preset
from finder.evidence import relations as rel
from finder.find_cli import demo_scene_path
from finder.plan.parse import parse_query
from finder.scene import load_scene
from finder.state import FinderRequest
from support.stage_inputs import box_candidate as cand

PILLOW = cand("P", (1.0, 1.0, 0.5), (1.4, 1.3, 0.7), "pillow")
BED = cand("B", (0.0, 0.0, 0.0), (2.0, 1.6, 0.5), "bed", "support")
SOFA = cand("S", (6.0, 0.0, 0.0), (8.0, 1.0, 0.8), "sofa", "support")


def test_same_room_holds_when_a_landmark_lies_in_the_candidates_room():
    rooms = {"P": "bedroom_1", "B": "bedroom_1", "S": "living_1"}
    nearest, (ok, dist, metrics) = rel.same_room(PILLOW, [SOFA, BED], rooms)
    assert ok is True and dist == 0.0 and metrics["landmarks_in_room"] == 1.0 and nearest is BED
    assert rel.same_room(PILLOW, [SOFA], rooms)[1][0] is False  # every landmark in another room
    assert rel.same_room(PILLOW, [SOFA], {"P": "bedroom_1"})[1][0] is None  # a landmark in no known room
    assert rel.same_room(PILLOW, [BED], {"B": "bedroom_1"})[1][0] is None  # the candidate in none
    assert rel.same_room(PILLOW, [PILLOW], {"P": "bedroom_1"})[1][0] is None  # itself is no landmark


@pytest.mark.parametrize(
    "query, landmark",
    [
        ("the wardrobe in the room with the bed", "bed"),
        ("the lamp in the same room as the piano", "piano"),
        ("the chair in the room where the tv is", "tv"),
        ("the towel in whichever room has the bathtub", "bathtub"),
        ("the plant in the room that has the fireplace", "fireplace"),
        ("the book in the room with the blue sofa", "sofa"),
        ("the lamp in the room containing the piano", "piano"),
    ],
)
def test_a_room_named_by_what_is_in_it_is_the_same_room_as_that(query, landmark):
    q = parse_query(query)
    assert [(s.name, s.relation) for s in q.supports] == [(landmark, "same_room")]
    assert q.primary is not None and not q.primary.attributes.other  # no landmark left as a detail


def test_a_room_with_no_object_after_it_is_left_as_said():
    q = parse_query("the mug in the room with a view")
    assert not any(s.relation == "same_room" for s in q.supports)


@pytest.mark.parametrize(
    "query, landmark, relation",
    [
        ("the bookcase in the living room with two books on top", "book", "holds"),
        ("the counter in the kitchen with 2 jars on it", "jar", "holds"),
        ("the shelf in the room with the vase on it", "vase", "holds"),
    ],
)
def test_what_the_target_holds_is_no_room_landmark(query, landmark, relation):
    assert [(s.name, s.relation) for s in parse_query(query).supports] == [(landmark, relation)]


def test_a_named_room_with_a_landmark_keeps_its_scope():
    q = parse_query("the chair in the bedroom that has the desk")
    assert [(s.name, s.relation) for s in q.supports] == [("desk", "same_room")]
    assert any(m.kind == "room" and "bedroom" in m.values for m in q.mentions)


@pytest.mark.parametrize(
    "query, room",
    [("the pillow in the room with the sofa", "living_room"), ("the pillow in the room with the bed", "bedroom")],
)
def test_the_loop_finds_the_one_in_the_room_with_the_landmark(query, room):
    scene = load_scene(demo_scene_path())
    res = Finder(preset("adaptive")).find(scene, FinderRequest(query=query))
    want = [o for o in scene.objects if o.category == "pillow" and o.room == room]
    assert res.status == "found" and res.label == "pillow" and len(want) == 1
    assert sum((a - b) ** 2 for a, b in zip(res.centroid, want[0].centroid)) ** 0.5 < 0.5


def test_a_room_said_with_a_reduced_clause_is_the_same_room():
    q = parse_query("the lamp in whatever room the piano is in")  # before: inside the piano
    assert [(s.name, s.relation) for s in q.supports] == [("piano", "same_room")]
