"""The grammar's word tables: superlatives, comparatives, ordinals, sides, numbers; contractions
and sentence marks."""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from finder.language.lexicon import NP_DETERMINERS
from finder.state import RankForm, RankQuantity

Order = str  # "min" | "max"

# quantity and order of each superlative / comparative word
SUPERLATIVES: dict[str, tuple[RankQuantity, Order]] = {
    "nearest": ("distance", "min"),
    "closest": ("distance", "min"),
    "farthest": ("distance", "max"),
    "furthest": ("distance", "max"),
    "largest": ("volume", "max"),
    "biggest": ("volume", "max"),
    "smallest": ("volume", "min"),
    "tiniest": ("volume", "min"),
    "littlest": ("volume", "min"),
    "tallest": ("height", "max"),
    "shortest": ("height", "min"),
    "longest": ("length", "max"),
    "widest": ("length", "max"),
    "highest": ("top", "max"),
    "topmost": ("top", "max"),
    "uppermost": ("top", "max"),
    "lowest": ("bottom", "min"),
    "bottommost": ("bottom", "min"),
    "lowermost": ("bottom", "min"),
    "leftmost": ("lateral", "min"),
    "rightmost": ("lateral", "max"),
    "frontmost": ("depth", "min"),
    "foremost": ("depth", "min"),
    "backmost": ("depth", "max"),
    "rearmost": ("depth", "max"),
}

COMPARATIVES: dict[str, tuple[RankQuantity, Order]] = {
    "nearer": ("distance", "min"),
    "closer": ("distance", "min"),
    "farther": ("distance", "max"),
    "further": ("distance", "max"),
    "larger": ("volume", "max"),
    "bigger": ("volume", "max"),
    "smaller": ("volume", "min"),
    "tinier": ("volume", "min"),
    "taller": ("height", "max"),
    "shorter": ("height", "min"),
    "longer": ("length", "max"),
    "wider": ("length", "max"),
    "higher": ("top", "max"),
    "lower": ("bottom", "min"),
}

SIDE_WORDS = {"left", "right", "top", "bottom", "front", "back"}

# "most distant", "bottom most", "left most", "top most": two words for one superlative
TWO_WORD = {
    ("most", "distant"): "farthest",
    ("more", "distant"): "farther",
    ("bottom", "most"): "bottommost",
    ("top", "most"): "topmost",
    ("left", "most"): "leftmost",
    ("right", "most"): "rightmost",
    ("front", "most"): "frontmost",
    ("back", "most"): "backmost",
    ("far", "left"): "leftmost",
    ("far", "right"): "rightmost",
}

# "at the greatest distance from the stove", "the least distance to the door"
for _w in ("greatest", "largest", "biggest", "longest", "furthest", "farthest", "maximum", "most"):
    TWO_WORD[(_w, "distance")] = "farthest"

for _w in ("least", "smallest", "shortest", "minimum", "closest", "nearest"):
    TWO_WORD[(_w, "distance")] = "nearest"

ORDINALS = {
    "first": 1,
    "1st": 1,
    "second": 2,
    "2nd": 2,
    "third": 3,
    "3rd": 3,
    "fourth": 4,
    "4th": 4,
    "fifth": 5,
    "5th": 5,
    "sixth": 6,
    "6th": 6,
}

# words that open a ranking phrase: after a room word they end the room mention ("in the office
# furthest to the right"), where a noun would make the room a modifier ("the kitchen counter")
RANK_STARTS = {*SUPERLATIVES, *COMPARATIVES, *ORDINALS, *(k[0] for k in TWO_WORD if k[0] not in SIDE_WORDS)}

NUMBERS = {"two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7, "eight": 8, "both": 2, "pair": 2}

NUMBERS |= {str(n): n for n in range(2, 21)}

# the side an ordinal counts from / a positional adjective names -> (quantity, order)
SIDES: dict[str, tuple[RankQuantity, Order]] = {
    "left": ("lateral", "min"),
    "right": ("lateral", "max"),
    "top": ("top", "max"),
    "bottom": ("bottom", "min"),
    "front": ("depth", "min"),
    "back": ("depth", "max"),
    "rear": ("depth", "max"),
}

DISTANCE_PREPS = {"to", "from", "of", "by"}

_DETS = NP_DETERMINERS
# a noun phrase opens with one of these (an article, a demonstrative or a possessive): "the desk", "her mug"
NP_OPENERS = NP_DETERMINERS | {"his", "her", "their"}


@dataclass
class RankMatch:
    """A ranking read from a sentence; ``reference`` holds the landmark's tokens (distance only)."""

    form: RankForm
    quantity: RankQuantity
    order: Order
    word: str
    index: int = 1
    group: int | None = None
    reference: list[str] = field(default_factory=list)


# ---------------------------------------------------------------- tokens and sentences
_CONTRACTIONS = [
    (r"\bcan['’]t\b", "can not"),
    (r"\bwon['’]t\b", "will not"),
    (r"n['’]t\b", " not"),
    (r"\b(where|what|who|how)['’]d\b", r"\1 did"),  # "where'd the lamp go": a past question
    (r"['’](s|ve)\s+got\b", " has"),  # "it's got a green cushion": it has one
    (r"['’](s|m|re|ll|ve|d)\b", ""),
]


def expand_contractions(text: str) -> str:
    """ "isn't" -> "is not", "can't" -> "can not", "I'm" -> "I", "it's" -> "it" (lower-cased)."""
    text = text.lower()
    for pattern, repl in _CONTRACTIONS:
        text = re.sub(pattern, repl, text)
    return text


# a comma before a subject pronoun and its verb ends a sentence (a comma splice: "a grey chair
# facing the desk, it is the one furthest from the bed"), so the next clause is not a landmark's words
SPLICE_SUBJECTS = frozenset({"it", "this", "they"})

# ("it's the chair" is tokenized "it the chair": an article after the pronoun is its verb dropped)
SPLICE_VERBS = frozenset({"is", "s", "was", "are", "were", "has", "sits", "stands", "should", "might", "may", "will"})

SPLICE_VERBS |= {"the", "a", "an"}
# ... and the speaker saying what they want: "three pillows on the couch, i want the middle one"
SPLICE_SUBJECTS |= {"i", "we"}
SPLICE_VERBS |= {"want", "need", "think", "guess", "am", "m", "would", "d", "believe"}  # not "i mean": a repair


# a first clause that says where the speaker stands: the comma after it is no splice
SPLICE_STANCES = frozenset({"facing", "if", "when", "while", "looking", "standing", "as", "from"})


def split_sentences(tokens: list[str]) -> list[list[str]]:
    """Token lists between sentence marks (the tokenizer turns . ? ! ; into "."), and at a comma
    splice (``SPLICE_SUBJECTS``)."""
    out: list[list[str]] = [[]]
    for k, t in enumerate(tokens):
        stance = out[-1][:1] and out[-1][0] in SPLICE_STANCES  # "facing the tv, it's the armchair on the right"
        splice = t == "," and not stance and tokens[k + 1 : k + 2] and tokens[k + 1] in SPLICE_SUBJECTS
        if splice and tokens[k + 2 : k + 3] and tokens[k + 2] in SPLICE_VERBS:
            t = "."
        if t == ".":
            if out[-1]:
                out.append([])
        else:
            out[-1].append(t)
    return [s for s in out if s]
