"""Issue 26: the target is always a noun phrase that names an object (deliverable 1), and a
detail no stage can check is noted, never searched for (deliverable 8). The check is on the
chosen head (``finder.plan.objecthood``): a category, a WordNet noun of a concrete thing, or an
unknown word in noun position; never a room, a part of the room, a verb phrase or a filler."""

import pytest

from finder.config import FinderConfig
from finder.errors import NoObjectNamed, RequestError
from finder.plan import objecthood as O
from finder.plan.parse import parse_query
from finder.plan.rule_planner import RulePlanner
from finder.state import FinderRequest, LoopState

pytestmark = pytest.mark.skipif(O.get_wordnet() is None, reason="WordNet data missing")


def plan(query: str):
    request = FinderRequest(query=query)
    return RulePlanner().plan(request, LoopState(request=request), None, FinderConfig())


@pytest.mark.parametrize(
    "query, target, room",
    [
        ("could you check the cellar for a bucket", "bucket", "cellar"),  # the room is where to look
        ("search the living room for a remote", "remote", "living room"),
        ("have a look in the kitchen for the pan", "pan", "kitchen"),  # "in the kitchen" ends at "for"
        ("look through the attic for my old suitcase", "suitcase", "attic"),
    ],
)
def test_a_room_is_never_the_target_but_the_place_to_search(query, target, room):
    q = parse_query(query)
    assert q.primary is not None and q.primary.name == target
    assert q.hard_rooms == [room]


@pytest.mark.parametrize(
    "query, target, unread",
    [
        ("could you please take a look for my candle", "candle", "a look"),  # an abstraction: no object
        ("would you mind fetching the green bowl", "bowl", "mind fetching"),  # a verb phrase before it
        ("help her find the stapler", "stapler", "her find"),  # "help" is a wrapper word
        ("the cup for my mom", "cup", "my mom"),  # the phrase after the target is listed, not used
    ],
)
def test_the_target_is_the_noun_phrase_and_the_rest_is_noted(query, target, unread):
    q = parse_query(query)
    assert q.primary is not None and q.primary.name == target
    assert any(unread in n and n.startswith("not read") for n in q.notes), q.notes


@pytest.mark.parametrize(
    "query",
    [
        "thanks a lot",
        "go to the kitchen",
        "check the bedroom",
        "I need something",
        "where should I go next",
        "find the floor",
        "take me to the bathroom",
    ],
)
def test_no_object_named_is_said_not_invented(query):
    q = parse_query(query)
    assert q.primary is None
    with pytest.raises(NoObjectNamed, match="no object named in the query"):
        plan(query)


def test_a_pronoun_without_context_stays_an_input_error():
    with pytest.raises(RequestError, match="cannot find the object") as e:
        plan("pick it up again")
    assert not isinstance(e.value, NoObjectNamed)


def test_a_sentence_without_an_object_leaves_the_next_one_the_target():
    q = parse_query("Thanks a lot. Find the mug on the table.")
    assert q.primary is not None and q.primary.name == "mug" and [s.name for s in q.supports] == ["table"]


@pytest.mark.parametrize(
    "query, target",
    [
        ("the roomba near the sofa", "roomba"),  # unknown to WordNet, after a determiner
        ("find the bucket", "bucket"),  # a WordNet artifact the lexicon lacks
        ("the letter on the desk", "letter"),  # abstract first sense, but a noun after "the"
    ],
)
def test_open_vocabulary_nouns_are_kept(query, target):
    q = parse_query(query)
    assert q.primary is not None and q.primary.name == target


def test_not_an_object_reads_the_head():
    assert O.not_an_object("mug", known=True) is None
    assert O.not_an_object("bucket") is None
    assert O.not_an_object("look", after_determiner=True) is not None  # "a look": an attribute
    assert O.not_an_object("lot", after_determiner=True) is not None  # "a lot": a quantity
    assert O.not_an_object("phne", after_determiner=True) is None  # "my phne": noun position
    assert O.not_an_object("phne") is not None
    assert O.not_an_object("something", after_determiner=True) is not None
    assert O.not_an_object("cellar", after_determiner=True) == "a room"
    assert O.not_an_object("wall", after_determiner=True) == "a part of the room"
    assert O.not_an_object("upstairs") == "a floor"


def test_target_check_of_a_planner_name_against_the_query():
    assert O.target_check("bucket", "check the cellar for a bucket") is None
    assert O.target_check("cellar", "check the cellar for a bucket") == "a room"
    assert O.target_check("phne", "I wanna grab my phne") is None
    assert O.target_check("grab phne", "I wanna grab my phne") is not None  # not said as one phrase
    assert O.target_check("look", "take a look for my candle") is not None


@pytest.mark.parametrize(
    "part, whole, expected",
    [
        ("drawers", "nightstand", True),
        ("doors", "wardrobe", True),
        ("legs", "bed", True),
        ("headboard", "bed", True),
        ("spout", "teapot", True),
        ("lamp", "table", False),
        ("pillow", "bed", False),
        ("chairs", "table", False),
        ("monitor", "desk", False),
        ("books", "shelf", False),
    ],
)
def test_part_of(part, whole, expected):
    assert O.part_of(part, whole) is expected


def test_parts_are_details_not_landmarks():
    q = parse_query("the nightstand with drawers next to the bed")
    assert q.primary.name == "nightstand" and [s.name for s in q.supports] == ["bed"]
    assert "drawers" in q.primary.attributes.other
    q = parse_query("Find the wardrobe. It has two doors and brass handles.")
    assert q.primary.name == "wardrobe" and q.supports == []
    assert {"doors", "brass handles"} <= set(q.primary.attributes.other)
    q = parse_query("the table with a lamp")  # another object: still a landmark
    assert [s.name for s in q.supports] == ["lamp"]


def test_unverifiable_details_are_noted_in_the_plan():
    p = plan("Find the coffee table. It has a glass top. It is made of oak.")
    assert p.primary.name == "coffee table" and "unverifiable: " in p.notes
    assert {"glass top", "made of oak"} <= set(p.primary.attributes.other)


def test_an_abstract_word_after_a_category_is_not_the_head():
    q = parse_query("the bag in the living room that is place lower than the other one")
    assert q.primary is not None and q.primary.name == "bag"  # "place": a typo, not a "bag place"


@pytest.mark.parametrize(
    "query, target",
    [
        # a ranking, a relation to a landmark: said as a thing, whatever WordNet reads; and as a
        # word that names no object one edit from an object word, read as that (a likely typo)
        ("the lowest lam", "lamp"),
        ("the phon that is not resting on the bed", "phone"),
        ("of the two shoes in the hallway, could you show me the lower one?", "shoe"),  # the group
    ],
)
def test_a_noun_described_as_a_thing_is_kept(query, target):
    q = parse_query(query)
    assert q.primary is not None and q.primary.name == target


@pytest.mark.parametrize(
    "query, target",
    [("the chair I want", "chair"), ("that's the lamp I need", "lamp"), ("the mug you gave me", "mug")],
)
def test_a_pronoun_after_the_noun_opens_a_clause_and_is_never_the_head(query, target):
    q = parse_query(query)
    assert q.primary is not None and q.primary.name == target


@pytest.mark.parametrize(
    "query, target, room",
    [
        ("In the kitchen, have you seen the mug?", "mug", "kitchen"),
        ("in the bedroom have you spotted the lamp closest to the bed", "lamp", "bedroom"),
    ],
)
def test_an_object_said_as_the_landmark_of_a_room_is_the_target(query, target, room):
    q = parse_query(query)
    assert q.primary is not None and q.primary.name == target and "you" not in q.primary.attributes.other
    assert q.hard_rooms == [room] and not q.supports


@pytest.mark.parametrize(
    "query",
    [
        "the mug anywhere in the house",
        "the lamp in the apartment",
        "the book at home",
        "somewhere in the house there's a red umbrella",  # the dwelling first, then "there is"
    ],
)
def test_a_dwelling_is_the_whole_recording_not_a_landmark(query):
    q = parse_query(query)
    assert q.primary is not None and not q.supports and not q.hard_rooms
    assert any("the whole recording" in n for n in q.notes)


@pytest.mark.parametrize(
    ("query", "target", "detail"),
    [
        ("the towel my mum hung in the bathroom", "towel", "my mum hung"),
        ("the pillow the cat sleeps on", "pillow", "the cat sleeps"),
        ("the bottle someone left next to the sink", "bottle", "someone left"),
        ("the cup my kid left on the floor", "cup", "my kid left"),
    ],
)
def test_a_reduced_relative_clause_describes_the_object_and_never_names_it(query, target, detail):
    q = parse_query(query)
    assert q.primary is not None and q.primary.name == target
    assert detail in q.primary.attributes.other  # noted as a detail no stage measures


def test_an_apposition_is_no_relative_clause():
    q = parse_query("the mug, the blue one")
    assert q.primary is not None and q.primary.name == "mug"
    assert not q.primary.attributes.other


@pytest.mark.parametrize("query", ["the thing you bought", "a red thing on the table", "the blue thing"])
def test_the_rest_of_a_clause_or_a_colour_is_never_the_target(query):
    q = parse_query(query)
    assert q.primary is None or not q.primary.name
    with pytest.raises(RequestError):  # no object named (or, "the blue thing", a pronoun with no context)
        plan(query)


def test_clause_remnants_are_told_from_names():
    assert O.clause_remnant("you coffee") is not None  # a personal pronoun: no noun phrase
    assert O.clause_remnant("mum hung") is not None  # a head WordNet knows only as a verb
    assert O.clause_remnant("roomba") is None and O.clause_remnant("coffee mug") is None
    assert O.target_check("you bought", "the thing you bought") is not None


def test_a_light_noun_with_a_landmark_never_makes_the_landmark_the_target():
    # "the thing left of the tv" names no kind of object: the tv is where it is, not what it is
    assert parse_query("the thing on the left of the tv").primary is None
    with pytest.raises(NoObjectNamed):
        plan("the thing on the left of the tv")
    assert parse_query("in the kitchen, have you seen the mug?").primary.name == "mug"  # said as a landmark


@pytest.mark.parametrize("query", ["the thingamajig near the sofa", "the doohickey on the counter"])
def test_a_word_for_a_thing_whose_name_is_not_known_names_no_object(query):
    assert parse_query(query).primary is None  # WordNet: "something unspecified whose name is ... not known"
    q = parse_query("the whatchamacallit on the counter, the toaster")  # the name said after it
    assert q.primary is not None and q.primary.name == "toaster" and [s.name for s in q.supports] == ["counter"]
    assert parse_query("the gizmo on the desk").primary.name == "gizmo"  # also a device: a thing
