"""Choices said with "than" or a dash, an object set aside, a row's end, and details of a long
description that are no landmarks (issue 26; wordings from an independent probe writer)."""

from __future__ import annotations

import pytest

from finder.language.wordnet import get_wordnet
from finder.plan import grammar as G
from finder.plan.grammar import than_choice
from finder.plan.parse import parse_query, tokenize

needs_wordnet = pytest.mark.skipif(get_wordnet() is None, reason="WordNet 3.0 data missing")


def _choice(query: str) -> tuple[str, list[str], str | None]:
    q = parse_query(query)
    assert q.primary is not None
    ref = q.ranking.reference.name if q.ranking is not None and q.ranking.reference is not None else None
    return q.primary.name, [c.name for c in q.choices], ref


@pytest.mark.parametrize(
    ("query", "expected"),
    [
        ("is the microwave higher than the oven?", ("microwave", ["oven"], None)),  # before: "the oven" not read
        ("is the laptop closer to the monitor than the keyboard is?", ("laptop", ["keyboard"], "monitor")),
        ("which is closer to the bathtub \u2014 the toilet or the sink?", ("toilet", ["sink"], "bathtub")),
        ("which is closer to the bathtub - the toilet or the sink?", ("toilet", ["sink"], "bathtub")),
    ],
)
def test_choices_said_with_than_or_a_dash(query: str, expected: tuple[str, list[str], str | None]) -> None:
    assert _choice(query) == expected


def test_than_describing_one_object_is_no_choice() -> None:
    tok = tokenize("the mug that is bigger than the cup")
    assert than_choice(tok) == tok  # not a question: the cup is compared with, not offered
    assert tokenize("kitchen - kettle") == ["kitchen", "kettle"]  # a dash joining words is no clause


def test_an_object_set_aside_is_not_offered() -> None:
    q = parse_query("the lamp closest to the door but not the floor lamp")
    assert q.primary is not None and q.primary.name == "lamp" and q.choices == []  # before: "or floor lamp"
    assert any("set aside" in n for n in q.notes)


@pytest.mark.parametrize(
    ("query", "target"),
    [
        ("sry, the vase on the shelf pls", "vase"),
        ("hello robot!! pls bring the toothbrush from the sink", "toothbrush"),
    ],
)
def test_an_apology_or_a_greeted_name_opens_no_object(query: str, target: str) -> None:
    q = parse_query(query)
    assert q.primary is not None and q.primary.name == target


def test_a_colour_said_with_in_is_the_targets_colour() -> None:
    q = parse_query("Find the ottoman. It's a round velvet one in dark green.")
    assert q.primary is not None and q.primary.attributes.color == "dark green" and not q.supports


def test_a_colour_word_before_it_is_a_verb() -> None:
    q = parse_query("There's a candle on the table. Don't light it.")
    assert q.primary is not None and q.primary.attributes.not_color is None  # before: "not light"


def test_the_end_of_a_row() -> None:
    q = parse_query("the last chair in the row")
    assert q.ranking is not None and (q.ranking.quantity, q.ranking.order) == ("centrality", "max")
    alone = parse_query("the last chair")  # no row said: no group ranking
    assert alone.ranking is None or alone.ranking.quantity != "centrality"


@needs_wordnet
def test_a_part_of_the_target_is_a_detail_not_a_landmark() -> None:
    q = parse_query("Find the mug. It's blue ceramic with a chip on the handle.")
    assert q.primary is not None and q.primary.name == "mug" and not q.supports  # before: a landmark 'handle'
    assert "on handle" in q.primary.attributes.other
    kept = parse_query("the pillow on the bed")  # a part that is a category of its own stays a landmark
    assert [s.name for s in kept.supports] == ["bed"]
    door = parse_query("the bag hanging from the door handle")
    assert door.supports  # the door's handle, not the bag's


@pytest.mark.parametrize(
    ("query", "target", "details"),
    [
        ("Our dresser is a vintage mahogany piece with brass handles.", "dresser", {"vintage", "mahogany"}),
        ("The towel I want is a fluffy white cotton bath towel in the bathroom.", "towel", {"fluffy"}),
        ("my dresser is an old wooden piece of furniture", "dresser", {"old"}),
    ],
)
def test_a_general_noun_after_a_copula_describes_the_subject(query: str, target: str, details: set[str]) -> None:
    q = parse_query(query)  # before: the target 'mahogany piece', the towel's words one unread blob
    assert q.primary is not None and q.primary.name == target
    assert details <= set(q.primary.attributes.other)


def test_another_category_after_a_copula_is_no_apposition() -> None:
    tok = tokenize("the cabinet is a dresser")
    assert G.copula_apposition(tok) == tok


def test_a_colour_said_with_its_participle() -> None:
    q = parse_query("the cabinet. It's painted white with glass doors.")
    assert q.primary is not None and q.primary.attributes.color == "white"  # before: white lost
    assert G.coloured(tokenize("the painted vase")) == ["the", "painted", "vase"]


def test_except_sets_an_object_aside_never_a_place() -> None:
    q = parse_query("any chair except the armchair")  # before: near the armchair, the opposite
    assert q.primary is not None and q.primary.name == "chair" and not q.supports


def test_a_category_after_or_and_a_determiner_is_an_object_not_a_material() -> None:
    assert _choice("is the mug or the glass nearer to the sink?") == ("mug", ["glass"], "sink")
    blue = parse_query("the blue or green mug")  # a colour offered stays an attribute choice
    assert blue.primary is not None and blue.primary.name == "mug" and not blue.choices


def test_a_verb_of_position_after_which_is_no_target() -> None:
    assert _choice("Which stands further from the window, the piano or the bookshelf?") == (
        "piano",
        ["bookshelf"],
        "window",
    )


@pytest.mark.parametrize(
    ("query", "color", "size"),
    [("The vase I want is small and white.", "white", "small"), ("the plate i need is a big blue one", "blue", "big")],
)
def test_the_speakers_clause_before_a_copula(query: str, color: str, size: str) -> None:
    q = parse_query(query)  # before: "i want is small" kept as one unverifiable detail
    assert q.primary is not None and (q.primary.attributes.color, q.primary.attributes.size) == (color, size)
    book = parse_query("the book I was reading last night")  # the clause's own copula: left as said
    assert book.primary is not None and book.primary.name == "book"


@needs_wordnet
def test_parts_said_with_a_material_or_by_a_rarer_sense_are_details() -> None:
    doors = parse_query("Find the bookshelf. It has glass doors and five shelves.")
    assert doors.primary is not None and not doors.supports  # before: near a door
    arms = parse_query("the armchair, worn on the arms")  # "arm" of a chair: WordNet's fourth sense
    assert arms.primary is not None and not arms.supports
    vase = parse_query("the table with the glass vase on it")  # an object said with its article
    assert [s.name for s in vase.supports] == ["vase"]


@needs_wordnet
def test_what_is_painted_or_embroidered_on_it_is_a_pattern() -> None:
    q = parse_query("The vase I want is small and white with blue flowers painted on it.")
    assert q.primary is not None and q.primary.attributes.color == "white" and not q.supports  # before: holds a plant
    held = parse_query("the counter with two cups sitting on it")  # a participle of placing: held objects
    assert [(s.name, s.relation) for s in held.supports] == [("cup", "holds")]


def test_a_category_denied_right_after_the_one_meant() -> None:
    q = parse_query("the kettle not the teapot")  # before: the teapot, 'kettle' its detail
    assert q.primary is not None and q.primary.name == "kettle" and not q.supports and not q.choices


def test_a_terse_querys_last_attributes_are_the_objects() -> None:
    q = parse_query("mug desk blue")  # before: blue lost with the desk
    assert q.primary is not None and q.primary.name == "mug" and q.primary.attributes.color == "blue"
    assert [s.name for s in q.supports] == ["desk"]


def test_either_side_is_beside_and_a_pronouns_verb_of_place_is_no_object() -> None:
    pair = parse_query("one of the two lamps on either side of the bed")  # before: on the bed
    assert [(s.name, s.relation) for s in pair.supports] == [("bed", "beside")]
    lean = parse_query("the mirror. It leans against the wall next to the coat rack.")  # before: about a "lean"
    assert lean.primary is not None and lean.primary.name == "mirror" and lean.against_wall
    assert [s.name for s in lean.supports] == ["coat rack"]


def test_a_place_between_the_measure_and_the_choice_places_both() -> None:
    # before: the clock, with the painting read as the place it is on
    parsed = parse_query("Which hangs higher on the wall, the clock or the painting?")
    assert parsed.primary is not None and parsed.primary.name == "clock"
    assert [c.name for c in parsed.choices] == ["painting"]
    assert parsed.ranking is not None and not any(s.name == "painting" for s in parsed.supports)
