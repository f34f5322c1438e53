"""A request opened by a verb of going names its object by the place it goes to (issue 26:
never a made-up target): "park next to the dishwasher" is the dishwasher, not a park; "throw this
in the trash" wants the bin. WordNet says which words are verbs of motion or contact."""

from __future__ import annotations

import pytest

from finder.plan.parse import parse_query


@pytest.mark.parametrize(
    ("query", "target", "verb"),
    [
        ("park next to the dishwasher", "dishwasher", "park"),
        ("head over to the printer", "printer", "head"),
        ("come to the dining table", "dining table", "come"),  # before: "come" corrected to "book"
        ("swing by the coffee table", "coffee table", "swing"),  # before: a swing, read as a toy
        ("roll over to the whiteboard", "whiteboard", "roll"),
        ("toss this in the recycling bin", "trash can", "toss this"),
    ],
)
def test_a_verb_of_going_is_no_object_its_place_is(query: str, target: str, verb: str) -> None:
    q = parse_query(query)
    assert q.primary is not None and q.primary.name == target
    assert any(n.startswith(f"not read: {verb!r}") for n in q.notes), q.notes


@pytest.mark.parametrize(
    ("query", "target"),
    [
        ("skis by the door", "skis"),  # WordNet reads "ski" first as a thing: the object said
        ("the light by the bed", "lamp"),  # after a determiner: a noun
        ("lamp next to the bed", "lamp"),  # a category
        ("the backpack that's under the desk", "backpack"),
    ],
)
def test_a_thing_said_first_stays_the_object(query: str, target: str) -> None:
    q = parse_query(query)
    assert q.primary is not None and q.primary.name == target
    assert not any("a verb of going" in n or "what is put there" in n for n in q.notes)
