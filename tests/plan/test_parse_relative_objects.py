"""A relative clause on an object that is no vocabulary category ("the drawer where I keep my
socks", "the rack that holds the towels"): the object before the clause is the target, never a
noun inside the clause (``noun_phrase._after_object``), and the clause is read where it can be
(``grammar.rewrites.where_is``, the holding verbs of ``relations``)."""

from __future__ import annotations

import pytest

from finder.plan.parse import parse_query


@pytest.mark.parametrize(
    ("query", "head", "detail"),
    [
        ("the drawer where I keep my socks", "drawer", "keep socks"),
        ("the suitcase that I packed yesterday", "suitcase", "packed yesterday"),
        ("the whiteboard that someone wrote on", "whiteboard", "wrote"),
    ],
)
def test_the_object_before_a_clause_is_the_target(query: str, head: str, detail: str) -> None:
    t = parse_query(query).primary
    assert t is not None and (t.resolution.word if t.resolution else t.name) == head
    assert detail in t.attributes.other
    assert not parse_query(query).supports


@pytest.mark.parametrize(
    ("query", "landmark", "relation"),
    [
        ("the rack that holds the towels", "towel", "holds"),
        ("the basket that contains apples", "apple", "holds"),
        ("the shelf which supports the plant", "plant", "holds"),
        ("the stand where the tv is", "tv", "near"),
        ("the shelf where the books go", "book", "near"),
        ("the rack where the towels hang", "towel", "near"),
    ],
)
def test_a_clause_that_says_what_the_object_holds_or_has_is_measured(query: str, landmark: str, relation: str) -> None:
    q = parse_query(query)
    assert q.primary is not None and q.primary.name not in {landmark, ""}
    assert [(s.name, s.relation) for s in q.supports] == [(landmark, relation)]


def test_a_question_and_a_room_keep_their_readings() -> None:
    q = parse_query("the chair in the room where the tv is")  # the room is no object with a clause
    assert q.primary is not None and q.primary.name == "chair"
    assert [(s.name, s.relation) for s in q.supports] == [("tv", "same_room")]
    q = parse_query("where did the books go")  # a question's final verb is still dropped
    assert q.primary is not None and q.primary.name == "book" and not q.supports
    q = parse_query("can you tell me which basket is by the door")  # "can" is no object here
    assert q.primary is not None and q.primary.name == "basket"
    assert [(s.name, s.relation) for s in q.supports] == [("door", "near")]


@pytest.mark.parametrize(
    "query",
    [
        "the bookshelf with books on every shelf",
        "the table with a candle on each end",
        "the shelf with a plant on its top",
    ],
)
def test_what_a_holder_has_on_its_parts_is_held(query: str) -> None:
    q = parse_query(query)
    assert q.primary is not None and len(q.supports) == 1
    assert q.supports[0].relation == "holds"  # the bookshelf is on no shelf


@pytest.mark.parametrize("query", ["the keys left on the counter", "the scarf hung on the door"])
def test_a_past_form_after_an_open_vocabulary_noun_is_no_part_of_its_name(query: str) -> None:
    q = parse_query(query)  # before: "keys left", a name no detector knows
    assert q.primary is not None and len(q.primary.name.split()) == 1 and q.supports


@pytest.mark.parametrize(
    ("query", "target", "landmark", "relation"),
    [
        ("the table on which there are two cups", "table", "cup", "holds"),  # before: the table on the cups
        ("the shelf on top of which is a plant", "shelf", "plant", "holds"),
        ("the drawer in which the spoons are", "drawer", "spoon", "holds"),  # before: the spoon
        ("the desk under which the chair is tucked", "desk", "chair", "above"),  # before: on the chair
        ("the table the cat is under", "table", "cat", "above"),
    ],
)
def test_a_relative_clause_opened_by_a_preposition_and_which_holds_its_object(
    query: str, target: str, landmark: str, relation: str
) -> None:
    q = parse_query(query)
    assert q.primary is not None and q.primary.name == target
    assert [(s.name, s.relation) for s in q.supports] == [(landmark, relation)]


def test_a_clause_with_a_verb_of_its_own_stays_a_detail():
    q = parse_query("the lamp the kids knocked over")
    assert q.primary is not None and q.primary.name == "lamp" and not q.supports
