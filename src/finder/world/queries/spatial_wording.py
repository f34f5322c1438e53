"""Wordings of the spatial query set: several independent phrasings per language form.

Only text lives here; what each wording means (its valid set) is decided in
:mod:`finder.world.queries.spatial`. Every form has several templates with varied word
order ("the mug closest to the sink", "of the mugs, the one nearest the sink",
"which mug is nearest to the sink?"), so no parser passes by matching one
template, and nominal phrases are sometimes wrapped in a request ("could you
locate ...?"). The phrase lists are this module's own, written from common
English usage; they are deliberately not shared with the planner.

Template placeholders: ``{n}`` noun, ``{p}`` its plural, ``{s}`` the scope phrase with
a leading space (" in the kitchen", or ""), ``{S}`` the same scope at the start of a
sentence ("In the kitchen, "), ``{y}``/``{a}``/``{b}`` landmark nouns, ``{adj}``
superlative / ``{cmp}`` comparative / ``{rel}`` relation words.
"""

from __future__ import annotations

import random
import re
from collections.abc import Sequence

from finder.language.vocab import CATEGORIES, canonical, normalize

# ---------------------------------------------------------------- synonyms and hypernyms

# word -> catalog categories it may denote. Used only where the word denotes exactly one
# category of the scene and finder.language.vocab does not know it (see usable_synonyms).
SYNONYM_WORDS: dict[str, tuple[str, ...]] = {
    "divan": ("sofa",),
    "chesterfield": ("sofa",),
    "davenport": ("sofa",),
    "club chair": ("armchair",),
    "wingback chair": ("armchair",),
    "clothes cupboard": ("wardrobe",),
    "tallboy": ("dresser",),
    "bureau": ("dresser", "desk"),
    "sideboard": ("cabinet",),
    "credenza": ("cabinet",),
    "book rack": ("bookshelf",),
    "bedside stand": ("nightstand",),
    "litter bin": ("trash can",),
    "pedal bin": ("trash can",),
    "planter": ("potted plant", "plant"),
    "greenery": ("potted plant", "plant"),
    "fridge freezer": ("fridge",),
    "cooking range": ("stove",),
    "range cooker": ("stove",),
    "flatscreen": ("tv", "monitor"),
    "hand basin": ("sink",),
    "area rug": ("rug",),
    "floor covering": ("rug",),
    "cocktail table": ("coffee table",),
    "lamp table": ("side table",),
    "occasional table": ("side table", "coffee table"),
    "writing table": ("desk",),
    "task chair": ("office chair",),
    "hassock": ("ottoman",),
    "coat tree": ("coat rack",),
    "hall tree": ("coat rack",),
    "media unit": ("tv stand",),
    "entertainment unit": ("tv stand",),
    "clothes washer": ("washing machine",),
    "teakettle": ("kettle",),
    "saute pan": ("pan",),
    "breadboard": ("cutting board",),
    "chopping block": ("cutting board",),
    "beaker": ("cup", "mug", "glass"),
    "platter": ("plate",),
    "taper": ("candle",),
    "box of tissues": ("tissue box",),
    "bar of soap": ("soap",),
    "knapsack": ("backpack",),
    "schoolbag": ("backpack",),
    "satchel": ("bag",),
    "holdall": ("bag",),
    "crate": ("box",),
    "plaything": ("toy",),
    "handset": ("phone",),
    "clicker": ("remote",),
    "zapper": ("remote",),
    "portable computer": ("laptop",),
    "display screen": ("monitor", "tv"),
    "hardback": ("book",),
    "tome": ("book",),
    "loafer": ("shoe",),
    "bedstead": ("bed",),
    "uplighter": ("floor lamp",),
    "reading light": ("lamp", "floor lamp"),
    "work surface": ("counter", "kitchen counter"),
    # hypernyms: usable only where the scene holds one category they cover
    "appliance": ("fridge", "stove", "microwave", "washing machine", "toaster", "kettle", "tv"),
    "drinking vessel": ("mug", "cup", "glass", "bottle"),
    "piece of cookware": ("pan", "kettle", "teapot"),
    "piece of crockery": ("plate", "bowl", "mug", "cup", "teapot"),
    "electronic device": ("phone", "remote", "laptop", "speaker", "mouse", "keyboard", "monitor", "tv"),
}


def _vocab_words() -> set[str]:
    words = set()
    for c in CATEGORIES.values():
        words |= {normalize(w) for w in (c.name, *c.phrases, *c.alternatives, *c.aliases)}
    return words


_KNOWN = _vocab_words()


def unknown_to_vocab(word: str) -> bool:
    """True when finder.language.vocab neither resolves ``word`` nor lists it in any phrase set."""
    return canonical(word) is None and normalize(word) not in _KNOWN


def usable_synonyms(category: str, scene_categories: set[str]) -> list[str]:
    """Words of :data:`SYNONYM_WORDS` for ``category`` that denote only it among the scene's
    categories and that finder.language.vocab does not know (sorted)."""
    return sorted(
        w
        for w, cats in SYNONYM_WORDS.items()
        if category in cats and set(cats) & scene_categories == {category} and unknown_to_vocab(w)
    )


# ---------------------------------------------------------------- grammar helpers

_IRREGULAR_PLURALS = {"shelf": "shelves", "bookshelf": "bookshelves", "knife": "knives", "mouse": "mice"}


def plural(noun: str) -> str:
    """English plural of a noun phrase (its last word; "piece of X" pluralises "piece")."""
    if " of " in noun:
        head, _, rest = noun.partition(" of ")
        return f"{plural(head)} of {rest}"
    *front, last = noun.split()
    if last in _IRREGULAR_PLURALS:
        last = _IRREGULAR_PLURALS[last]
    elif re.search(r"(s|x|z|ch|sh)$", last):
        last += "es"
    elif re.search(r"[^aeiou]y$", last):
        last = last[:-1] + "ies"
    else:
        last += "s"
    return " ".join([*front, last])


def article(phrase: str) -> str:
    """``a`` or ``an`` for a noun phrase."""
    return "an" if re.match(r"[aeiou]", phrase) and not phrase.startswith(("uni", "use")) else "a"


def _scope(scope: str) -> dict[str, str]:
    if not scope:
        return {"s": "", "S": ""}
    return {"s": f" {scope}", "S": f"{scope[0].upper()}{scope[1:]}, "}


def _fill(tmpl: str, **kw: str) -> str:
    text = tmpl.format(**kw)
    text = re.sub(r"\s+", " ", text).strip()
    return text[0].upper() + text[1:] if tmpl.startswith("{S}") and text else text


# ---------------------------------------------------------------- requests

_NOMINAL_WRAPPERS = [
    "{}",
    "{}",
    "find {}",
    "where is {}?",
    "please find {}",
    "could you locate {}?",
    "show me {}",
    "I'm looking for {}",
    "can you point me to {}?",
    "help me find {}",
    "where can I find {}?",
    "I need {}",
]


def request(core: str, rng: random.Random, nominal: bool = True) -> str:
    """A nominal phrase as a varied request (sometimes polite); sentences are kept as they are."""
    if not nominal:
        return core
    return rng.choice(_NOMINAL_WRAPPERS).format(core)


def _pick(rng: random.Random, templates: Sequence[tuple[str, bool]]) -> tuple[str, bool]:
    """A template and whether a request may wrap it (never one opening with the scope)."""
    tmpl, nominal = templates[rng.randrange(len(templates))]
    return tmpl, nominal and not tmpl.startswith("{S}")


# ---------------------------------------------------------------- superlative and comparative

# (measure, order) -> superlative words, attributive comparatives, predicative comparatives
MEASURE_WORDS: dict[tuple[str, str], tuple[list[str], list[str], list[str]]] = {
    ("volume", "max"): (["largest", "biggest"], ["larger", "bigger"], ["larger", "bigger"]),
    ("volume", "min"): (["smallest"], ["smaller"], ["smaller"]),
    ("height", "max"): (["tallest"], ["taller"], ["taller"]),
    ("height", "min"): (["shortest"], ["shorter"], ["shorter", "less tall"]),
    ("length", "max"): (["longest"], ["longer"], ["longer"]),
    ("top", "max"): (["highest", "topmost"], ["higher"], ["higher up", "placed higher"]),
    ("bottom", "min"): (["lowest", "bottommost"], ["lower"], ["lower down", "placed lower"]),
}

_SUPERLATIVE: list[tuple[str, bool]] = [
    ("the {adj} {n}{s}", True),
    ("the {adj} one of the {p}{s}", True),
    ("the {n}{s} that is the {adj} of them all", True),
    ("of all the {p}{s}, the {adj} one", False),
    ("the {n}{s} that is {cmp} than every other {n}", True),
    ("{S}which {n} is the {adj}?", False),
    ("{S}the {adj} {n}, please", False),
]


def superlative_text(measure: str, order: str, noun: str, scope: str, rng: random.Random) -> str:
    sup, _, pred = MEASURE_WORDS[(measure, order)]
    tmpl, nominal = _pick(rng, _SUPERLATIVE)
    kw = {"adj": rng.choice(sup), "cmp": rng.choice(pred), "n": noun, "p": plural(noun), **_scope(scope)}
    return request(_fill(tmpl, **kw), rng, nominal)


_COMPARATIVE: list[tuple[str, bool]] = [
    ("the {cmp} of the two {p}{s}", True),
    ("the {cmp} {n}{s}", True),
    ("of the two {p}{s}, the {cmp} one", False),
    ("the {n}{s} that is {pcmp} than the other one", True),
    ("{S}there are two {p}; I mean the {cmp} one", False),
    ("the {cmp} one of the two {p}{s}", True),
]


def comparative_text(measure: str, order: str, noun: str, scope: str, rng: random.Random) -> str:
    _, attr, pred = MEASURE_WORDS[(measure, order)]
    tmpl, nominal = _pick(rng, _COMPARATIVE)
    kw = {"cmp": rng.choice(attr), "pcmp": rng.choice(pred), "n": noun, "p": plural(noun), **_scope(scope)}
    return request(_fill(tmpl, **kw), rng, nominal)


_CLOSER = {"near": ["closer to", "nearer to", "nearer"], "far": ["farther from", "further from", "further away from"]}
_COMPARATIVE_LANDMARK: list[tuple[str, bool]] = [
    ("of the two {p}{s}, the one {rel} the {y}", False),
    ("the {n}{s} {rel} the {y}", True),
    ("the one of the two {p}{s} that is {rel} the {y}", True),
    ("the {n}{s} that's {rel} the {y}", True),
    ("{S}there are two {p}: find the one {rel} the {y}", False),
]


def comparative_landmark_text(order: str, noun: str, landmark: str, scope: str, rng: random.Random) -> str:
    tmpl, nominal = _pick(rng, _COMPARATIVE_LANDMARK)
    kw = {"rel": rng.choice(_CLOSER[order]), "n": noun, "p": plural(noun), "y": landmark, **_scope(scope)}
    return request(_fill(tmpl, **kw), rng, nominal)


# ---------------------------------------------------------------- nearest / farthest

_NEAREST = {
    "near": ["closest to", "nearest", "nearest to", "closest to"],
    "far": ["farthest from", "furthest from", "furthest away from", "farthest away from"],
}
_NEAREST_TEMPLATES: list[tuple[str, bool]] = [
    ("the {n}{s} {rel} the {y}", True),
    ("the {n}{s} that is {rel} the {y}", True),
    ("the {n}{s} that's {rel} the {y}", True),
    ("of the {p}{s}, the one {rel} the {y}", False),
    ("{S}which {n} is {rel} the {y}?", False),
    ("{S}the {n} {rel} the {y}", True),
]
_NEAR_ONLY: list[tuple[str, bool]] = [
    ("the {n} near the {y}{s} that's closest to it", True),
    ("of the {p} near the {y}{s}, the one that's closest", False),
]
_FAR_ONLY: list[tuple[str, bool]] = [
    ("the {n}{s} at the greatest distance from the {y}", True),
    ("the {n}{s} that is the farthest away from the {y}", True),
]


def nearest_text(order: str, noun: str, landmark: str, scope: str, rng: random.Random, near: bool) -> str:
    """``order`` "near" or "far"; ``near`` says the winner is also near the landmark (then
    "the X near the Y that's closest to it" is true as well)."""
    extra = _NEAR_ONLY if order == "near" and near else _FAR_ONLY if order == "far" else []
    tmpl, nominal = _pick(rng, _NEAREST_TEMPLATES + extra)
    kw = {"rel": rng.choice(_NEAREST[order]), "n": noun, "p": plural(noun), "y": landmark, **_scope(scope)}
    return request(_fill(tmpl, **kw), rng, nominal)


# ---------------------------------------------------------------- between

_BETWEEN: list[tuple[str, bool]] = [
    ("the {n}{s} between the {a} and the {b}", True),
    ("the {n}{s} that is between the {a} and the {b}", True),
    ("the {n}{s} in between the {a} and the {b}", True),
    ("the {n} positioned between the {a} and the {b}{s}", True),
    ("the {n}{s} with the {a} on one side and the {b} on the other", True),
    ("{S}the {n} located between the {b} and the {a}", True),
]


def between_text(noun: str, a: str, b: str, scope: str, rng: random.Random) -> str:
    tmpl, nominal = _pick(rng, _BETWEEN)
    return request(_fill(tmpl, n=noun, a=a, b=b, **_scope(scope)), rng, nominal)


# ---------------------------------------------------------------- negation

_NEG_REL = {"on": ["on", "on top of", "sitting on", "resting on"], "next_to": ["next to", "beside", "near"]}
_NEGATION: list[tuple[str, bool]] = [
    ("the {n}{s} that is not {rel} the {y}", True),
    ("the {n}{s} that isn't {rel} the {y}", True),
    ("the {n}{s} not {rel} the {y}", True),
    ("the {n}{s} which is not {rel} the {y}", True),
]
_NEGATION_PAIR: list[tuple[str, bool]] = [  # exactly one satisfies, exactly one does not
    ("the other {n}{s}, not the one {rel} the {y}", True),
    ("not the {n} {rel} the {y} but the other one{s}", False),
]


def negation_text(relation: str, noun: str, landmark: str, scope: str, rng: random.Random, pair: bool) -> str:
    tmpl, nominal = _pick(rng, _NEGATION + (_NEGATION_PAIR if pair else []))
    kw = {"rel": rng.choice(_NEG_REL[relation]), "n": noun, "y": landmark, **_scope(scope)}
    return request(_fill(tmpl, **kw), rng, nominal)


# ---------------------------------------------------------------- under (tolerant)

_UNDER: list[tuple[str, bool]] = [
    ("the {n}{s} under the {y}", True),
    ("the {n}{s} beneath the {y}", True),
    ("the {n}{s} that is underneath the {y}", True),
    ("the {n} below the {y}{s}", True),
    ("the {n}{s} tucked under the {y}", True),
    ("{S}the {n} that's under the {y}", True),
]


def under_text(noun: str, landmark: str, scope: str, rng: random.Random) -> str:
    tmpl, nominal = _pick(rng, _UNDER)
    return request(_fill(tmpl, n=noun, y=landmark, **_scope(scope)), rng, nominal)


# ---------------------------------------------------------------- lateral order (viewer's left / right)

_SIDE = {"min": "left", "max": "right"}
_LATERAL_ADJ = {"min": ["leftmost", "left-most"], "max": ["rightmost", "right-most"]}
_LATERAL: list[tuple[str, bool]] = [
    ("the {adj} {n}{s}", True),
    ("the {n}{s} furthest to the {side}", True),
    ("the {n}{s} that is farthest to the {side}", True),
    ("the {n} on the far {side}{s}", True),
    ("of the {p}{s}, the one most to the {side}", False),
    ("{S}which {n} is the furthest {side}?", False),
    ("the {n}{s} all the way to the {side}", True),
    ("the {n} at the {side} end{s}", True),
]


def lateral_text(order: str, noun: str, scope: str, rng: random.Random) -> str:
    """ "the leftmost mug", "the chair furthest to the right" (``order`` "min": left)."""
    tmpl, nominal = _pick(rng, _LATERAL)
    kw = {"adj": rng.choice(_LATERAL_ADJ[order]), "side": _SIDE[order], "n": noun, "p": plural(noun), **_scope(scope)}
    return request(_fill(tmpl, **kw), rng, nominal)


# ---------------------------------------------------------------- ordinals

_ORDINAL_WORDS = {2: ["second", "second", "2nd"], 3: ["third", "third", "3rd"], 4: ["fourth", "4th"]}
_ORDINAL_FROM: list[tuple[str, bool]] = [
    ("the {ord} {n} from the {y}{s}", True),
    ("the {n}{s} that is {ord} closest to the {y}", True),
    ("the {ord}-nearest {n} to the {y}{s}", True),
    ("of the {p}{s}, the {ord} one from the {y}", False),
    ("{S}counting from the {y}, the {ord} {n}", False),
    ("the {n}{s} {ord} nearest the {y}", True),
]
_ORDINAL_SIDE: list[tuple[str, bool]] = [
    ("the {ord} {n} from the {side}{s}", True),
    ("the {n}{s} {ord} from the {side}", True),
    ("{S}counting from the {side}, the {ord} {n}", False),
    ("of the {p}{s}, the {ord} one from the {side}", False),
    ("the {ord} {n}{s}, counting from the {side}", True),
]


def ordinal_text(index: int, noun: str, landmark: str, scope: str, rng: random.Random) -> str:
    """ "the second chair from the door" (``index`` 2), by distance to a landmark."""
    tmpl, nominal = _pick(rng, _ORDINAL_FROM)
    kw = {"ord": rng.choice(_ORDINAL_WORDS[index]), "n": noun, "p": plural(noun), "y": landmark, **_scope(scope)}
    return request(_fill(tmpl, **kw), rng, nominal)


def ordinal_side_text(index: int, order: str, noun: str, scope: str, rng: random.Random) -> str:
    """ "the second mug from the left" (``order`` "min": counted from the left)."""
    tmpl, nominal = _pick(rng, _ORDINAL_SIDE)
    kw = {"ord": rng.choice(_ORDINAL_WORDS[index]), "side": _SIDE[order], "n": noun, "p": plural(noun), **_scope(scope)}
    return request(_fill(tmpl, **kw), rng, nominal)


# ---------------------------------------------------------------- counts

_NUMBER_WORDS = {2: "two", 3: "three", 4: "four", 5: "five", 6: "six", 7: "seven", 8: "eight"}
_COUNT: dict[str, list[tuple[str, bool]]] = {
    "on": [
        ("the {n}{s} with {num} {yp} on it", True),
        ("the {n}{s} that has {num} {yp} on it", True),
        ("the {n}{s} with {num} {yp} on top", True),
        ("of the {p}{s}, the one with {num} {yp} on it", False),
        ("{S}which {n} has {num} {yp} on it?", False),
        ("the {n}{s} holding {num} {yp}", True),
        ("the {n} with {num} {yp} sitting on it{s}", True),
    ],
    "next_to": [
        ("the {n}{s} with {num} {yp} next to it", True),
        ("the {n}{s} that has {num} {yp} beside it", True),
        ("the {n}{s} with {num} {yp} around it", True),
        ("of the {p}{s}, the one with {num} {yp} next to it", False),
        ("{S}which {n} has {num} {yp} by it?", False),
    ],
}


def count_text(relation: str, count: int, noun: str, landmark: str, scope: str, rng: random.Random) -> str:
    """ "the counter with two mugs on it" (``relation`` "on") / "the table with two chairs
    next to it" ("next_to"); the number as a word, sometimes as digits."""
    tmpl, nominal = _pick(rng, _COUNT[relation])
    num = _NUMBER_WORDS.get(count, str(count)) if rng.random() < 0.85 else str(count)
    kw = {"num": num, "n": noun, "p": plural(noun), "yp": plural(landmark), **_scope(scope)}
    return request(_fill(tmpl, **kw), rng, nominal)


# ---------------------------------------------------------------- predicate clauses as text

# the generator's own wording of each relation (the reader's rules are ``finder.language.relations``)
CLAUSE_PHRASES: dict[str, list[str]] = {  # keyed by RelationType (tests/language/test_language_relations.py)
    "on": ["on the {a}", "on top of the {a}", "resting on the {a}", "placed on the {a}"],
    "inside": ["in the {a}", "inside the {a}", "kept inside the {a}"],
    "under": ["under the {a}", "below the {a}", "underneath the {a}"],
    "near": ["near the {a}", "close to the {a}", "not far from the {a}", "by the {a}"],
    "beside": ["beside the {a}", "alongside the {a}", "at the side of the {a}"],
    "next_to": ["next to the {a}", "right beside the {a}", "immediately next to the {a}"],
    "against_wall": ["against the wall", "up against a wall", "pushed against the wall"],
    "between": ["between the {a} and the {b}", "in between the {a} and the {b}"],
    # worded, not generated yet: no predicate of the scene graph says facing (benchmarked=False)
    "facing": ["facing the {a}", "across from the {a}", "opposite the {a}"],
}


def clause_text(relation: str, anchors: Sequence[str], rng: random.Random) -> str:
    """One relation as a prepositional phrase ("on top of the desk")."""
    tmpl = rng.choice(CLAUSE_PHRASES[relation])
    return tmpl.format(a=anchors[0] if anchors else "", b=anchors[1] if len(anchors) > 1 else "")


def noun_phrase_text(np_: str, clauses: Sequence[str], scope: str, rng: random.Random) -> str:
    """``the <np> <clauses...> <scope>`` as a request (synonym form)."""
    rel = ""
    if clauses:
        rel = " " + (clauses[0] if len(clauses) == 1 else f"{clauses[0]} and {clauses[1]}")
    core = f"the {np_}{rel}{_scope(scope)['s']}"
    return request(core, rng, True)


_FIRST = [
    "This is {art} {np}{s}.",
    "There is {art} {np}{s}.",
    "Look for {art} {np}{s}.",
    "I'm thinking of {art} {np}{s}.",
    "{S}there is {art} {np}.",
]
_SECOND_ONE = ["It is {c}.", "It's {c}.", "It {verb} {c}.", "You can find it {c}.", "The {n} is {c}."]
_SECOND_TWO = [
    "It is {c1}, {c2}.",
    "It is {c1}. It is also {c2}.",
    "It {verb} {c1} and {c2}.",
    "It's {c1}; it is {c2} too.",
]


def multi_sentence_text(
    np_: str, noun: str, clauses: Sequence[str], scope: str, rng: random.Random, furniture: bool
) -> str:
    """A ScanRefer/Nr3D-style description: a first sentence naming the target, then sentences
    whose pronoun ("it") refers to it, one relation each or two in one sentence."""
    first = _fill(rng.choice(_FIRST), art=article(np_), np=np_, **_scope(scope))
    first = first[0].upper() + first[1:]
    verb = "stands" if furniture else "sits"
    # "It sits resting on ..." does not parse: a participle clause takes "is", not a verb
    plain = not any(re.match(r"\w+(ed|ing)\b", c) for c in clauses)
    if len(clauses) == 1:
        options = [t for t in _SECOND_ONE if plain or "{verb}" not in t]
        second = rng.choice(options).format(c=clauses[0], verb=verb, n=noun)
    else:
        options = [t for t in _SECOND_TWO if plain or "{verb}" not in t]
        second = rng.choice(options).format(c1=clauses[0], c2=clauses[1], verb=verb)
    return f"{first} {second}"
