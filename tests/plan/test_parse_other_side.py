"""The far side of an object from another ("the chair across the table from the window",
``grammar.rewrites.other_side_of``) and the speaker's stance opening a sentence ("standing at the
door, the shelf next to it": ``grammar.rewrites.viewpoint``, the stance's object as "it")."""

from __future__ import annotations

import pytest

from finder.plan.parse import parse_query


def _places(query: str) -> list[tuple[str, str, bool]]:
    q = parse_query(query)
    assert q.primary is not None
    return [(s.name, s.relation, s.negated) for s in q.supports]


@pytest.mark.parametrize(
    "query",
    [
        "the chair across the table from the window",
        "the chair on the other side of the table from the window",
        "the chair on the opposite side of the table from the window",
    ],
)
def test_across_an_object_from_another_is_by_it_and_far_from_the_other(query: str) -> None:
    assert parse_query(query).primary.name == "chair"  # not the table
    assert _places(query) == [("table", "near", False), ("window", "near", True)]


def test_the_far_side_alone_is_by_it_and_the_room_stays_facing() -> None:
    assert _places("the chair on the far side of the table") == [("table", "near", False)]
    assert _places("the tv across the room from the sofa") == [("sofa", "facing", False)]
    assert _places("the chair across from the window") == [("window", "facing", False)]
    assert _places("the rug across the hallway") == []  # a room: where it is, no landmark


@pytest.mark.parametrize(
    ("query", "target", "landmark"),
    [
        ("standing at the door, the shelf next to it", "shelf", "door"),
        ("looking at the tv, the speaker to the left of it", "speaker", "tv"),
        ("if you are sitting on the bed, the lamp next to it", "lamp", "bed"),
    ],
)
def test_a_stance_is_the_speakers_and_its_object_is_it(query: str, target: str, landmark: str) -> None:
    q = parse_query(query)
    assert q.primary is not None and q.primary.name == target
    assert [s.name for s in q.supports] == [landmark]


def test_looking_for_is_a_search_not_a_stance() -> None:
    q = parse_query("I'm looking for the higher nightstand, please")
    assert q.primary is not None and q.primary.name == "nightstand"


@pytest.mark.parametrize(
    ("query", "relation"),
    [
        ("the coat draped over the chair", "on"),  # laid on it: contact, not above
        ("a blanket thrown across the sofa", "on"),
        ("the lamp hanging over the table", "above"),  # a pendant lamp hangs above it
    ],
)
def test_over_after_laying_a_thing_down_is_on(query: str, relation: str) -> None:
    assert [r for _, r, _ in _places(query)] == [relation]
