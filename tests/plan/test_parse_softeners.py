"""Softened words and hedged places: "kind of blue", "a bit big", "slightly taller", "a little to
the left of", "a plant anywhere near the window" (``grammar.rewrites.softened``)."""

from __future__ import annotations

import pytest

from finder.plan.parse import parse_query


@pytest.mark.parametrize(
    ("query", "colour", "size"),
    [
        ("the mug thats kinda blue", "blue", None),
        ("the lamp that is sort of tall", None, "tall"),
        ("the lamp that is a bit big", None, "big"),
        ("a little mug on the desk", None, "little"),  # "a little" before a noun is its size
    ],
)
def test_a_softener_before_an_adjective_leaves_the_adjective(query: str, colour: str | None, size: str | None) -> None:
    t = parse_query(query).primary
    assert t is not None and (t.attributes.color, t.attributes.size) == (colour, size)
    assert not [o for o in t.attributes.other if o in {"kind", "sort", "bit", "kind blue"}]


def test_a_softened_place_or_comparative_is_the_place_or_comparative() -> None:
    q = parse_query("the mug a little to the left of the kettle")
    assert q.primary is not None and q.primary.name == "mug" and q.primary.attributes.size is None
    assert [(s.name, s.relation) for s in q.supports] == [("kettle", "left_of")]
    q = parse_query("the chair that's a bit further from the table than the others")
    assert q.primary is not None and q.primary.attributes.other == [] and q.ranking is not None


def test_a_kind_of_noun_names_the_noun() -> None:
    q = parse_query("a kind of vase on the shelf")
    assert q.primary is not None and q.primary.name == "vase"


def test_anywhere_before_a_place_hedges_it_and_is_no_detail() -> None:
    q = parse_query("can u see a plant anywhere near the windw")
    assert q.primary is not None and q.primary.name == "plant" and q.primary.attributes.other == []
    assert [(s.name, s.relation) for s in q.supports] == [("window", "near")]


@pytest.mark.parametrize(
    ("query", "landmark", "relation"),
    [
        ("the towel that is hanging, not the one folded on the counter", "counter", "on"),
        ("the towel, not the one that is folded on the counter", "counter", "on"),
        ("the mug, not the ones stacked by the sink", "sink", "near"),
        ("the mug that is not lying on the desk", "desk", "on"),
    ],
)
def test_a_participle_after_the_one_keeps_the_denial(query: str, landmark: str, relation: str) -> None:
    # "not the one folded on the counter" denies the counter; it never puts the towel on it
    q = parse_query(query)
    assert q.primary is not None and [(s.name, s.relation, s.negated) for s in q.supports] == [
        (landmark, relation, True)
    ]


def test_a_participle_said_of_the_target_is_a_detail_not_a_denial() -> None:
    q = parse_query("the one folded on the counter")
    assert [(s.name, s.negated) for s in q.supports] == [("counter", False)]


@pytest.mark.parametrize("verb", ["faces", "faced", "facing", "turned", "points"])
def test_any_form_of_facing_away_is_noted_not_read_as_far(verb: str) -> None:
    q = parse_query(f"the couch that {verb} away from the window")
    assert q.primary is not None and q.primary.name == "sofa"
    assert not q.supports, q.supports  # "away from" is no "not near": the sofa may stand by the window


@pytest.mark.parametrize(
    ("query", "target", "landmark", "relation"),
    [
        ("there is a tv on the wall. find the cabinet below it", "cabinet", "tv", "under"),
        ("I see a sofa. where is the lamp next to it?", "lamp", "sofa", "next_to"),
        ("there is a bed. could you get me the bag on it", "bag", "bed", "on"),
    ],
)
def test_a_later_request_for_another_object_makes_the_earlier_one_its_landmark(
    query: str, target: str, landmark: str, relation: str
) -> None:
    q = parse_query(query)
    assert q.primary is not None and q.primary.name == target
    assert [(s.name, s.relation, s.negated) for s in q.supports] == [(landmark, relation, False)]


def test_a_later_sentence_about_another_object_that_asks_for_nothing_stays_a_landmark() -> None:
    q = parse_query("this is a brown chair. there is a table next to it.")
    assert q.primary is not None and q.primary.name == "chair"
    assert [s.name for s in q.supports] == ["table"]


@pytest.mark.parametrize(
    "query",
    [
        "which chair is further from the door, the red one or the blue one",
        "is the red chair or the blue chair closer to the door",
        "the red mug or the blue one, whichever is closer to the sink",
    ],
)
def test_a_choice_between_two_of_one_kind_applies_neither_colour(query: str) -> None:
    # the red one is no constraint: the blue one may be the answer, and the ranking compares both
    q = parse_query(query)
    assert q.primary is not None and q.primary.attributes.color is None and q.ranking is not None
    assert any("a choice between red and blue" in n for n in q.notes)


def test_appositives_that_agree_are_merged_as_before() -> None:
    t = parse_query("the lamp, the tall one, the white one").primary
    assert t is not None and (t.attributes.size, t.attributes.color) == ("tall", "white")
    t = parse_query("the mug, not the white one").primary
    assert t is not None and t.attributes.not_color == "white"


@pytest.mark.parametrize(
    ("query", "order"), [("the monitor on the right of the two", "max"), ("the chair on the left of the three", "min")]
)
def test_a_side_of_the_targets_own_group_is_a_lateral_ranking(query: str, order: str) -> None:
    q = parse_query(query)
    assert q.ranking is not None and (q.ranking.quantity, q.ranking.order) == ("lateral", order)
    assert not q.supports


def test_a_side_of_a_landmark_stays_a_relation() -> None:
    q = parse_query("the chair on the left of the table")
    assert q.ranking is None and [(s.name, s.relation) for s in q.supports] == [("table", "left_of")]


def test_furniture_guessed_after_a_smaller_object_is_where_it_is_either_place() -> None:
    q = parse_query("omg where did i put my laptop, maybe the desk or the couch")
    assert q.primary is not None and q.primary.name == "laptop" and not q.choices
    assert [(s.name, s.relation, s.either) for s in q.supports] == [("desk", "near", None), ("sofa", "near", "desk")]
    q = parse_query("which is closer to the door, the sofa or the lamp")  # a choice stays a choice
    assert [c.name for c in q.choices] == ["lamp"]


@pytest.mark.parametrize(
    ("query", "target"),
    [
        ("cn u fnd my phn pls its prob on the bed", "phone"),  # vowels dropped
        ("the rmt on the sofa", "remote"),
        ("look for a mug, prob in the kitchen, blueish", "mug"),
    ],
)
def test_text_speak_without_vowels_and_loose_colours_are_read(query: str, target: str) -> None:
    q = parse_query(query)
    assert q.primary is not None and q.primary.name == target
    if "blueish" in query:
        assert q.primary.attributes.color == "blue"


def test_the_digit_one_after_a_description_is_the_pronoun() -> None:
    q = parse_query("wat about the lamp by the sofa? the tall 1")
    assert q.primary is not None and q.primary.name == "lamp" and q.primary.attributes.size == "tall"
    from finder.language.normalize import normalize

    assert normalize("the lamp in bedroom 1").text == "the lamp in bedroom 1"  # a room's number stays


def test_a_part_word_whose_whole_is_a_room_is_no_landmark() -> None:
    # "the stairs" is a room of the world; "the foot" alone names no object to look for
    q = parse_query("the basket at the foot of the stairs")
    assert q.primary is not None and q.primary.name == "basket" and not q.supports
    q = parse_query("the pillow at the foot of the bed")  # a part of an object: that object
    assert [s.name for s in q.supports] == ["bed"]


def test_a_scene_set_first_and_the_object_named_after_is_that_object() -> None:
    q = parse_query(
        "in the bedroom there is a bed with a nightstand on either side. the lamp is on the left nightstand."
    )
    assert q.primary is not None and q.primary.name == "lamp"
    assert [(s.name, s.relation) for s in q.supports] == [("nightstand", "on")]
    assert q.primary.rooms == ["bedroom"]  # the scene's room
    # a later sentence about another object that says where the target is stays a landmark
    q = parse_query("there is a tall cabinet in the corner. it is next to the fridge. the cabinet is white.")
    assert q.primary is not None and q.primary.name == "cabinet" and q.primary.attributes.color == "white"
    q = parse_query("this is a brown chair. the table is next to it.")
    assert q.primary is not None and q.primary.name == "chair"


def test_a_denied_detail_keeps_its_not() -> None:
    # a detail is asked of a VLM verifier: "broken" would ask the opposite of what was said
    t = parse_query("the chair that's not broken").primary
    assert t is not None and t.attributes.other == ["not broken"]
    t = parse_query("the mug that is not white").primary
    assert t is not None and t.attributes.not_color == "white" and t.attributes.other == []


@pytest.mark.parametrize(
    "query",
    ["the lamp, if it's not on the desk then on the shelf", "the keys, if they are not in the bowl then by the door"],
)
def test_if_not_one_place_then_another_is_either_place(query: str) -> None:
    q = parse_query(query)
    first, second = q.supports
    assert second.either == first.name and not first.negated and not second.negated


def test_outside_an_object_is_by_it_and_outside_a_room_is_not_in_it() -> None:
    q = parse_query("the dustbin outside the back door")
    assert q.primary is not None and q.primary.name == "trash can"  # never the door
    assert [(s.name, s.relation) for s in q.supports] == [("door", "near")]
    q = parse_query("the mug outside the kitchen")
    assert not q.supports and any(m.negated and m.values == ["kitchen"] for m in q.mentions)


@pytest.mark.parametrize(
    ("query", "field"),
    [
        ("the blue or green mug", "color"),
        ("the mug, blue or green", "color"),
        ("the blue mug, or maybe green", "color"),
        ("the tall or short lamp", "size"),
    ],
)
def test_values_offered_with_or_are_no_constraint_and_a_colour_is_never_the_target(query: str, field: str) -> None:
    q = parse_query(query)
    assert q.primary is not None and q.primary.name in {"mug", "lamp"} and not q.choices
    assert getattr(q.primary.attributes, field) is None


def test_a_detail_said_as_the_one_it_is_not_is_its_colour_not() -> None:
    t = parse_query("the towel that is not the white one").primary
    assert t is not None and t.attributes.not_color == "white" and t.attributes.other == []
