"""The query reader's pre-pass (``finder.language.normalize``, ``finder.language.spelling``):
spelling corrected against the known words, known words and numbers never changed, chat dropped,
text-speak expanded, question forms read as their object, and the corrections in the plan's notes."""

from __future__ import annotations

import pytest

from finder.config import FinderConfig
from finder.language import spelling, wordnet
from finder.language.normalize import normalize
from finder.plan.parse import CONTENT_WORDS, READER_WORDS, parse_query
from finder.plan.rule_planner import RulePlanner
from finder.state import FinderRequest, LoopState

needs_wordnet = pytest.mark.skipif(wordnet.data_dir() is None, reason="WordNet data files not installed")


def _target(query: str) -> tuple[str | None, list[tuple[str, str | None]]]:
    p = parse_query(query)
    return (p.primary.name if p.primary else None), sorted((s.name, s.relation) for s in p.supports)


def test_misspelt_words_are_corrected_and_reported():
    n = normalize("the lapm on the dezk")
    assert n.text == "the lamp on the desk"
    assert n.corrections == [("lapm", "lamp"), ("dezk", "desk")]
    assert normalize("the chiar next to the tabel").text == "the chair next to the table"  # transpositions
    assert normalize("the lapms").text == "the lamps"  # a plural through its stem
    assert normalize("the coffe mug").text == "the coffee mug"
    assert _target("the lapm on the desk") == _target("the lamp on the desk")


def test_known_words_numbers_and_names_are_never_changed():
    for clean in [
        "the lamp on the desk",
        "the cup next to the mug",
        "the second chair from the door in bedroom 2",
        "the 3rd book from the left on the 12th floor",
        "Sarah's mug on the table",
        "the tallest plant in the lounge",
        "the boxes stacked in the hallway",
    ]:
        assert normalize(clean, READER_WORDS).text == clean, clean
    assert spelling.correct("lamp") is None and spelling.correct("b4x") is None
    assert spelling.correct("a" * 40) is None  # longer than any word worth a look-up


@needs_wordnet
def test_wordnet_words_are_known_and_short_words_need_one_candidate():
    for word in ["settee", "armoire", "sitting", "placed", "taller", "quickly", "went"]:
        assert spelling.is_known(word), word
    assert spelling.correct("settee") is None
    assert spelling.correct("thw") is None  # the, thaw, tho...: ambiguous, left alone
    assert spelling.correct("teh") == "the"  # tea, ten, toe are as near, but only "the" swaps two letters
    assert spelling.correct("adn") == "and"


def test_without_rapidfuzz_the_pure_python_distance_gives_the_same(monkeypatch):
    with_rf = [spelling.correct(w) for w in ["lapm", "chiar", "tabel", "bookshlef"]]
    monkeypatch.setattr(spelling, "_rapidfuzz", False)
    spelling._correct.cache_clear()
    try:
        assert [spelling.correct(w) for w in ["lapm", "chiar", "tabel", "bookshlef"]] == with_rf
        assert with_rf[0] == "lamp"
        assert spelling.osa_distance("lapm", "lamp") == 1 and spelling.osa_distance("kitten", "sitting") == 3
    finally:
        spelling._correct.cache_clear()


def test_openers_fillers_and_signoffs_are_dropped():
    clean = _target("the lamp on the desk")
    for noisy in [
        "ok so the lamp on the desk",
        "right, the lamp on the desk",
        "erm, the lamp on the desk",
        "one sec, the lamp on the desk",
        "hey there, the lamp on the desk",
        "quick question: the lamp on the desk",
        "the lamp on the desk cheers",
        "the lamp on the, um, desk, thanks a lot!",
        "the lamp on the desk, if you don't mind",
    ]:
        assert _target(noisy) == clean, noisy
    n = normalize("ok so the lamp, cheers")
    assert n.text == "the lamp" and n.dropped == ["ok", "so", "cheers"]
    assert normalize("cheers").text == "cheers"  # nothing but chat: kept as it is
    assert _target("right of the sofa, the lamp")[1] != []  # "right" without a comma is content


@needs_wordnet
def test_a_chat_only_last_piece_is_dropped_a_describing_one_kept():
    assert normalize("the mug on the desk, appreciate it").text == "the mug on the desk"
    assert normalize("the vase by the pillow, nice one").dropped == ["nice", "one"]
    for kept in [
        "the mug, the big one",
        "the chair, the one I sit on",
        "the mug, not that one",
        "the mug, the closest one",
    ]:
        assert normalize(kept, READER_WORDS, CONTENT_WORDS).text == kept, kept


@needs_wordnet
@pytest.mark.parametrize(
    "query, landmarks",
    [
        ("the keys on the shelf close to the door, I guess", {"shelf", "door"}),  # "guess" is a noun too
        ("the mug on the table, I suppose", {"table"}),
        ("the lamp by the sofa, we think", {"sofa"}),
        # the hedge closes a sentence in the middle of a description
        ("a vase. It's right beside the remote, I think. It's a ceramic one.", {"remote"}),
        ("Where's my phone? It's on the nightstand by the bed, I reckon. It's black.", {"nightstand", "bed"}),
    ],
)
def test_a_hedge_at_the_end_of_any_sentence_is_chat_not_a_landmark(query, landmarks):
    assert {s.name for s in parse_query(query).supports} == landmarks
    assert normalize("the book on the desk, I left it there", READER_WORDS, CONTENT_WORDS).dropped == []


def test_text_speak_and_contractions():
    assert normalize("where's ur lamp").text == "where's your lamp"
    assert normalize("the sofa isnt next to the tv").text == "the sofa is not next to the tv"
    assert _target("can u find the lamp pls") == _target("the lamp")
    assert _target("i wanna find the lamp") == _target("the lamp")
    assert _target("the lamp's on the desk") == _target("the lamp on the desk")
    p = parse_query("the sofa isnt next to the tv")
    assert p.supports and p.supports[0].negated


def test_question_forms_reach_the_plain_reading():
    clean = _target("the red lamp on the desk")
    for q in [
        "where'd the red lamp on the desk go?",
        "where did the red lamp on the desk go",
        "where has the red lamp on the desk got to?",
        "do we have a red lamp on the desk?",
        "which one is the red lamp on the desk",
        "is there a red lamp on the desk?",
        "have you seen my red lamp on the desk?",
    ]:
        assert _target(q) == clean, q


def test_plan_notes_show_the_corrections():
    req = FinderRequest(query="ok so the lapm on the desk, cheers")
    plan = RulePlanner().plan(req, LoopState(request=req), None, FinderConfig())
    assert plan.primary.name == "lamp"
    assert "lapm -> lamp" in plan.notes and "'cheers'" in plan.notes  # SearchPlan.notes: one string


@needs_wordnet
def test_a_word_before_an_object_is_corrected_only_to_a_word_that_can_describe_it():
    # "ikea" is a name: "idea" (an abstraction) says nothing of the shelf, so the word is kept
    assert normalize("the ikea shelf next to the bed").corrections == []
    # colours, materials and things are still corrected there
    assert normalize("the blakc lamp").corrections == [("blakc", "black")]
    assert normalize("the woden chair").corrections == [("woden", "wooden")]
    assert normalize("the cloothes cupboard").corrections == [("cloothes", "clothes")]
    assert parse_query("the lowsst toy").corrections == [("lowsst", "lowest")]  # the grammar's words too


@pytest.mark.parametrize(
    ("query", "landmark", "relation"),
    [
        ("the lamp behing the sofa", "sofa", "behind"),  # "being" is as near: a place is said here
        ("the chair infront of the desk", "desk", "in_front_of"),  # a relation phrase written as one word
        ("the mug nextto the kettle", "kettle", "next_to"),
        ("the mug on top off the fridge", "fridge", "on"),  # "off" for the "of" of a relation phrase
        ("the chair in front off the tv", "tv", "in_front_of"),
    ],
)
@needs_wordnet
def test_a_misspelt_relation_word_is_the_relation(query: str, landmark: str, relation: str) -> None:
    q = parse_query(query)
    assert q.primary is not None and q.primary.name not in {landmark, ""}
    assert [(s.name, s.relation) for s in q.supports] == [(landmark, relation)]


@needs_wordnet
def test_chatter_before_a_comma_is_dropped_and_off_stays_off() -> None:
    q = parse_query("need my charger asap, prob next to the bed")
    assert q.primary is not None and q.primary.name == "charger"
    assert "asap" in q.dropped
    q = parse_query("the mug that fell off the table")  # "off" after a verb: no relation phrase
    assert ("off", "of") not in q.corrections
