"""The parser's closed word sets: wrappers, fillers, pronouns, relation phrases and the boundaries
that cut a sentence (``READER_WORDS`` are never corrected by the reader's pre-pass)."""

from __future__ import annotations

from finder.language import lexicon as L
from finder.plan import grammar as G
from finder.plan import objecthood as O

DETERMINERS = L.DETERMINERS

FILLERS = {
    "that",
    "which",
    "who",
    "is",
    "are",
    "was",
    "were",
    "be",
    "being",
    "sits",
    "sit",
    "sitting",
    "lies",
    "lying",
    "placed",
    "located",
    "standing",
    "stands",
    "hanging",
    "hangs",
    "kept",
    "stored",
    "found",
    "seen",
    "positioned",
    "resting",
    "rests",
    "put",
    "set",
    "just",
    "directly",
    "somewhere",
    "anywhere",  # "a plant anywhere near the window": a hedge on the place, no detail of the plant
    "there",
    "here",
    "please",
    "colored",
    "coloured",
    "s",
    "thing",
    "item",
    "object",
    "right",
    "exactly",
    "immediately",
    "currently",
    "usually",
    "still",  # adverbs of time and focus: "do we still have the vase", "is the laptop still on the desk"
    "always",
    "ever",
    "often",
    "already",
    "really",
    "normally",
    "now",
    "again",
    "also",
    "too",
    "back",
    "pushed",
    "leaning",
    "tucked",
    "sat",
    "does",
    "do",
    "did",
    "lie",
    "lay",
    "stand",
    "hang",
    "rest",
    "belong",
    "belongs",
    "should",  # "It should be in the cabinet."
    "must",
    "might",
    "may",
    "probably",
    "maybe",
    "pulled",  # "the chair pulled out from the table"
    "out",
    "up",  # "up against the wall"
}

LEAD = {
    "find",
    "locate",
    "show",
    "me",
    "where",
    "is",
    "are",
    "can",
    "could",
    "would",
    "you",
    "please",
    "i",
    "im",
    "am",
    "looking",
    "look",
    "for",
    "at",
    "get",
    "bring",
    "point",
    "to",
    "identify",
    "search",
    "spot",
    "see",
    "what",
    "which",
    "color",
    "colour",
    "there",
    "do",
    "does",
    "we",
    "let",
    "us",
    "lets",
    "go",
    "grab",
    "fetch",
    "pick",
    "up",
    "want",
    "need",
    "help",
    "tell",
    "how",
    "many",
    "navigate",
    "walk",
    "the",
    "a",
    "an",
    "now",
    "then",
    "and",
    "hey",
    "ok",
    "okay",
}

PRONOUNS = {"it", "that", "this", "one", "them", "they", "itself", "thing", "object"}

CLAUSE_SUBJECTS = L.SUBJECT_PRONOUNS  # one after a noun starts a relative clause without "that"

DEMONSTRATIVES = frozenset({"that", "this", "these", "those"})

LIGHT_NOUNS = O.LIGHT_NOUNS  # nouns that name no kind of object

SAME = {"same"}

OTHER = {"another", "other", "different", "second"}

QUANTITY = {
    "pair",
    "set",
    "stack",
    "pile",
    "bunch",
    "couple",
    "piece",
    "lot",
    "lots",
    "load",
    "loads",
    "heap",
    "heaps",
    "handful",
}

ROOM_PREPS = {"in", "inside", "within", "of", "from", "at", "into"}

LEAD |= {"did", "put", "leave", "place", "placed", "kept", "keep", "wonder", "know", "kindly", "try", "trying", "able"}

LEAD |= {"misplaced", "lost", "seen", "has", "have", "anyone", "someone", "somebody", "m", "d", "describe", "this"}

LEAD |= {"check", "whether", "if", "verify"}  # "can you check whether my keys are on the table"

LEAD |= {"choose", "select"}  # "there are two doors. choose the one next to the fridge"

NEGATORS = {"not", "never", "no"}

_AUXILIARIES = frozenset({"is", "are", "was", "were", "s", "do", "does", "did", "has", "have", "had"})

NOUN_TERMINATORS = {"for", "to", "because", "since", "so", "if", "when", "while", "than", "as", "but", "though"}
NOUN_TERMINATORS |= {"after", "before", "past"}  # "the door after the fridge": a sequence no stage measures

PART_NOUNS = {"end", "side", "edge", "middle", "center", "centre", "foot", "head", "part", "top", "bottom", "front"}

NUMBER_WORDS = {k: v for k, v in G.NUMBERS.items() if k not in {"both", "pair"}}

_REL_KEYS = sorted(((tuple(k.split()), v) for k, v in L.RELATIONS.items()), key=lambda kv: -len(kv[0]))

_REL_FIRST = {k[0] for k, _ in _REL_KEYS}

BOUNDARY = _REL_FIRST | {"and", "or", ",", "that", "which", "where", "upstairs", "downstairs", "please", "who", "but"}

BOUNDARY |= {"not", "is", "are", "was", "while", "whereas"}

_ATTRIBUTE_WORDS = set(L.COLORS) | set(L.SIZES) | set(L.MATERIALS)

_DEGREE = frozenset({"very", "quite", "really", "fairly", "pretty", "rather", "too", "so"})  # "that is very big"

_MODIFIERS = set(L.COLORS) | set(L.SIZES) | set(L.MATERIALS) | PRONOUNS | L.STATES | NEGATORS

# words that open a reduced relative clause right after a noun ("the towel my mum hung", "the
# pillow the cat sleeps on", "the bottle someone left", "the mug I use")
RELATIVES = frozenset({"that", "which", "who", "whom", "whose"})

# the parser's own words: never "corrected" by the reader's pre-pass, and words it may correct to
READER_WORDS = G.GRAMMAR_WORDS | LEAD | FILLERS | PRONOUNS | OTHER | QUANTITY | ROOM_PREPS | NOUN_TERMINATORS | BOUNDARY

CONTENT_WORDS = G.RANK_STARTS | G.SIDE_WORDS | set(G.SIDES) | set(G.NUMBERS) | NEGATORS | PART_NOUNS | OTHER | SAME

PLACE_STARTS = frozenset(w.split()[0] for w in L.RELATIONS)  # "or the one by the bed": a place
