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
