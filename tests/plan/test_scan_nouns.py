"""Object names that real scans' labels use and the vocabulary lacks ("the music stand", "a light
switch", "the bathroom vanity"): the phrase is the target, never a word of it or its landmark."""

from __future__ import annotations

import pytest

from finder.plan.parse import parse_query


@pytest.mark.parametrize(
    ("query", "name", "landmark"),
    [
        ("the music stand in front of the piano", "music stand", "piano"),  # WordNet's compound, not "music"
        ("a light switch next to the door", "light switch", "door"),  # no colour "light"
        ("the bathroom vanity below the mirror", "vanity", "mirror"),  # not the mirror
        ("the stand where the tv is", None, "tv"),  # a noun after "the", not a filler verb
    ],
)
def test_a_scan_noun_is_the_target(query: str, name: str | None, landmark: str) -> None:
    q = parse_query(query)
    assert q.primary is not None and q.primary.name and q.primary.name != landmark
    assert name is None or q.primary.name == name
    assert q.primary.attributes.color is None
    assert [s.name for s in q.supports] == [landmark]


def test_light_before_a_colour_or_a_category_is_still_a_shade() -> None:
    assert parse_query("the light blue mug").primary.attributes.color == "light blue"
    assert parse_query("the light chair").primary.attributes.color == "light"
    q = parse_query("where does the lamp stand")  # "stand" after a category stays a verb
    assert q.primary is not None and q.primary.name == "lamp"


def test_a_gloss_reading_is_looked_for_as_itself_first() -> None:
    """ "doorframe: the frame that supports a door" names a frame, not a picture frame: a gloss's
    genus is the category only when nothing of the word's own name is seen."""
    for query, word, category in [
        ("the doorframe of the bathroom", "doorframe", "picture frame"),
        ("the stand", "stand", "table"),
    ]:
        t = parse_query(query).primary
        assert t is not None and t.name == word
        assert t.resolution is not None and t.resolution.tentative and t.resolution.category == category


def test_a_has_landmark_the_target_is_named_by_is_its_detail() -> None:
    q = parse_query("it is a picture on the wall. it is above the bed. it has a black frame.")
    assert q.primary is not None and q.primary.name == "picture frame"
    assert [s.name for s in q.supports] == ["bed"]  # no second picture frame beside it
    assert "black frame" in q.primary.attributes.other


@pytest.mark.parametrize("query", ["the ceiling light by the door", "the desk light"])
def test_light_after_a_noun_is_the_head(query: str) -> None:
    t = parse_query(query).primary
    assert t is not None and t.name == "lamp" and t.attributes.color is None  # not the desk, no shade


@pytest.mark.parametrize("query", ["the wall by the door", "the floor next to the bed"])
def test_a_part_of_the_room_never_makes_its_landmark_the_target(query: str) -> None:
    assert parse_query(query).primary is None  # no object named: never a search for the door
    assert parse_query("on the wall there is a picture").primary.name == "picture frame"


@pytest.mark.parametrize(
    ("query", "said", "landmark"),
    [("the stairs by the door", "stairs", "door"), ("the kitchen next to the fridge", "kitchen", "fridge")],
)
def test_a_room_said_as_the_subject_of_a_place_is_looked_for_as_said(query: str, said: str, landmark: str) -> None:
    q = parse_query(query)  # scans label stairs: the door is no guess at them, nor a room scope
    assert q.primary is not None and q.primary.name == said and not q.primary.rooms
    assert [s.name for s in q.supports] == [landmark] and not q.hard_rooms
    assert parse_query("in the kitchen next to the fridge").primary.name == "fridge"  # the room its scope


@pytest.mark.parametrize(
    ("query", "room"), [("the shoes on the kitchen floor", "kitchen"), ("the picture on the bedroom wall", "bedroom")]
)
def test_a_rooms_floor_or_wall_puts_the_target_in_that_room(query: str, room: str) -> None:
    assert parse_query(query).hard_rooms == [room]  # before: the room was lost without a note


@pytest.mark.parametrize(("query", "whole"), [("the toilet seat", "toilet"), ("is the toilet seat up", "toilet")])
def test_a_part_named_with_its_whole_is_the_whole(query: str, whole: str) -> None:
    t = parse_query(query).primary  # WordNet: a toilet seat is part of a toilet; before: a chair
    assert t is not None and t.name == whole
    assert parse_query("the car seat").primary.name != "car"  # no whole of the vocabulary named


@pytest.mark.parametrize("query", ["the couch on the far side of the room", "the lamp at the far end of the room"])
def test_a_part_of_the_room_said_as_a_place_is_no_landmark(query: str) -> None:
    q = parse_query(query)  # before: a landmark "far side" / "far end", an object no scene holds
    assert q.primary is not None and not q.supports
    assert any("no landmark" in n for n in q.notes)
