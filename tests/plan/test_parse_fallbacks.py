"""Speech forms read by mechanism: a fallback place ("or if not there"), a slash for "or", names
that are no typos, a bare person as a relative clause's subject, a name said twice."""

from __future__ import annotations

import pytest

from finder.language import chat as C
from finder.plan.parse import parse_query, tokenize


def _places(q):
    return [(s.name, s.relation, s.either) for s in q.supports]


@pytest.mark.parametrize(
    "query, first, second",
    [
        ("the lamp on the desk, or if not there the one by the bed", ("desk", "on"), ("bed", "near")),
        ("the lamp on the desk, otherwise the one by the bed", ("desk", "on"), ("bed", "near")),
        ("the keys on the table, failing that by the door", ("table", "on"), ("door", "near")),
        ("the mug on the counter, if not then on the table", ("counter", "on"), ("table", "on")),
        ("the book on the shelf or else on the nightstand", ("shelf", "on"), ("nightstand", "on")),
        ("the remote on the sofa; if it's not there, check the coffee table", ("sofa", "on"), ("coffee table", "on")),
        ("is the mug on the desk? if not, try the shelf", ("desk", "on"), ("shelf", "on")),
    ],
)
def test_a_fallback_place_is_an_alternative(query, first, second):
    q = parse_query(query)
    assert _places(q) == [(*first, None), (*second, first[0])]  # either place answers, neither is denied


def test_a_fallback_word_needs_its_comma():
    assert C.fallbacks(tokenize("something else to sit on")) == tokenize("something else to sit on")


def test_a_slash_between_words_is_or():
    q = parse_query("the mug/cup on the desk")
    assert q.primary is not None and q.primary.name == "mug" and [c.name for c in q.choices] == ["cup"]
    assert tokenize("the book on the desk and/or the shelf") == tokenize("the book on the desk or the shelf")


@pytest.mark.parametrize("query", ["the fridge-freezer", "the wardrobe/closet", "the sofa couch"])
def test_a_name_said_twice_is_no_detail(query):
    q = parse_query(query)
    assert q.primary is not None and not q.primary.attributes.other


@pytest.mark.parametrize("query, name", [("the Xbox under the tv", "xbox"), ("the iPad on the sofa", "ipad")])
def test_a_name_is_no_typo(query, name):
    q = parse_query(query)
    assert q.primary is not None and q.primary.name == name and not q.corrections
    assert parse_query(query.lower()).primary.name != name  # said plainly, it may be a typo


def test_a_verb_after_a_determiner_is_a_noun():
    q = parse_query("my kindle")
    assert q.primary is not None and q.primary.name == "kindle"


@pytest.mark.parametrize(
    "query, target, detail",
    [
        ("the mug mum hung", "mug", "mum hung"),
        ("the picture dad painted", "picture frame", "dad painted"),
        ("the box dad left on the table", "box", "dad left"),
    ],
)
def test_a_bare_person_opens_a_relative_clause(query, target, detail):
    q = parse_query(query)
    assert q.primary is not None and q.primary.name == target and detail in q.primary.attributes.other


def test_a_machine_is_no_person():
    q = parse_query("the notebook computer in the office")
    assert q.primary is not None and q.primary.name == "laptop"


def test_a_thing_wordnet_knows_takes_a_relative_clause():
    q = parse_query("the keys I left behind on the table")
    assert q.primary is not None and q.primary.name == "key"
    assert [(s.name, s.relation) for s in q.supports] == [("table", "on")]


def test_whatever_names_nothing_and_its_landmark_is_no_target():
    assert parse_query("whatever is on top of the fridge").primary is None
    q = parse_query("bring me whatever's on the nightstand, the lamp I mean")  # named after the place
    assert q.primary is not None and q.primary.name == "lamp"
    assert [(s.name, s.relation) for s in q.supports] == [("nightstand", "on")]


@pytest.mark.parametrize(
    "query, landmark",
    [
        ("the remote which should be on the sofa but isn't", "sofa"),
        ("the remote, it should be on the sofa but it isn't there", "sofa"),
        ("the keys, usually on the hook but not today", "hook"),
    ],
)
def test_a_place_said_then_denied_is_negated(query, landmark):
    q = parse_query(query)
    assert [(s.name, s.relation, s.negated) for s in q.supports] == [(landmark, "on", True)]


def test_a_denial_with_more_words_is_no_denial_of_the_place():
    q = parse_query("the mug on the desk but not the white one")
    assert [(s.name, s.negated) for s in q.supports] == [("desk", False)]
    assert q.primary.attributes.not_color == "white"


def test_a_qualified_landmark_denied_is_no_conflict():
    from finder.config import FinderConfig
    from finder.plan.rule_planner import RulePlanner
    from finder.state import FinderRequest, LoopState

    request = FinderRequest(query="the book on the shelf, but not the top shelf")
    plan = RulePlanner().plan(request, LoopState(request=request), None, FinderConfig())
    assert plan.primary.name == "book" and "not applied" in plan.notes


def test_text_speak_with_is_no_slash_or():
    assert tokenize("the lamp w/ the white shade") == tokenize("the lamp with the white shade")
    assert "without" in tokenize("the mug w/o a handle")


def test_a_typo_in_a_noun_slot_is_never_read_as_a_person():
    q = parse_query("the hoodie on the chair")  # no WordNet lemma; "foodie" is one edit away, a person
    assert q.primary is not None and q.primary.name == "hoodie" and not q.corrections


@pytest.mark.parametrize(
    "query, colour, size, places",
    [
        ("the mug: white, ceramic, chipped, on the counter by the kettle", "white", None, ["counter", "kettle"]),
        ("the lamp. tall and white, by the sofa.", "white", "tall", ["sofa"]),
        ("the vase. blue.", "blue", None, []),
    ],
)
def test_a_later_sentence_of_attribute_words_describes_the_target(query, colour, size, places):
    q = parse_query(query)
    a = q.primary.attributes
    assert q.primary.name in query and a.color == colour and a.size == size
    assert [s.name for s in q.supports] == places


def test_a_between_said_beside_another_place_is_a_choice():
    q = parse_query("between the mug and the cup, which one is on the desk")
    assert q.primary.name == "mug" and [c.name for c in q.choices] == ["cup"]
    assert [(s.name, s.relation) for s in q.supports] == [("desk", "on")]


def test_one_out_of_two_named_objects_is_a_choice():
    q = parse_query("the bigger one out of the vase and the jar")
    assert q.primary.name == "vase" and [c.name for c in q.choices] == ["jar"] and q.ranking.word == "bigger"


@pytest.mark.parametrize("query", ["the table without drawers", "the mug without a handle"])
def test_a_part_said_missing_is_a_detail_not_a_landmark(query):
    q = parse_query(query)
    assert not q.supports and any(o.startswith("without ") for o in q.primary.attributes.other)


@pytest.mark.parametrize(
    "query, order, room",
    [
        ("the plant on the left side of the room", "min", None),
        ("the chair on the right hand side of the room", "max", None),
        ("the lamp on the far left side of the kitchen", "min", "kitchen"),
    ],
)
def test_a_side_of_the_room_is_the_lateral_extreme(query, order, room):
    q = parse_query(query)
    assert q.ranking is not None and (q.ranking.quantity, q.ranking.order) == ("lateral", order)
    assert not q.supports and (room is None or any(room in m.values for m in q.mentions))


@pytest.mark.parametrize(
    "query",
    [
        "the chair that is furthest from everything",
        "the lamp farthest away from everything else",
        "the chair away from everything",
        "the lamp that isn't near anything",
    ],
)
def test_away_from_everything_is_the_most_isolated(query):
    q = parse_query(query)
    assert q.ranking is not None and (q.ranking.quantity, q.ranking.order) == ("isolation", "max") and not q.supports


def test_away_from_a_landmark_stays_a_relation():
    q = parse_query("the chair furthest from the door")
    assert (q.ranking.quantity, q.ranking.reference.name) == ("distance", "door")
    assert [(s.name, s.negated) for s in parse_query("the chair not near the table").supports] == [("table", True)]


@pytest.mark.parametrize(
    "query, target",
    [("the stand for the tv", "tv stand"), ("a rack for shoes", "shoe rack"), ("the lid for the pot", "lid")],
)
def test_a_head_and_its_for_phrase_may_name_a_category(query, target):
    assert parse_query(query).primary.name == target


def test_a_side_before_one_after_a_comma_is_the_sides_extreme():
    q = parse_query("the two chairs by the window, the left one")
    assert q.primary.name == "chair" and (q.ranking.quantity, q.ranking.order) == ("lateral", "min")
    assert [(s.name, s.relation) for s in q.supports] == [("window", "near")]


@pytest.mark.parametrize(
    "query, target",
    [("the guitar propped against the wall", "guitar"), ("the broom stashed behind the fridge", "broom")],
)
def test_a_participle_after_a_thing_is_a_detail(query, target):
    q = parse_query(query)  # before, "guitar propped" ended in a verb: no object named
    assert q.primary is not None and q.primary.name == target and q.primary.attributes.other


def test_a_compound_wordnet_knows_is_not_read_by_its_head():
    q = parse_query("the vacuum cleaner in the cupboard")  # before, "cleaner" alone: soap
    assert q.primary is not None and q.primary.name == "vacuum cleaner"


@pytest.mark.parametrize("query", ["the sofa facing away from the tv", "the chair with its back to the window"])
def test_facing_away_is_noted_not_measured(query):
    q = parse_query(query)  # before, "away from the tv": not near it, which a sofa by the tv is
    assert not q.supports and any("not measured" in n for n in q.notes)
