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


@pytest.mark.parametrize(
    ("query", "target", "goal"),
    [
        ("put the book back on the shelf", "book", "back on the shelf"),
        ("hang the towel on the hook", "towel", "on the hook"),
        ("can you move the lamp next to the sofa", "lamp", "next to the sofa"),
        ("pick up the toy from the floor and put it in the toy box", "toy", "in the toy box"),
        ("move the chair away from the desk", "chair", "away from the desk"),
    ],
)
def test_where_an_object_is_to_be_put_is_no_place_of_it(query: str, target: str, goal: str) -> None:
    q = parse_query(query)  # before: on the shelf, on the hook ... ruling out the object where it is
    assert q.primary is not None and q.primary.name == target and q.primary.relation is None
    assert not [s for s in q.supports if s.relation is not None]
    assert f"not read: {goal!r} (where it is to go, not where it is)" in q.notes


@pytest.mark.parametrize(
    ("query", "landmark"),
    [
        ("put the mug that is on the desk in the sink", "desk"),  # where it is, said in its clause
        ("I put my keys on the table", "table"),  # said of the past: where they are
        ("bring me the mug on the table", "table"),  # a verb of fetching
        ("open the drawer under the desk", "desk"),  # no verb of putting
    ],
)
def test_where_an_object_is_stays_its_place(query: str, landmark: str) -> None:
    q = parse_query(query)
    assert [s.name for s in q.supports if s.relation is not None] == [landmark]


@pytest.mark.parametrize(
    ("query", "target"),
    [("which chair is mine", "chair"), ("which towel is mine, the blue or the green one", "towel")],
)
def test_whose_it_is_is_noted_not_read_as_a_mine(query: str, target: str) -> None:
    q = parse_query(query)  # before: no object named ("towel mines")
    assert q.primary is not None and q.primary.name == target
    assert "not read: 'is mine' (whose it is: not measured)" in q.notes


def test_a_later_request_that_only_hands_it_back_leaves_the_first_one_the_request():
    q = parse_query("grab a chair from the dining table and bring it here")  # before: "it" alone, an error
    assert q.primary is not None and q.primary.name == "chair"
    assert parse_query("go to the kitchen and find the red kettle").primary.name == "kettle"


@pytest.mark.parametrize(
    ("query", "target", "landmark"),
    [("check the fridge for milk", "milk", "fridge"), ("search the desk for my keys", "key", "desk")],
)
def test_a_place_searched_for_an_object_asks_for_the_object(query: str, target: str, landmark: str) -> None:
    q = parse_query(query)  # before: the fridge, "milk" not read
    assert q.primary is not None and q.primary.name == target and [s.name for s in q.supports] == [landmark]
    assert parse_query("could you check the cellar for a bucket").hard_rooms == ["cellar"]  # a room: its scope


def test_2_in_a_relation_phrase_is_to():
    q = parse_query("the night stand next 2 the bed")  # before: a bed, "night" and "next" details
    assert q.primary is not None and q.primary.name == "nightstand" and [s.relation for s in q.supports] == ["next_to"]
    assert parse_query("the 2 chairs by the table").primary.name == "chair"


@pytest.mark.parametrize(
    ("query", "target", "landmark"),
    [("cup nxt 2 sink", "cup", "sink"), ("cup kitchen counter", "cup", "counter"), ("mug desk", "mug", "desk")],
)
def test_terse_queries_keep_the_first_object_and_its_place(query: str, target: str, landmark: str) -> None:
    q = parse_query(query)  # before: the sink, the counter (the place said last)
    assert q.primary is not None and q.primary.name == target and [s.name for s in q.supports] == [landmark]


def test_a_later_request_handing_it_on_and_a_question_about_its_room_name_the_object():
    q = parse_query("robot, pick up the red cup from the table and bring it to the kitchen")  # before: an error
    assert q.primary is not None and q.primary.name == "cup" and q.primary.attributes.color == "red"
    q = parse_query("which room has the piano")  # before: no object named ("which room")
    assert q.primary is not None and q.primary.name == "piano"
    assert parse_query("the wall by the door").primary is None  # a part of the room stays no object
