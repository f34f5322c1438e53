"""A ranking said after the first one (issue 26: never a constraint the query did not say, every
word not used listed): the plan measures the first ranking; a later one is cut and noted, never
read as a relation ("furthest from the door" as near the door) or its landmark as the target."""

from __future__ import annotations

import pytest

from finder.plan.parse import parse_query


@pytest.mark.parametrize(
    ("query", "target", "first", "second"),
    [
        ("the lamp nearest the bed and furthest from the door", "lamp", "nearest", "furthest from the door"),
        ("the leftmost chair nearest the window", "chair", "leftmost", "nearest the window"),
        ("the trash can furthest from the bed and closest to the desk", "trash can", "furthest", "closest to the desk"),
        ("the second largest chair closest to the door", "chair", "largest", "closest to the door"),
        ("the tallest and widest shelf", "shelf", "tallest", "widest"),
    ],
)
def test_a_second_ranking_is_noted_not_read_as_a_place(query: str, target: str, first: str, second: str) -> None:
    q = parse_query(query)
    assert q.primary is not None and q.primary.name == target
    assert q.ranking is not None and q.ranking.word.endswith(first)
    assert not [s for s in q.supports if s.relation is not None]  # no landmark of a relation: "from the door" is none
    assert any(n.startswith(f"not read: {second!r} (a second ranking") for n in q.notes), q.notes
    assert not q.primary.attributes.other  # the word is no detail either


def test_one_ranking_cuts_nothing():
    q = parse_query("the chair closest to the door on the top floor")
    assert q.ranking is not None and not any("second ranking" in n for n in q.notes)


@pytest.mark.parametrize(
    ("query", "order"),
    [("not the lamp on the left but the one on the right", "max"), ("not the tallest lamp but the shortest", "min")],
)
def test_a_denied_ranking_gives_way_to_the_one_said_after(query: str, order: str) -> None:
    q = parse_query(query)  # before: the leftmost lamp, the opposite of what was asked
    assert q.primary is not None and q.ranking is not None and q.ranking.order == order
    assert parse_query("the lamp that is not the tallest").ranking is None  # denied alone: none
