"""The room as a landmark, read (issue 26, item 7): the middle of a room, corners, which wall and
a landmark's wall, facing / across the room, and scope words over the whole recording
(``finder.plan.room_places`` and the relation table)."""

from __future__ import annotations

import pytest

from finder.evidence import relations as rel
from finder.language import relations as R
from finder.plan import room_places as RP
from finder.plan.parse import parse_query


def _primary_relation(q):
    r = parse_query(q).primary_relation
    return None if r is None else (r.type, r.negated)


def _support_relations(q):
    return {s.name: s.relation for s in parse_query(q).supports}


# ---------------------------------------------------------------- the table
def test_in_middle_has_a_complete_table_entry():
    d = R.relation("in_middle")
    assert d.family == "structural" and d.inverse is None and d.measure == "middle"
    assert d.measure in rel.MEASURES and not d.pairwise
    assert R.WORDS["in the middle of"] == "in_middle" and R.WORDS["in the centre of"] == "in_middle"
    assert "in the middle of" not in R.relation("near").words  # no longer read as nearness
    assert "away from the middle of" in R.NEGATED_WORDS
    assert R.WORDS["on the same wall as"] == "against_wall"
    assert R.WORDS["across the room from"] == "facing"


# ---------------------------------------------------------------- the middle of the room
@pytest.mark.parametrize(
    "query, target",
    [
        ("the plant in the middle of the room", "plant"),
        ("the rug in the centre of the floor", "rug"),
        ("the coffee table in the center of the room", "coffee table"),
        ("the table mid-room", "table"),
        ("the ottoman in the room's centre", "ottoman"),
        ("a stool that stands right at the very middle of the room", "stool"),
        ("the pouf placed centrally", "ottoman"),  # WordNet: a pouf is an ottoman
        ("the armchair towards the middle of the room", "armchair"),
        ("is the rug midroom", "rug"),
    ],
)
def test_the_middle_of_the_room_is_in_middle(query, target):
    p = parse_query(query)
    assert p.primary is not None and p.primary.name == target
    assert _primary_relation(query) == ("in_middle", False)
    assert not p.supports


@pytest.mark.parametrize(
    "query, room",
    [
        ("the rug in the middle of the living room", "living room"),
        ("the table in the centre of the kitchen", "kitchen"),
        ("the plant in the middle of the bedroom floor", "bedroom"),
        ("the rug in the bedroom's centre", "bedroom"),
        ("a stool placed centrally in the kitchen", "kitchen"),
    ],
)
def test_the_middle_of_a_named_room_keeps_the_room(query, room):
    p = parse_query(query)
    assert _primary_relation(query) == ("in_middle", False)
    assert room in p.hard_rooms


@pytest.mark.parametrize(
    "query",
    [
        "the chair not in the middle of the room",
        "the chair away from the middle of the room",
        "it isn't in the centre of the room",
    ],
)
def test_negated_middle(query):
    assert _primary_relation(query) == ("in_middle", True)


@pytest.mark.parametrize(
    "query, landmark",
    [
        ("the vase in the middle of the table", "table"),
        ("the bowl at the centre of the dining table", "dining table"),
        ("the candle in the center of the kitchen table", "table"),
    ],
)
def test_the_middle_of_an_object_is_near_it(query, landmark):
    rels = _support_relations(query)
    assert _primary_relation(query) is None
    assert any(n.endswith(landmark.split()[-1]) and r == "near" for n, r in rels.items()), rels


@pytest.mark.parametrize("query", ["the middle chair", "the middle one of the row of chairs", "the middle drawer"])
def test_a_middle_of_a_group_or_a_part_is_not_the_room(query):
    assert _primary_relation(query) != ("in_middle", False)


# ---------------------------------------------------------------- corners
@pytest.mark.parametrize(
    "query",
    [
        "the chair in the corner of the room",
        "the chair in a corner",
        "the corner chair",
        "the cornered armchair",
        "the lamp tucked into the corner",
        "the plant that is cornered",
        "the floor lamp in the far corner",
    ],
)
def test_corners_are_in_corner(query):
    assert _primary_relation(query) == ("in_corner", False)


def test_a_corner_compound_that_is_a_landmark_keeps_its_landmark():
    rels = _support_relations("the lamp by the corner sofa")
    assert rels.get("sofa") == "near" and _primary_relation("the lamp by the corner sofa") is None


# ---------------------------------------------------------------- walls
@pytest.mark.parametrize(
    "query, qualifier",
    [
        ("the picture on the back wall", "back"),
        ("the cabinet against the far wall", "far"),
        ("the chair by the far left wall", "far left"),
        ("the radiator on the north wall", "north"),
    ],
)
def test_a_wall_qualifier_is_noted_as_not_measured(query, qualifier):
    p = parse_query(query)
    assert _primary_relation(query) == ("against_wall", False)
    assert any(qualifier in n and "not measured" in n for n in p.notes), p.notes


@pytest.mark.parametrize(
    "query, landmark",
    [
        ("the shelf along the wall with the window", "window"),
        ("the picture on the window wall", "window"),
        ("the mirror on the wall where the door is", "door"),
        ("the coat rack against the wall that has the door", "door"),
        ("the bookshelf on the same wall as the tv", "tv"),
    ],
)
def test_the_wall_with_a_landmark_is_that_landmarks_wall(query, landmark):
    rels = _support_relations(query)
    assert rels.get(landmark) == "against_wall", rels


@pytest.mark.parametrize("query", ["the wall clock", "the big wall mirror", "the lamp on the kitchen wall"])
def test_wall_as_a_modifier_or_a_rooms_wall_is_left_alone(query):
    p = parse_query(query)
    assert not any("not measured" in n for n in p.notes)
    assert not any(s.relation == "against_wall" for s in p.supports)


# ---------------------------------------------------------------- facing / across the room
@pytest.mark.parametrize(
    "query, landmark",
    [
        ("the chair across the room from the sofa", "sofa"),
        ("the lamp opposite the window", "window"),
        ("the armchair on the other side of the room from the tv", "tv"),
        ("the desk that faces the window", "window"),
        ("the sofa facing towards the fireplace", "fireplace"),
        ("the stool at the opposite end of the room from the fridge", "fridge"),
    ],
)
def test_across_the_room_is_facing(query, landmark):
    rels = _support_relations(query)
    assert rels.get(landmark) == "facing", rels


# ---------------------------------------------------------------- the whole recording
@pytest.mark.parametrize(
    "query, target",
    [
        ("a mug in any room", "mug"),
        ("is there a towel anywhere", "towel"),
        ("my keys somewhere in the flat", "key"),
        ("the lamp throughout the house", "lamp"),
        ("check all the rooms for my glasses", "glass"),
        ("a book anywhere in the building", "book"),
        ("any umbrella all over the apartment", "umbrella"),
        ("find a pillow in every one of the rooms", "pillow"),
        ("is there a bucket at home", "bucket"),
    ],
)
def test_scope_words_read_as_the_whole_recording(query, target):
    p = parse_query(query)
    assert p.primary is not None and p.primary.name == target
    assert not p.hard_rooms and not p.supports
    assert any("whole recording" in n for n in p.notes), p.notes


@pytest.mark.parametrize("query", ["the mug in the kitchen", "a mug in the box", "the house plant on the shelf"])
def test_a_room_or_an_object_is_no_whole_recording(query):
    assert not any("whole recording" in n for n in parse_query(query).notes)


def test_home_words_come_from_wordnet():
    assert RP.home_word("house") and RP.home_word("flat") and RP.home_word("cottage")
    assert not RP.home_word("box") and not RP.home_word("kitchen") and not RP.home_word("plant")
    assert not RP.home_word("shed")  # an outbuilding: a place of its own, not the whole recording
