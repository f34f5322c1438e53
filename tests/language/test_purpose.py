"""Objects named by their use (finder.language.purpose): detection, serving categories, the plan.

The suite pins the lexical similarity (tests/conftest.py); MiniLM is exercised by
benchmarks/bench_purpose.py, and by the last test where sentence-transformers and the model load.
"""

from __future__ import annotations

import pytest

from finder.config import FinderConfig
from finder.language import purpose as P
from finder.language.textsim import minilm_available, minilm_model_path
from finder.language.wordnet import get_wordnet
from finder.plan.parse import parse_query, tokenize
from finder.plan.parse import sentence as PS
from finder.plan.rule_planner import RulePlanner
from finder.state import FinderRequest, LoopState

needs_wordnet = pytest.mark.skipif(get_wordnet() is None, reason="WordNet 3.0 data missing")


def _span(query: str) -> P.PurposeSpan | None:
    return P.find_purpose(tokenize(query))


@pytest.mark.parametrize(
    ("query", "clause"),
    [
        ("something to light the room with", "to light the room with"),
        ("where the dirty plates go", "where the dirty plates go"),
        ("find a place to hang my jacket in the hallway", "to hang my jacket"),
        ("I need something to wipe my hands on", "to wipe my hands on"),
        ("somewhere to sit near the window", "to sit"),
        ("is there anything for brewing tea", "for brewing tea"),
        ("somewhere I can sit", "i can sit"),
        ("go to the kitchen and find something to boil water in", "to boil water in"),
    ],
)
def test_purpose_phrases_are_found(query: str, clause: str) -> None:
    span = _span(query)
    assert span is not None and span.clause == clause


@pytest.mark.parametrize(
    "query",
    [
        "the mug on the table",
        "where is the plate",
        "where the mug is",
        "the lamp next to something",
        "something that is red",
        "something you left on the table",
    ],
)
def test_object_queries_are_not_purposes(query: str) -> None:
    assert _span(query) is None


@needs_wordnet
def test_descriptions_come_from_wordnet_glosses() -> None:
    descs = dict(P.descriptions())  # one per category suffices here: its last sense's gloss
    beds = [d for c, d in P.descriptions() if c == "bed"]
    assert any("a place to sleep" in d for d in beds)
    assert set(descs) == set(P.V.CATEGORIES)


@needs_wordnet
@pytest.mark.parametrize(
    ("query", "want"),
    [
        ("something to toast bread", "toaster"),
        ("something to dry myself with after a bath", "towel"),
        ("something to heat the room", "radiator"),
        ("go to the kitchen and find something to boil water in", "kettle"),
    ],
)
def test_a_purpose_reaches_a_serving_category(query: str, want: str) -> None:
    parsed = parse_query(query)
    assert parsed.primary is not None and parsed.primary.name == want
    res = parsed.primary.resolution
    assert res is not None and res.source.startswith("purpose, lexical similarity")
    assert f"{want} " in res.source  # the reading's score is in the trace


@needs_wordnet
def test_the_served_object_is_not_the_server() -> None:
    _, found = P.serving("where the dirty plates go")
    assert "plate" not in {c for _, c in found}
    _, found = P.serving("somewhere to take a shower", threshold=0.0)
    assert "shower" in {c for _, c in found}  # after a light verb the noun names the server


@needs_wordnet
def test_the_plan_carries_every_serving_category() -> None:
    query = "something to wash my clothes"
    plan = RulePlanner().plan(
        FinderRequest(query=query), LoopState(request=FinderRequest(query=query)), None, FinderConfig()
    )
    readings = [plan.primary.name, *plan.primary.any_of]  # searched together, any may answer
    assert "washing machine" in readings and len(readings) >= 2
    assert plan.primary.alternatives == []  # not tried in turn, as a word's other readings are
    assert "purpose" in plan.notes and "washing machine" in plan.notes


@pytest.mark.parametrize(
    "query",
    [
        "the blue mug on the desk",
        "find the towel in bathroom 1",
        "the chair closest to the window",
        "where is the plate",
    ],
)
def test_plain_queries_parse_as_without_the_hook(query: str, monkeypatch: pytest.MonkeyPatch) -> None:
    with_hook = repr(parse_query(query))
    monkeypatch.setattr(PS, "read_purpose", lambda tok: None)
    assert repr(parse_query(query)) == with_hook


@needs_wordnet
@pytest.mark.skipif(not minilm_available() or minilm_model_path() is None, reason="MiniLM not installed")
def test_minilm_reads_several_seats() -> None:
    backend, found = P.serving("somewhere to sit", "minilm")
    assert backend == "minilm" and found[0][1] == "chair" and len(found) >= 2


@pytest.mark.parametrize(
    ("query", "clause"),
    [
        ("What can I wipe my hands on in the bathroom?", "wipe my hands on"),
        ("where could we take a long soak", "take a long soak"),
        ("what should I pack my things into", "pack my things into"),
        ("the thing that keeps food cold in the kitchen", "that keeps food cold"),
        ("what keeps the milk cold in the kitchen", "keeps the milk cold"),
        ("What heats this room", "heats this room"),
        ("where can I see my reflection", "see my reflection"),
        ("where could I check the time", "check the time"),
        ("find some furniture to sit on", "to sit on"),
        ("I need a device to tell the time", "to tell the time"),
        ("the thing for boiling water", "for boiling water"),
        ("the stuff for cleaning windows", "for cleaning windows"),
    ],
)
def test_questions_about_a_use_are_purpose_phrases(query: str, clause: str) -> None:
    span = _span(query)
    assert span is not None and span.clause == clause


@pytest.mark.parametrize(
    "query",
    [
        "where can I find the mug",
        "where did I put my keys",
        "what do we have in the fridge",
        "something to the left of the sofa",
        "the thing that sits on the desk",
        "what is on the table",
        "what sits on the desk",
        "what lights are on in the kitchen",
        "what lamps do we have",
        "what does the mug look like",
        "where can I see the lamp",
        "where can I get a towel",
    ],
)
def test_questions_about_an_object_or_a_place_are_not(query: str) -> None:
    assert _span(query) is None


def test_a_name_that_echoes_a_word_of_the_phrase_is_no_evidence_of_use() -> None:
    said = P._content("a place to spend the night")
    assert P._name_echoes("nightstand", said) and not P._name_echoes("bed", said)
    assert P._name_echoes("tv stand", P._content("what switches the tv over"))
    assert not P._name_echoes("chair", P._content("somewhere to sit"))


@pytest.mark.skipif(not minilm_available() or minilm_model_path() is None, reason="MiniLM not installed")
def test_minilm_scores_an_echoing_name_by_its_glosses() -> None:
    _, found = P.serving("a place to spend the night", "minilm")
    assert found and found[0][1] == "bed"


def test_a_use_no_category_serves_is_cut_not_read_as_an_object(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(P, "serving", lambda text, backend="auto": ("lexical", []))
    monkeypatch.setattr(P, "WEAK_FLOORS", {})  # no weak reading either
    p = parse_query("somewhere to work at in the office")
    assert p.primary is None  # never "work" or "to work"
    assert any("a use no category serves" in n for n in p.notes)


def test_below_the_threshold_the_best_category_is_a_weak_reading(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(P, "serving", lambda text, backend="auto": ("lexical", []))
    monkeypatch.setattr(P, "category_scores", lambda text, backend="auto": ("lexical", [(0.3, "tv"), (0.2, "lamp")]))
    monkeypatch.setattr(P, "WEAK_FLOORS", {"lexical": 0.25})
    read = P.read_purpose(tokenize("something to watch the news on"))
    assert read is not None and read[1].category == "tv" and "weak" in read[1].source
    monkeypatch.setattr(P, "WEAK_FLOORS", {"lexical": 0.35})
    assert P.read_purpose(tokenize("something to watch the news on")) is None


@pytest.mark.parametrize(
    ("query", "clause"),
    [
        ("How can I check what time it is in bedroom 1?", "check what time it is"),  # the means of a clause
        ("how do I keep the milk cold", "keep the milk cold"),
        ("the thing you put coffee in", "you put coffee in"),  # a use said of anyone
    ],
)
def test_how_questions_and_generic_clauses_are_purpose_phrases(query: str, clause: str) -> None:
    span = _span(query)
    assert span is not None and span.clause == clause


@pytest.mark.parametrize(
    "query",
    ["how can I find the remote", "the thing you bought", "something you left on the table", "where'd the lamp go"],
)
def test_finding_past_and_leaving_clauses_are_not_purposes(query: str) -> None:
    assert _span(query) is None


def test_the_clause_verb_names_no_served_object() -> None:
    # "brush" is a word of a category (toothbrush, hairbrush) but here the clause's verb
    assert "toothbrush" not in P.named_categories("something to brush my teeth with")
    assert "plate" in P.named_categories("where the dirty plates go")  # the subject is served
    read = P.read_purpose(tokenize("something to brush my teeth with"))
    assert read is not None and read[1].category == "toothbrush"


def test_a_where_clause_is_read_before_the_question_tail_is_dropped() -> None:
    # "go" ends the purpose clause; dropping it as a question's tail made the query "the dirty plates"
    p = parse_query("where the dirty plates go")
    assert p.primary is not None and p.primary.name != "plate"
    assert p.primary.resolution is not None and p.primary.resolution.source.startswith("purpose")
    assert parse_query("where'd the lamp go").primary.name == "lamp"  # a past question asks for the lamp


def test_a_use_no_category_serves_but_naming_an_object_is_read_by_that_object(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(P, "serving", lambda text, backend="auto": ("lexical", []))
    monkeypatch.setattr(P, "WEAK_FLOORS", {})  # no weak reading either
    p = parse_query("where the dirty plates go")
    assert p.primary is not None and p.primary.name == "plate"  # what a plain lookup finds, noted
    assert any("read by the object it names" in n for n in p.notes)


def test_a_demonstrative_light_noun_opens_a_use_and_a_place_names_no_object() -> None:
    # "that thing you use to boil water" is a use; "that thing on the desk" names no object (the
    # desk is where it is), as "the thing on the desk" does not
    span = P.find_purpose(tokenize("that thing you use to boil water"))
    assert span is not None and span.start == 0
    assert P.find_purpose(tokenize("the thing I use to boil water")) is not None
    for query in ("that thing on the desk", "the thing on the desk"):
        assert parse_query(query).primary is None


@needs_wordnet
@pytest.mark.parametrize(
    ("query", "text", "modifiers"),
    [
        ("where's a good spot to read", "a spot to read", ("good",)),
        ("I need a comfy place to sit in the living room", "a place to sit", ("comfy",)),
        ("find a big thing to put the laundry in", "a thing to put the laundry in", ("big",)),
        ("some quiet place to work", "some place to work", ("quiet",)),
    ],
)
def test_adjectives_between_the_determiner_and_the_light_noun_are_its_modifiers(
    query: str, text: str, modifiers: tuple[str, ...]
) -> None:
    span = _span(query)
    assert span is not None and span.text == text and span.modifiers == modifiers


@needs_wordnet
@pytest.mark.parametrize("query", ["the good mug", "a big mug to the left of the sofa", "is there a good spot"])
def test_an_adjective_before_an_object_or_a_clause_less_noun_opens_no_purpose(query: str) -> None:
    assert _span(query) is None


@pytest.mark.parametrize(
    "query", ["the thing that's red", "the thing that is big on the table", "the thing which is broken"]
)
def test_a_light_noun_described_not_used_is_no_purpose(query: str) -> None:
    assert P.find_purpose(tokenize(query)) is None  # a description, not a use: no object named
    assert parse_query(query).primary is None or not parse_query(query).primary.name
