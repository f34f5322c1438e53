"""Readings of speech around the description (finder.plan.parse, finder.plan.grammar): a pronoun
named after a comma, a comma splice, a clause about the speaker, a place an object was moved to,
contrasts, the end of a row, the opposite side from a landmark, and sound-alike spellings."""

from __future__ import annotations

import pytest

from finder.language import spelling as S
from finder.plan.parse import parse_query


def _supports(q: str) -> list[tuple[str, str | None, bool]]:
    return [(s.name, s.relation, s.negated) for s in parse_query(q).supports]


@pytest.mark.parametrize(
    "query",
    ["can I have the blue one, the mug I mean", "the blue one, the mug", "the red one, I mean the mug"],
)
def test_a_pronoun_named_after_a_comma_is_that_object_with_its_description(query: str) -> None:
    p = parse_query(query).primary
    assert p is not None and p.name == "mug"
    assert p.attributes.color in ("blue", "red")
    assert "i mean" not in p.attributes.other


def test_a_correction_to_a_pronoun_keeps_the_object_and_takes_the_new_description() -> None:
    p = parse_query("the red mug, I mean the blue one").primary
    assert p is not None and (p.name, p.attributes.color) == ("mug", "blue")


def test_not_x_then_the_other_one_denies_the_place_of_x() -> None:
    q = parse_query("not the mug on the table, the other one")
    assert q.primary is not None and q.primary.name == "mug"
    assert ("table", "on", True) in _supports("not the mug on the table, the other one")


def test_a_comma_splice_starts_a_new_clause_not_a_landmark() -> None:
    q = parse_query("a grey office chair facing the desk, it's the chair furthest from the bed")
    assert q.primary is not None and q.primary.name == "office chair"
    assert [s.name for s in q.supports] == ["desk"]  # no "chair" landmark
    assert q.ranking is not None and q.ranking.quantity == "distance"
    assert parse_query("the books on the shelf, they are red").primary.attributes.color == "red"  # type: ignore[union-attr]


@pytest.mark.parametrize(
    ("query", "side"),
    [
        ("the monitor on the left when you sit at the desk", "min"),
        ("the lamp on the right as you walk in", "max"),
        ("the nightstand on the left, looking at the bed from the foot", "min"),
    ],
)
def test_a_clause_about_the_speaker_is_cut_and_the_side_read(query: str, side: str) -> None:
    q = parse_query(query)
    assert q.supports == [] and q.ranking is not None and (q.ranking.quantity, q.ranking.order) == ("lateral", side)
    assert any("not modelled" in n for n in q.notes)


def test_a_speaker_clause_without_a_side_is_noted_as_not_read() -> None:
    q = parse_query("the mug I use when I work")
    assert q.primary is not None and q.primary.name == "mug"
    assert any(n.startswith("not read: 'when i work'") for n in q.notes)


@pytest.mark.parametrize(
    ("query", "landmark"),
    [
        ("the plant that's been moved to the window", "window"),
        ("the chair pulled up to the desk", "desk"),
        ("the bike chained to the radiator", "radiator"),
    ],
)
def test_a_participle_to_a_landmark_is_where_the_thing_is_now(query: str, landmark: str) -> None:
    assert _supports(query) == [(landmark, "near", False)]


def test_to_after_other_verbs_is_no_place() -> None:
    assert _supports("the chair I used to sit in") == []
    assert _supports("the mug I gave to my mum") == []


@pytest.mark.parametrize(
    "query",
    [
        "the pillow on the armchair rather than the one on the sofa",
        "the pillow on the armchair instead of the one on the sofa",
        "the pillow on the armchair as opposed to the one on the sofa",
    ],
)
def test_a_contrast_denies_the_other_place(query: str) -> None:
    assert _supports(query) == [("armchair", "on", False), ("sofa", "on", True)]


def test_a_light_noun_or_a_quantity_of_one_is_no_landmark() -> None:
    assert _supports("the table with the most stuff on it") == []
    assert _supports("the desk with a lot of items on it") == []
    assert [s.name for s in parse_query("the shelf with lots of books").supports] == ["book"]


def test_between_an_object_and_the_wall_is_near_the_object_against_the_wall() -> None:
    q = parse_query("the box between the bed and the wall")
    assert q.against_wall and _supports("the box between the bed and the wall") == [("bed", "near", False)]
    assert [s.relation for s in parse_query("the plant between the sofa and the window").supports] == ["between"] * 2


def test_a_partitive_group_names_the_target_before_any_landmark() -> None:
    q = parse_query("out of all the towels, pick the one hanging by the sink")
    assert q.primary is not None and q.primary.name == "towel"
    assert [s.name for s in q.supports] == ["sink"]


@pytest.mark.parametrize(
    ("query", "quantity", "order"),
    [
        ("the chair at the end of the row", "centrality", "max"),
        ("the stool at either end of the line", "centrality", "max"),
        ("the stool that isn't with the other stools", "isolation", "max"),
    ],
)
def test_group_ends_and_members_apart(query: str, quantity: str, order: str) -> None:
    r = parse_query(query).ranking
    assert r is not None and (r.quantity, r.order) == (quantity, order)


def test_the_end_of_a_landmark_or_a_room_is_no_group_end() -> None:
    assert parse_query("the chair at the end of the table").ranking is None
    assert parse_query("the lamp at the end of the hallway").ranking is None


def test_the_opposite_side_from_a_landmark_is_far_from_it() -> None:
    assert ("door", "near", True) in _supports("the lamp in the opposite corner from the door")
    assert ("door", "near", True) in _supports("the plant at the opposite end from the door")
    assert _supports("the chair on the opposite side of the room from the tv") == [("tv", "facing", False)]


@pytest.mark.parametrize(
    "query", ["all the way at the back of the room, the cabinet", "the cabinet at the back of the room"]
)
def test_the_back_of_the_room_is_the_back(query: str) -> None:
    q = parse_query(query)
    assert q.primary is not None and q.primary.name == "cabinet"
    assert q.ranking is not None and (q.ranking.quantity, q.ranking.order) == ("depth", "max")


def test_the_middle_of_the_room_stays_the_rooms_middle() -> None:
    q = parse_query("the table in the middle of the room")
    assert q.ranking is None and q.primary_relation is not None and q.primary_relation.type == "in_middle"


def test_a_word_spelled_as_it_sounds_reads_as_the_object() -> None:
    assert S.sound_key("fone") == S.sound_key("phone")
    assert S.sound_alike("fone") == "phone"
    q = parse_query("wheres my fone")
    assert q.primary is not None and q.primary.name == "phone"
    assert ("fone", "phone") in q.corrections


@pytest.mark.parametrize(
    ("query", "target", "place"),
    [("mug desk blue", "mug", "desk"), ("remote sofa", "remote", "sofa"), ("blue mug, desk", "mug", "desk")],
)
def test_a_terse_query_lists_the_object_then_where_it_is(query: str, target: str, place: str) -> None:
    q = parse_query(query)
    assert q.primary is not None and q.primary.name == target
    assert [(s.name, s.relation) for s in q.supports] == [(place, "near")]


def test_a_compound_or_a_larger_modifier_stays_one_name() -> None:
    assert parse_query("the sofa cushion").primary.name == "pillow"  # type: ignore[union-attr]
    assert parse_query("the sofa cushion").supports == []
    assert parse_query("the lamp, tall").primary.attributes.size == "tall"  # type: ignore[union-attr]


def test_the_robot_addressed_by_name_is_no_object() -> None:
    q = parse_query("robot, go to the fridge")
    assert q.primary is not None and q.primary.name == "fridge"
    assert parse_query("the lamp, please").primary.name == "lamp"  # type: ignore[union-attr]


@pytest.mark.parametrize(
    ("query", "room"),
    [
        ("the mug in any room except the kitchen", "kitchen"),
        ("anywhere but the bathroom, the towel", "bathroom"),
        ("the lamp anywhere apart from the living room", "living room"),
    ],
)
def test_a_room_said_as_the_exception_is_excluded(query: str, room: str) -> None:
    q = parse_query(query)
    assert q.primary is not None and q.primary.name in ("mug", "towel", "lamp")
    assert any(m.negated and m.values == [room] for m in q.mentions)
    assert room not in q.hard_rooms and q.primary.attributes.other == []


def test_except_an_object_sets_its_description_aside() -> None:
    p = parse_query("the mug except the blue one").primary
    assert p is not None and (p.attributes.color, p.attributes.not_color) == (None, "blue")


@pytest.mark.parametrize("query", ["the cushion with the flower pattern", "a mug with a cat design"])
def test_a_pattern_said_with_with_is_a_detail_not_an_object(query: str) -> None:
    q = parse_query(query)
    assert q.supports == [] and q.primary is not None and q.primary.attributes.other


def test_attributes_joined_by_and_in_a_later_sentence_all_describe_the_target() -> None:
    p = parse_query("this trash can is under the desk. it is grey and small.").primary
    assert p is not None and (p.attributes.color, p.attributes.size) == ("gray", "small")


def test_a_denied_landmark_never_stands_in_for_the_target() -> None:
    q = parse_query("not the one by the door")
    assert q.primary is None or q.primary.name != "door"


def test_the_speaker_saying_what_they_want_starts_a_new_clause() -> None:
    q = parse_query("there are three pillows on the couch, i want the middle one")
    assert [s.name for s in q.supports] == ["sofa"]
    assert q.ranking is not None and q.ranking.quantity == "centrality"


def test_is_x_closer_to_a_or_to_b_keeps_x_as_the_target() -> None:
    q = parse_query("is the lamp closer to the bed or to the desk?")
    assert q.primary is not None and q.primary.name == "lamp" and q.choices == []
    assert q.ranking is not None and q.ranking.reference is not None and q.ranking.reference.name == "bed"


def test_a_place_said_as_past_is_not_where_the_object_is() -> None:
    q = parse_query(
        "my vase, it used to be on the mantelpiece but my brother moved it, I think it's on the bookshelf now"
    )
    assert [s.name for s in q.supports] == ["bookshelf"]
    assert any("where it was" in n for n in q.notes)
    assert parse_query("the lamp that used to be in the bedroom").hard_rooms == []


def test_a_person_is_no_landmark() -> None:
    q = parse_query("the mug next to my brother")
    assert q.supports == [] and any("a person" in n for n in q.notes)


def test_text_speak_articles_and_verbs_are_read() -> None:
    q = parse_query("cn u find da sofa")
    assert q.primary is not None and q.primary.name == "sofa" and q.primary.attributes.other == []
    assert parse_query("i lost my fone somwhere in da kitchen").hard_rooms == ["kitchen"]


@pytest.mark.parametrize(
    ("query", "target", "landmark"),
    [
        ("by the sofa is a lamp, find it", "lamp", ("sofa", "near")),
        ("on the desk there is a mug", "mug", ("desk", "on")),
        ("the table where the laptop is", "table", ("laptop", "near")),
    ],
)
def test_a_place_said_before_the_object_or_after_where(query: str, target: str, landmark: tuple[str, str]) -> None:
    q = parse_query(query)
    assert q.primary is not None and q.primary.name == target
    assert [(s.name, s.relation) for s in q.supports] == [landmark]


def test_a_where_clause_with_a_subject_describes_its_landmark() -> None:
    q = parse_query("the cushion on the sofa where the dog sleeps")
    assert [(s.name, s.relation) for s in q.supports] == [("sofa", "on")]


def test_an_object_said_after_its_place_gives_way_to_one_named_later() -> None:
    q = parse_query("in the middle of the room there is a table. find the chair by it")
    assert q.primary is not None and q.primary.name == "chair"
    assert "table" in [s.name for s in q.supports] and q.primary_relation is None


@pytest.mark.parametrize("query", ["the chair next to the biggest table", "the mug on the smallest shelf"])
def test_a_superlative_said_of_a_landmark_ranks_no_target(query: str) -> None:
    q = parse_query(query)
    assert q.ranking is None and any("said of a landmark" in n for n in q.notes)
    assert parse_query("on the desk, the biggest mug").ranking is not None


def test_a_sequence_word_ends_the_noun_phrase() -> None:
    q = parse_query("the door after the fridge")
    assert q.primary is not None and q.primary.name == "door"


def test_a_correction_by_a_ranking_keeps_the_object() -> None:
    q = parse_query("not the biggest plant, the second biggest")
    assert q.primary is not None and q.primary.name == "plant" and q.choices == []
    assert q.ranking is not None and (q.ranking.form, q.ranking.index) == ("ordinal", 2)


def test_the_targets_own_row_is_no_landmark() -> None:
    assert parse_query("the last chair in the row").supports == []


def test_leaning_on_an_object_is_by_it_and_against_a_wall_stays() -> None:
    assert _supports("the backpack on the floor leaning on the bed") == [("bed", "near", False)]
    assert parse_query("the mop leaning against the wall").against_wall


def test_a_use_no_category_serves_is_read_by_the_thing_it_names() -> None:
    q = parse_query("What can I arrange these tulips in in the dining room?")
    assert q.primary is not None and q.primary.name in ("plant", "vase")  # never "no object named"
