"""Real-word typos, typos inside names, words written apart and WordNet synonyms (issue 26, item 9).

The examples are written here, apart from the perturbation generator's word lists.
"""

from __future__ import annotations

import pytest

from finder.language import lexicon as L
from finder.language import spelling as S
from finder.language.normalize import normalize
from finder.language.wordnet import get_wordnet
from finder.plan.parse import parse_query

pytestmark = pytest.mark.skipif(get_wordnet() is None, reason="WordNet data missing")


def _target(query: str) -> tuple[str, tuple[str, ...], str]:
    p = parse_query(query)
    assert p.primary is not None
    res = p.primary.resolution
    return p.primary.name, ((res.category, *res.others) if res is not None else ()), res.source if res else ""


@pytest.mark.parametrize(
    ("query", "meant"),
    [
        ("the vast on the shelf", "vase"),  # an adjective in noun position
        ("a lamb on the desk", "lamp"),  # an animal nobody keeps on a desk: read as itself first
    ],
)
def test_real_word_typo_reads_the_nearest_object(query: str, meant: str) -> None:
    name, readings, source = _target(query)
    assert meant == name or meant in readings
    assert source.startswith(L.TYPO_SOURCE)


def test_real_word_typo_is_shown_in_the_plan() -> None:
    p = parse_query("the vast on the shelf")
    notes = [r.describe() for r in p.resolutions]
    assert any(n.startswith("vast -> vase (") for n in notes)


def test_equally_near_object_words_are_all_kept_as_readings() -> None:
    name, readings, _ = _target("the bool on the table")  # book or bowl (one edit each)
    assert {"book", "bowl"} <= {name, *readings}
    near = [c for _, c in S.nearest_objects("bool")]
    assert near == sorted(near, key=lambda c: -S._commonness(c)) or len(near) > 1


def test_an_unknown_word_two_object_words_are_as_near_to_is_left_to_the_parser() -> None:
    assert S.correct("bool") is None  # book, boot or bowl: the parser keeps the object words
    assert S.correct("boal") == "bowl"  # one object word that near: the pre-pass corrects it


@pytest.mark.parametrize(
    "query",
    [
        "the blue mug on the desk next to the laptop in the office",
        "the chair nearest the window",
        "a towel in the bathroom",
        "the plant in the living room",
        "find the bed in bedroom 2",
        "the lamp on the nightstand",
    ],
)
def test_known_object_words_are_never_corrected(query: str) -> None:
    p = parse_query(query)
    assert p.corrections == []
    assert not any(r.source.startswith(L.TYPO_SOURCE) for r in p.resolutions)


@pytest.mark.parametrize("word", ["time", "shirt", "thing", "it", "she", "stuff"])
def test_common_nouns_and_the_readers_words_are_no_typos(word: str) -> None:
    p = parse_query(f"the {word} on the table")
    assert not any(r.source.startswith(L.TYPO_SOURCE) for r in p.resolutions)


def test_room_name_typo_that_is_a_word() -> None:
    read = normalize("the mug in the kitchin or the livin room")
    assert "living room" in read.text
    p = parse_query("the towel in the bathrooms")  # a plural room word is no typo
    assert p.corrections == []
    p = parse_query("In the dinning room, the vase on the table")
    assert ("dinning", "dining") in p.corrections and p.hard_rooms == ["dining room"]


def test_a_word_of_a_two_word_name_is_completed() -> None:
    p = parse_query("the coffe table by the sofa")
    assert p.primary is not None and p.primary.name == "coffee table"
    assert S.complete_name(["red", "lamp"], 0) is None  # a colour is the reader's own word
    assert S.complete_name(["garbage", "cam"], 1) == "can"


def test_words_written_apart_are_joined() -> None:
    p = parse_query("the book case by the sink")
    assert ("book case", "bookcase") in p.corrections
    assert p.primary is not None and p.primary.name == "bookshelf"


@pytest.mark.parametrize(
    ("phrase", "meant"),
    [
        ("plant life", "plant"),  # noun.Tops, no household lexicographer file
        ("flora", "plant"),  # a group first (vegetation), the plant's own synset second
    ],
)
def test_wordnet_synonym_in_another_lexicographer_file(phrase: str, meant: str) -> None:
    res = L.resolve_noun(phrase)
    assert res is not None and res.category == meant


def test_compound_ending_in_a_colour_word_is_the_head() -> None:
    p = parse_query("the wax light on the table")  # "light" is no colour here: candle
    assert p.primary is not None and p.primary.name == "candle"
    p = parse_query("the light blue mug")
    assert p.primary is not None and p.primary.name == "mug" and p.primary.attributes.color == "light blue"


@pytest.mark.parametrize(
    ("query", "meant"),
    [
        ("find the pink toem beside the lamp", "book"),  # "them" is one edit away, but no noun
        ("the green credenca in the hall", "cabinet"),  # credenza (a thing) before credenda (a belief)
    ],
)
def test_a_typo_after_an_article_or_adjective_is_read_as_a_noun(query: str, meant: str) -> None:
    name, readings, _ = _target(query)
    assert meant in (name, *readings)


def test_outside_a_noun_slot_a_closed_class_word_may_still_be_the_correction() -> None:
    assert S.correct("wiht") == "with"
    assert S.correct("wiht", noun_slot=True) != "with"


def test_a_personal_pronoun_after_an_article_is_a_typo_of_an_object_word() -> None:
    assert normalize("the she in the hallway").text == "the shoe in the hallway"
    assert normalize("the mug she left on the desk").text == "the mug she left on the desk"  # a subject


def test_closed_class_words_never_make_an_object() -> None:
    p = parse_query("give it to me")  # WordNet spells "to me" as "tome", a book
    assert p.primary is None or p.primary.name != "book"
    assert S.joined_name("to", "me") is None


def test_a_word_that_can_be_a_thing_is_looked_for_as_itself_first() -> None:
    # "roll" is first a list, but also a bread roll: the word first, the object word later;
    # a compound WordNet knows whole ("toilet roll") is no typo at all
    p = parse_query("the roll on the table")
    assert p.primary.name == "roll" and p.primary.resolution.tentative
    assert parse_query("the toilet roll").primary.name == "toilet roll"
    bali = parse_query("the bali under the table")  # an island only: read as the ball
    assert bali.primary.name == "ball"


@pytest.mark.parametrize(
    ("query", "name"),
    [("the trashcan under the sink", "trash can"), ("the coffeetable", "coffee table"), ("two tvstands", "tv stand")],
)
def test_a_name_written_as_one_word_is_that_name(query: str, name: str) -> None:
    q = parse_query(query)
    assert q.primary is not None and q.primary.name == name and q.primary.resolution is None
    assert S.split_name("bookshelf") is None and S.split_name("ashcan") is None  # one word, a name as said


def test_a_name_is_not_corrected_into_a_word_nobody_writes() -> None:
    q = parse_query("the dyson in the hallway closet")  # WordNet's "hyson" is a tea no corpus uses
    assert q.primary is not None and q.primary.name == "dyson" and not q.corrections
    assert parse_query("the sidebord in the dining room").primary.name == "sideboard"  # a made thing: read
