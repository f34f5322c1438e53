"""Wording of the "forms" query set (:mod:`finder.world.queries.forms`): the generator's own phrases.

The purpose table and every template here are written apart from the reader's rules
(finder.plan, finder.language.purpose), so that the benchmark measures the reader honestly:
nothing here is imported by the reader, and nothing of the reader's wording is imported here.
"""

from __future__ import annotations

import random
from collections.abc import Sequence

from finder.world.queries.spatial_wording import _fill, _scope, article, plural, request

# ---------------------------------------------------------------- purpose

# (phrasings, GT categories that serve the purpose). A phrasing is a whole request; "{s}" is
# the room scope (" in the kitchen" or ""). Every category a person could mean is listed:
# the valid set is every instance of all of them in scope.
PURPOSES: tuple[tuple[tuple[str, ...], tuple[str, ...]], ...] = (
    (
        ("something to sit on{s}", "somewhere I can sit down{s}", "I need a seat{s}", "where can I sit{s}?"),
        ("chair", "armchair", "sofa", "office chair", "bench", "ottoman", "stool"),
    ),
    (
        ("where could I wash my hands{s}?", "somewhere to wash my hands{s}", "where can I rinse these dishes{s}?"),
        ("sink",),
    ),
    (
        ("a place to put my books{s}", "somewhere to keep my books{s}", "where can I store these books{s}?"),
        ("bookshelf",),
    ),
    (("somewhere to sleep{s}", "where can I sleep tonight{s}?", "a place to spend the night{s}"), ("bed",)),
    (
        (
            "somewhere to keep the milk cold{s}",
            "where do we keep food chilled{s}?",
            "the thing that keeps food cold{s}",
        ),
        ("fridge",),
    ),
    (("something to cook dinner on{s}", "where can I fry some eggs{s}?", "what do I heat a pan on{s}?"), ("stove",)),
    (("something to boil water in{s}", "what can I heat water for tea with{s}?"), ("kettle",)),
    (
        ("something to drink my coffee from{s}", "what can I drink tea out of{s}?", "something for my tea{s}"),
        ("mug", "cup"),
    ),
    (("something to watch the news on{s}", "what can I watch a film on{s}?"), ("tv",)),
    (
        ("a place to hang my clothes{s}", "where can I put away my shirts{s}?", "somewhere to store clothes{s}"),
        ("wardrobe", "dresser"),
    ),
    (("somewhere to have a bath{s}", "where can I take a long soak{s}?"), ("bathtub",)),
    (("where can I go to the loo{s}?", "I need to use the toilet{s}"), ("toilet",)),
    (("a place to put my shoes{s}", "where do the shoes go{s}?"), ("shoe rack",)),
    (("something that tells the time{s}", "how can I check what time it is{s}?"), ("clock",)),
    (("somewhere to throw this rubbish away{s}", "where does the trash go{s}?"), ("trash can",)),
    (("something to dry my hands with{s}", "what can I wipe my hands on{s}?"), ("towel",)),
    (("something to play music on{s}", "what can I listen to music through{s}?"), ("speaker",)),
    (("something to change the channel with{s}", "what switches the tv over{s}?"), ("remote",)),
    (("something to check my hair in{s}", "where can I see my reflection{s}?"), ("mirror",)),
    (("something to put flowers in{s}", "what can I arrange these tulips in{s}?"), ("vase",)),
    (("something to rest my head on{s}", "something to prop my head up with{s}"), ("pillow",)),
    (("something to brush my teeth with{s}",), ("toothbrush",)),
    (("something to wash the laundry in{s}", "where do the dirty clothes get washed{s}?"), ("washing machine",)),
    (("something to hang my coat on{s}", "where can I hang my jacket{s}?"), ("coat rack",)),
    (("something to light the room with{s}", "what can I switch on for some light{s}?"), ("lamp", "floor lamp")),
    (("something to chop vegetables on{s}",), ("cutting board",)),
    (("something to make toast with{s}",), ("toaster",)),
    (("something to heat leftovers in{s}", "what can I warm my soup up in{s}?"), ("microwave",)),
    (("somewhere to eat dinner{s}", "a table to have a meal at{s}"), ("dining table", "table")),
    (("somewhere to work at{s}", "where can I sit and write{s}?"), ("desk",)),
    (("something to eat soup from{s}", "what can I pour my cereal into{s}?"), ("bowl",)),
    (("something to serve the cake on{s}",), ("plate",)),
    (("something to carry my things in{s}", "what can I pack my stuff into{s}?"), ("bag", "backpack", "basket")),
    (("something to read{s}", "something to pass the time reading{s}"), ("book",)),
)


def purpose_text(template: str, scope: str) -> str:
    text = template.format(s=f" {scope}" if scope else "")
    return text[0].upper() + text[1:] if text.endswith("?") or text.startswith("I ") else text


# ---------------------------------------------------------------- choice

_CHOICE_MEASURE = {
    ("volume", "max"): ["bigger", "larger"],
    ("volume", "min"): ["smaller"],
    ("height", "max"): ["taller"],
    ("height", "min"): ["shorter", "less tall"],
    ("near", ""): ["closer to", "nearer to"],
    ("far", ""): ["farther from", "further from", "further away from"],
}
_CHOICE = [
    "{S}which is {adj}, the {a} or the {b}?",
    "the {a} or the {b}{s}: which one is {adj}?",
    "is the {a} or the {b} {adj}{s}?",
    "{S}which one is {adj}: the {a} or the {b}?",
    "between the {a} and the {b}{s}, show me the {adj} one",
    "find whichever is {adj}{s}, the {a} or the {b}",
]


def choice_text(kind: str, order: str, a: str, b: str, landmark: str | None, scope: str, rng: random.Random) -> str:
    """ "which is closer to the sofa, the lamp or the chair?" and its kin (``kind``: "volume",
    "height", "near" or "far"; ``landmark`` for the two distance kinds)."""
    adj = rng.choice(_CHOICE_MEASURE[(kind, order)])
    if landmark is not None:
        adj = f"{adj} the {landmark}"
    if rng.random() < 0.5:
        a, b = b, a
    return _fill(rng.choice(_CHOICE), a=a, b=b, adj=adj, **_scope(scope))


# ---------------------------------------------------------------- group

_LONE = [
    "the lone {n}{s}",
    "the {n} on its own{s}",
    "the {n} standing by itself{s}",
    "the {n}{s} that is apart from the other {p}",
    "{S}the solitary {n}",
    "the one {n}{s} away from the others",
]
_PAIR = [
    "one of the two {p} together{s}",
    "one of the pair of {p}{s}",
    "either of the two {p} next to each other{s}",
    "{S}one of the twin {p}",
    "one of the {p}{s} that come as a pair",
]
_MIDDLE = [
    "the middle {n} of the row{s}",
    "the {n} in the middle of the row{s}",
    "of the {k} {p} in a row{s}, the middle one",
    "{S}the centre {n} of the line of {p}",
    "the {n} at the centre of the row{s}",
]
_NUMBERS = {3: "three", 4: "four", 5: "five", 6: "six", 7: "seven"}


def group_text(kind: str, noun: str, count: int, scope: str, rng: random.Random) -> str:
    """ "the lone stool", "one of the pair of lamps", "the middle chair of the row"."""
    tmpl = rng.choice({"lone": _LONE, "pair": _PAIR, "middle": _MIDDLE}[kind])
    k = _NUMBERS.get(count, str(count))
    nominal = not tmpl.startswith("{S}") and not tmpl.startswith("of ")
    return request(_fill(tmpl, n=noun, p=plural(noun), k=k, **_scope(scope)), rng, nominal)


# ---------------------------------------------------------------- two hops

_HOP = ["that stands by", "that is next to", "near", "beside", "that is near", "which is close to"]
_TWO_HOP = [
    "the {x} on the {y} {hop} the {z}{s}",
    "the {x} sitting on the {y} {hop} the {z}{s}",
    "{S}the {x} on top of the {y} {hop} the {z}",
    "the {x} resting on the {y} {hop} the {z}{s}",
]


def two_hop_text(x: str, y: str, z: str, scope: str, rng: random.Random) -> str:
    """ "the lamp on the table that stands by the sofa" (the clause attaches to the landmark)."""
    tmpl = rng.choice(_TWO_HOP)
    text = _fill(tmpl, x=x, y=y, z=z, hop=rng.choice(_HOP), **_scope(scope))
    return request(text, rng, not tmpl.startswith("{S}"))


# ---------------------------------------------------------------- room-relative

_ROOM_PLACE = {
    "corner": ["in the corner", "in a corner", "tucked into the corner", "in the corner of the room"],
    "middle": ["in the middle of the room", "in the centre of the room", "out in the middle of the room"],
    "wall": ["against the wall", "up against a wall", "pushed against the wall", "along the wall"],
}


def room_relative_text(kind: str, noun: str, scope: str, rng: random.Random) -> str:
    """ "the chair in the corner of the living room", "the shelf against the wall"."""
    place = rng.choice(_ROOM_PLACE[kind])
    if scope.startswith("in ") and place.endswith("of the room"):  # "... of the living room"
        place, scope = place[: -len("the room")] + scope[3:], ""
    return request(_fill("the {n} {p}{s}", n=noun, p=place, **_scope(scope)), rng, True)


# ---------------------------------------------------------------- long descriptions

_OPEN = [
    "I'm looking for {art} {np}.",
    "There should be {art} {np} somewhere.",
    "I lost track of {art} {np}.",
    "Can you help me find {art} {np}?",
]
_CLAUSE = ["It is {c}.", "It's {c}, I think.", "Last time I saw it, it was {c}.", "It should be {c}."]
_ROOM = ["It's {r}.", "It is somewhere {r}.", "I left it {r}."]
_MATERIAL = ["It is made of {m}.", "It's a {m} one.", "I think it's {m}."]
# details no stage measures: they must never contradict a candidate (nothing here is checkable)
UNVERIFIABLE = [
    "It has a smooth finish.",
    "It was a present from my aunt.",
    "It's a bit scratched on one side.",
    "We bought it a few years ago.",
    "It feels quite solid.",
    "It has a slightly worn look.",
    "My sister really likes it.",
    "It's nothing special to look at.",
]
_CLOSE = ["", "", "Where is it?", "Can you find it?", "Thanks."]


def long_text(
    np_: str, clauses: Sequence[str], room: str | None, material: str | None, rng: random.Random
) -> tuple[str, int]:
    """A description of at least three sentences: the target named (with its colour), its
    checkable clauses (relations, room) and one or two details no stage checks, mixed in a
    seeded order after the first sentence; returns the text and its sentence count."""
    first = _OPEN[rng.randrange(len(_OPEN))].format(art=article(np_), np=np_)
    checkable = [rng.choice(_CLAUSE).format(c=c) for c in clauses]
    if room:
        checkable.append(rng.choice(_ROOM).format(r=room))
    details = rng.sample(UNVERIFIABLE, 2 if len(checkable) < 2 else 1)
    if material:
        details.append(rng.choice(_MATERIAL).format(m=material))
    rest = checkable + details
    rng.shuffle(rest)
    close = rng.choice(_CLOSE)
    sentences = [first, *rest] + ([close] if close else [])
    return " ".join(sentences), len(sentences)


# ---------------------------------------------------------------- absent

_ABSENT_CAT = [
    "the {n}{s}",
    "find the {n}{s}",
    "where is the {n}{s}?",
    "is there {art} {n}{s}?",
    "{S}can you find {art} {n}?",
    "show me the {n}{s}",
]
_ABSENT_REL = {
    "on": ["on", "on top of", "sitting on"],
    "next_to": ["next to", "right beside"],
    "room": [""],
}


def absent_category_text(noun: str, scope: str, rng: random.Random) -> str:
    return _fill(rng.choice(_ABSENT_CAT), n=noun, art=article(noun), **_scope(scope))


def absent_relation_text(relation: str, x: str, y: str | None, scope: str, rng: random.Random) -> str:
    """ "the mug on the bed" (no mug is on any bed), "the bed in the kitchen" (``relation`` "room")."""
    if relation == "room":
        return request(_fill("the {x}{s}", x=x, **_scope(scope)), rng, True)
    rel = rng.choice(_ABSENT_REL[relation])
    return request(_fill("the {x} {r} the {y}{s}", x=x, r=rel, y=y or "", **_scope(scope)), rng, True)
