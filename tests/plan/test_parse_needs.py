"""A request that names no object, read as a need (finder.plan.parse.needs), a purpose phrase with a
"with" phrase or a place before its clause (finder.language.purpose), and known verb or adjective
forms never read as a mistyped object (issue 26). The suite pins the lexical similarity."""

from __future__ import annotations

import pytest

from finder.language import purpose as P
from finder.language.wordnet import get_wordnet
from finder.plan.parse import parse_query, tokenize
from finder.plan.parse.needs import use_verb

pytestmark = pytest.mark.skipif(get_wordnet() is None, reason="WordNet 3.0 data missing")


@pytest.mark.parametrize(
    ("query", "category"),
    [
        ("i need to sleep", "bed"),  # before: the target 'need'
        ("i want to cook dinner", "stove"),  # before: the target 'cook dinner'
        ("gotta brush my teeth", "toothbrush"),  # before: the target 'got'
    ],
)
def test_a_need_said_whole_is_read_by_its_use(query: str, category: str) -> None:
    parsed = parse_query(query)
    assert parsed.primary is not None and parsed.primary.name == category
    res = parsed.primary.resolution
    assert res is not None and res.source.startswith("purpose (a need said whole)")
    assert any(n.startswith("the request read as a need") for n in parsed.notes)


def test_an_unserved_need_names_no_object_rather_than_its_verb() -> None:
    # the lexical measure finds nothing serving 'to pee': the plan says no object is named, never 'need'
    parsed = parse_query("I really need to pee")
    assert parsed.primary is None
    assert any("said of what is to be done" in n for n in parsed.notes)


@pytest.mark.parametrize(
    ("query", "target"),
    [
        ("I need to fix my bike", "bike"),  # a thing said as the verb's object stays the target
        ("where's the cat", "cat"),  # no verb of use
        ("find the hairdryer", None),  # a thing (read by WordNet), never a need
    ],
)
def test_a_named_thing_is_not_read_as_a_need(query: str, target: str | None) -> None:
    parsed = parse_query(query)
    assert parsed.primary is not None
    if target is not None:
        assert parsed.primary.name == target
    res = parsed.primary.resolution
    assert res is None or not res.source.startswith("purpose")


@pytest.mark.parametrize("query", ["the thing you bought", "that stuff on the table"])
def test_an_event_or_a_noun_is_no_verb_of_use(query: str) -> None:
    # "bought" tells an event, not a use; "that stuff" is a noun after a determiner
    assert use_verb(tokenize(query)) is None
    assert parse_query(query).primary is None


@pytest.mark.parametrize(
    ("query", "verb"),
    [
        ("got to print my boarding pass", "print"),
        ("the thing on the wall that ticks", "ticks"),
        ("where can i wash", "wash"),
    ],
)
def test_verbs_of_use_are_found_in_a_verbs_place(query: str, verb: str) -> None:
    tok = tokenize(query)
    at = use_verb(tok)
    assert at is not None and tok[at] == verb


def test_a_with_phrase_before_the_clause_is_part_of_the_purpose() -> None:
    span = P.find_purpose(tokenize("need something with two shoulder straps to haul my gear"))
    assert span is not None and span.clause == "to haul my gear" and "shoulder straps" in span.text


def test_a_place_before_the_clause_stays_the_targets_place() -> None:
    tok = tokenize("somewhere by the door to hang my coat")
    span = P.find_purpose(tok)
    assert span is not None and span.clause == "to hang my coat" and span.place == ("by", "the", "door")
    read = P.read_purpose(tok)
    assert read is not None and read[0][-3:] == ["by", "the", "door"]
    parsed = parse_query("somewhere by the door to hang my coat")
    assert parsed.primary is not None and parsed.primary.name == "coat rack"
    assert [(s.name, s.relation) for s in parsed.supports] == [("door", "near")]


def test_an_adjective_before_a_light_noun_that_is_an_adjective_too() -> None:
    # "surface" is also a WordNet adjective: it is the light noun, not a third modifier
    span = P.find_purpose(tokenize("a low surface in front of the sofa to set my drink on"))
    assert span is not None and span.clause == "to set my drink on" and span.modifiers == ("low",)


def test_a_verb_form_is_no_mistyped_landmark_but_a_noun_in_a_nouns_place_is() -> None:
    slipped = parse_query("the phone might have slipped under a pillow")  # before: a landmark 'shoe'
    assert [s.name for s in slipped.supports] == ["pillow"]
    counted = parse_query("could you locate the counted in the kitchen with 2 jars on it?")
    assert counted.primary is not None and counted.primary.name == "counter"  # after "the": a typo


def test_where_or_how_with_a_question_after_a_verb_of_finding_is_a_purpose() -> None:
    for query in ("where can I check what time it is", "how can I check what time it is"):
        q = parse_query(query)  # before: 'where' refused, 'how' unserved under the lexical measure
        assert q.primary is not None and q.primary.name == "clock"


@pytest.mark.parametrize(
    ("query", "category"),
    [("my hands are wet, anything to dry them?", "towel"), ("I'm freezing, anything to cover up with?", "blanket")],
)
def test_a_purpose_after_a_situation_and_its_comma(query: str, category: str) -> None:
    # before: the situation's noun ('hand (wet)') was the target
    span = P.find_purpose(tokenize(query))
    assert span is not None and span.clause.startswith("to ")
    q = parse_query(query)
    assert q.primary is not None and q.primary.name == category
    errand = parse_query("go to the kitchen and find something to boil water in")  # an errand's room is kept
    assert errand.hard_rooms == ["kitchen"]


def test_a_room_said_before_the_comma_stays() -> None:
    q = parse_query("in the bathroom, something to dry my hands with")
    assert q.primary is not None and q.primary.name == "towel" and q.hard_rooms == ["bathroom"]
