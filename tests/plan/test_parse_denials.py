"""What a query denies is never asked for: "every mug apart from the blue one", "the lamp that is
not the tallest", "the pillow that's not white or grey" (``chat.contrasts``,
``parse.sentence._denied_ranking``, ``clauses._attribute_alternatives``)."""

from __future__ import annotations

import pytest

from finder.plan.parse import parse_query


@pytest.mark.parametrize(
    "query", ["every mug apart from the blue one", "a mug other than the blue one", "the mugs aside from the blue one"]
)
def test_an_exception_marker_denies_what_follows(query: str) -> None:
    t = parse_query(query).primary
    assert t is not None and t.name == "mug" and (t.attributes.color, t.attributes.not_color) == (None, "blue")
    assert parse_query(query).ranking is None  # not "apart": no isolation


def test_set_apart_from_the_others_is_still_isolation() -> None:
    q = parse_query("the pillow that is apart from the other pillows")
    assert q.ranking is not None and q.ranking.quantity == "isolation"


@pytest.mark.parametrize(
    "query",
    ["the lamp that is not the tallest", "the chair which is neither the closest nor the farthest from the door"],
)
def test_a_denied_ranking_is_not_measured(query: str) -> None:
    q = parse_query(query)
    assert q.primary is not None and q.ranking is None
    assert any("a ranking denied is not measured" in n for n in q.notes)
    assert parse_query("the tallest lamp").ranking is not None


def test_colours_denied_with_or_are_both_denied() -> None:
    t = parse_query("the pillow that's not white or grey").primary
    assert t is not None and t.attributes.color is None and t.attributes.not_color == "white"
    assert "not gray" in t.attributes.other  # noted, never asked for


@pytest.mark.parametrize(
    ("query", "target"),
    [
        ("the chair that's identical to the one by the window", "chair"),  # the one by the window is another chair
        ("a chair similar to the one at the desk", "chair"),
        ("the pillow matching the blanket", "pillow"),  # not the blanket
        ("the chair that looks like the one in the office", "chair"),
    ],
)
def test_the_object_compared_with_is_no_place_of_the_target(query: str, target: str) -> None:
    q = parse_query(query)
    assert q.primary is not None and q.primary.name == target and not q.supports and not q.mentions
    assert any("another object it is compared with" in n for n in q.notes)


def test_like_as_the_speakers_verb_compares_nothing() -> None:
    q = parse_query("i like the mug on the desk")
    assert q.primary is not None and q.primary.name == "mug"
    assert [(s.name, s.relation) for s in q.supports] == [("desk", "on")]


def test_an_adverb_before_the_relation_word_keeps_the_denial():
    q = parse_query("the chair that isn't pushed in under the table")  # before: under the table
    assert [(s.name, s.relation, s.negated) for s in q.supports] == [("table", "under", True)]
    q = parse_query("the remote down by the sofa")  # "down" is no detail
    assert q.primary is not None and not q.primary.attributes.other and [s.name for s in q.supports] == ["sofa"]
    assert "upside down" in parse_query("the cup that's upside down on the counter").primary.attributes.other
