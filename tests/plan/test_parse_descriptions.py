"""A description that names no object read whole (finder.plan.parse.descriptions), a light verb's
act read as a need ("take a nap"), adjectives said after an object ("my soup real quick") and a
verb of use that is also an adjective ("to warm up") (issue 26: never invent a target). The
suite pins the lexical similarity; the MiniLM readings run where MiniLM is installed."""

from __future__ import annotations

import pytest

from finder.language.textsim import minilm_available, minilm_model_path
from finder.language.wordnet import get_wordnet
from finder.plan.parse import parse_query, tokenize
from finder.plan.parse.needs import use_verb

pytestmark = pytest.mark.skipif(get_wordnet() is None, reason="WordNet 3.0 data missing")
needs_minilm = pytest.mark.skipif(not minilm_available() or minilm_model_path() is None, reason="MiniLM not installed")


def test_adjectives_said_after_an_object_are_no_head() -> None:
    # before: the target "real quick", the soup a detail; the lexical measure finds nothing serving
    # the need, so the soup (what the use is done to) stays the target, as said
    p = parse_query("need to warm up my soup real quick").primary
    assert p is not None and p.name == "soup"
    assert {"real", "quick"} <= set(p.attributes.other)
    book = parse_query("the book flat on the table").primary  # one adjective, as before
    assert book is not None and book.name == "book" and "flat" in book.attributes.other


@pytest.mark.parametrize(
    ("query", "verb"),
    [
        ("need to warm up my soup", "warm"),  # an adjective's word, said as a verb after "to"
        ("i wanna take a nap", "take"),  # a light verb and an act
        ("I need to get some rest", "get"),
    ],
)
def test_verbs_of_use_are_found(query: str, verb: str) -> None:
    tok = tokenize(query)
    at = use_verb(tok)
    assert at is not None and tok[at] == verb


@pytest.mark.parametrize("query", ["take the remote", "get me the mug", "the warm blanket"])
def test_a_light_verb_with_a_thing_or_an_adjective_before_a_noun_is_no_use(query: str) -> None:
    assert use_verb(tokenize(query)) is None


def test_a_light_verb_and_an_act_is_read_as_a_need() -> None:
    parsed = parse_query("I need to get some rest")  # before: no object named
    assert parsed.primary is not None
    res = parsed.primary.resolution
    assert res is not None and res.source.startswith("purpose (a need said whole)")


@pytest.mark.parametrize(
    "query",
    [
        "round and white, hangs on the wall, tells you when to leave for school",  # nothing serves (lexical)
        "round round round, white white",  # one describing word, said thrice: no description
    ],
)
def test_an_adjective_in_the_head_s_place_is_never_the_target(query: str) -> None:
    parsed = parse_query(query)
    assert parsed.primary is None  # no object named, never "round"
    assert any("'round' (an adjective" in n for n in parsed.notes)


@pytest.mark.parametrize(
    "query", ["the big red one", "the thing on the left of the tv", "in the kitchen, have you seen the mug"]
)
def test_a_place_colour_or_size_alone_is_no_description(query: str, monkeypatch: pytest.MonkeyPatch) -> None:
    from finder.language import purpose as P

    monkeypatch.setattr(P, "read_description", lambda text: pytest.fail(f"read as a description: {text!r}"))
    parse_query(query)


@needs_minilm
@pytest.mark.parametrize(
    ("query", "category"),
    [
        ("round and white, hangs on the wall, tells you when to leave for school", "clock"),
        ("Big soft grey thing with three seats and a bunch of cushions.", "sofa"),
        (
            "Little black plastic thing covered in buttons, runs on AA batteries. You point it at the telly to change channels.",
            "remote",
        ),
    ],
)
def test_minilm_reads_a_description_whole(query: str, category: str, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("FINDER_TEXT_SIMILARITY", "minilm")
    parsed = parse_query(query)
    p = parsed.primary
    assert p is not None and p.resolution is not None
    assert category in (p.name, *p.resolution.others)
    assert p.resolution.source.startswith("purpose (a description said whole)")
    assert all(s.name != "tv" or s.relation != "inside" for s in parsed.supports)


@pytest.mark.parametrize(
    ("query", "verb"),
    [("I need to check what time it is", "check"), ("i want to see my reflection", "see")],
)
def test_a_verb_of_finding_said_of_no_object_is_a_use(query: str, verb: str) -> None:
    tok = tokenize(query)
    at = use_verb(tok)
    assert at is not None and tok[at] == verb


@pytest.mark.parametrize("query", ["I need to find my keys", "i want to see the tv", "to check the mug"])
def test_a_verb_of_finding_said_of_an_object_is_no_use(query: str) -> None:
    assert use_verb(tokenize(query)) is None


def test_a_need_is_read_without_its_clause_of_time() -> None:
    p = parse_query("I have to print my boarding pass before we leave").primary
    assert p is not None and p.resolution is not None
    assert p.resolution.word == "something to print my boarding pass"


def test_where_one_leaves_a_thing_is_a_use_where_one_left_it_an_object() -> None:
    from finder.language import purpose as P

    assert P.find_purpose(tokenize("where do I leave my sneakers when I come inside")) is not None
    assert P.find_purpose(tokenize("where did I leave my keys")) is None


@pytest.mark.parametrize(
    ("query", "target"),
    [
        ("there's a toilet... no, the sink, the sink in the bathroom", "sink"),  # before: the toilet
        ("the mug. sorry, the cup", "cup"),
        ("Um, excuse me, please, the trash... trash can, where is", "trash can"),  # a restart; before: "trash"
    ],
)
def test_a_correction_or_a_restart_in_a_later_sentence_replaces_the_object(query: str, target: str) -> None:
    p = parse_query(query).primary
    assert p is not None and p.name == target


def test_a_later_sentence_that_goes_on_describing_is_no_correction() -> None:
    parsed = parse_query("In bedroom 1, there are two toys; I mean the lower one")
    assert parsed.primary is not None and parsed.primary.name == "toy"
    assert parsed.hard_rooms  # the room stays a scope
    assert not any(n.startswith("corrected by the speaker") for n in parsed.notes)


@pytest.mark.parametrize(
    ("query", "target"),
    [
        ("So I was thinking, right, and I need the notebook, the one from yesterday... anyway where is it", "notebook"),
        ("among all the boxes, the one stashed on top of the wardrobe", "box"),  # the wardrobe stays a landmark
    ],
)
def test_the_one_object_a_request_names_is_its_target_when_no_sentence_gave_one(query: str, target: str) -> None:
    parsed = parse_query(query)  # before: no object named
    assert parsed.primary is not None and parsed.primary.name == target
    assert all(s.name != target for s in parsed.supports)
    assert any("the one object the request names" in n for n in parsed.notes)


def test_a_hyponym_never_climbs_to_a_category_s_alternative_phrase() -> None:
    # a hair dryer is a dryer, and "dryer" only an alternative phrase of the washing machine
    p = parse_query("where's the hairdryer").primary
    assert p is not None and p.name == "hairdryer" and not p.known
    dryer = parse_query("where is the dryer").primary  # the alternative itself is still read
    assert dryer is not None and dryer.name == "washing machine"


@pytest.mark.parametrize(
    ("query", "category"),
    [("I need to heat up my leftovers", "microwave"), ("I need to roast a chicken", "oven")],
)
def test_food_said_after_a_verb_of_use_is_what_the_use_is_done_to(query: str, category: str) -> None:
    p = parse_query(query).primary
    assert p is not None and p.resolution is not None
    assert category in (p.name, *p.resolution.others)
    assert p.resolution.source.startswith("purpose (a need said whole)")


@pytest.mark.parametrize(("query", "name"), [("where are my sunglasses", "sunglasses"), ("the scissors", "scissors")])
def test_a_plural_wordnet_names_as_such_is_not_made_singular(query: str, name: str) -> None:
    p = parse_query(query).primary
    assert p is not None and p.name == name  # before: "sunglasse", "scissor"


@pytest.mark.parametrize(
    ("query", "target", "landmark"),
    [
        ("on the counter, which is bigger, the bowl or the plate", "bowl", "counter"),  # before: the counter
        ("next to the sofa, where is the lamp", "lamp", "sofa"),
        ("on the desk, find the mug", "mug", "desk"),  # before: "find" a detail of the mug
    ],
)
def test_a_place_said_first_is_the_request_s_place(query: str, target: str, landmark: str) -> None:
    parsed = parse_query(query)
    assert parsed.primary is not None and parsed.primary.name == target
    assert [s.name for s in parsed.supports] == [landmark]
    assert not parsed.primary.attributes.other


def test_a_room_or_a_choice_said_first_stays_where_it_is() -> None:
    room = parse_query("in the dining room, find the bowl")
    assert room.hard_rooms and room.primary is not None and room.primary.name == "bowl"
    choice = parse_query("between the armchair and the sofa, which one's nearer the fireplace")
    assert choice.primary is not None and {choice.primary.name, *(c.name for c in choice.choices)} == {
        "armchair",
        "sofa",
    }


def test_a_relative_clause_after_three_modifiers_is_cut() -> None:
    # before: "washes dishes" read as the head (a bowl), the appliance a detail
    p = parse_query("The big steel appliance that washes the dishes").primary
    assert p is not None and p.name != "bowl"


@pytest.mark.parametrize("query", ["hey robot um where'd i leave my fone lol", "hey robot where is the phone"])
def test_whom_a_greeting_greets_before_a_request_is_no_object(query: str) -> None:
    p = parse_query(query).primary
    assert p is not None and p.name == "phone"  # before: "robot"


def test_a_clause_read_as_the_target_is_read_as_a_need() -> None:
    # before: the target "make coffee" (a verb and its object), a made-up object
    p = parse_query("Please, I want make coffee in morning. Where is the machine for this?").primary
    assert p is not None and p.resolution is not None
    assert "coffee maker" in (p.name, *p.resolution.others)
    assert p.resolution.word == "something to make coffee in morning"  # the need's own sentence
    screen = parse_query("I need the black display screen by the white bookshelf").primary
    assert screen is not None and screen.name != "fridge"  # a determiner: a noun phrase, no clause
    assert screen.resolution is None or not screen.resolution.source.startswith("purpose")
