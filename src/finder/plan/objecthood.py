"""Whether a noun phrase names an object: the check on a target's head (issue 26).

The target of a search is always a noun phrase that names a thing in the scene, never the words
a reader could not place (a verb phrase, a filler, "thanks a lot"). ``not_an_object`` says why a
head is none, or None when it is one:

- a vocabulary category, or a word the lexicon reads as one (``lexicon.resolve_noun``), is one;
- a light noun ("the small item", "that stuff on the table": ``LIGHT_NOUNS``) names no kind of
  object; its description says nothing of what to look for;
- a room word ("the cellar"), a word of the room's structure ("the floor", "the wall") or a
  storey word ("upstairs") is a place, not an object;
- any other head is one where WordNet reads it as a concrete thing (``concrete``: its first sense
  in a lexicographer file of things: artifact, food, plant, animal, natural object, substance,
  person; or one of its first three senses a thing other than a person), or, in noun position
  after a determiner ("my phne", "the roomba", "which flora"), where WordNet does not know it,
  reads it as anything but an abstraction (an act, an attribute, a quantity, a time: "a look",
  "a lot", "a moment" are no objects; "the letter", "a gift" are), or a modifier before it is
  a thing ("the picture fame"); a head WordNet knows only as an adjective is none ("the odd
  one out"), nor a closed-class word ("the others").

Without the WordNet data, an unknown head in noun position is one and any other is not.

``clause_remnant`` says when a query's final target is what is left of a clause: a name holding
a personal pronoun ("you coffee"), or a head WordNet knows only as a verb ("you bought").

``part_of`` says whether a noun names a part of the target ("the nightstand with drawers", "it has
two doors"): a detail no stage measures, noted rather than searched for as a landmark.

``no_landmark`` says why a landmark's head names no object either (a time: "this morning"; an
abstraction: "by any chance"; a pronoun or modal; a bare word WordNet knows as no noun), and
``colour_compound`` whether a colour word and its head are one name ("the light bulb": no colour).
"""

from __future__ import annotations

import re

from finder.language import chat as C
from finder.language import floors as F
from finder.language import lexicon as L
from finder.language import vocab as V
from finder.language.wordnet import ABSTRACT_LEXFILES, THING_LEXFILES, WordNet, abstract_noun, get_wordnet
from finder.plan.rooms import room_kind

# WordNet lexicographer files (lexnames) of concrete things: 05 animal, 06 artifact, 13 food,
# 17 natural object, 20 plant, 27 substance; 18 person only as the first sense
THINGS = THING_LEXFILES
PERSON = 18
ABSTRACT = ABSTRACT_LEXFILES  # abstractions (``finder.language.wordnet``)
DETERMINERS = L.DETERMINERS | L.NP_DETERMINERS
# indefinite pronouns: they stand where a noun would, and name nothing ("I need something")
INDEFINITES = frozenset(f"{q}{w}" for q in ("some", "any", "every", "no") for w in ("thing", "one", "body"))
INDEFINITES |= {"whatever", "whatsoever"}  # "whatever is on top of the fridge": not the fridge
# light nouns: a head that names no kind of object ("the small item", "that stuff on the table")
LIGHT_NOUNS = frozenset({"thing", "object", "item", "stuff", "things", "objects", "items", "article", "articles"})
LIGHT_NOUN = "a light noun that names no kind of object"
# personal pronouns: a name holding one is the rest of a clause ("the thing you bought")
PERSONAL = L.SUBJECT_PRONOUNS | {"me", "him", "us", "them"}


def verb_only(word: str) -> bool:
    """Whether WordNet knows ``word`` as a form of a verb and not as a noun ("bought", "hung")."""
    wn = get_wordnet()
    return wn is not None and not wn.is_noun(word) and bool(wn.verb_bases(word))


def adjective_only(word: str) -> bool:
    """Whether WordNet knows ``word`` as an adjective and not as a noun ("woven", "ornate")."""
    wn = get_wordnet()
    return wn is not None and wn.is_adjective(word) and not wn.is_noun(word)


def participle(word: str) -> bool:
    """Whether ``word`` is a form of a verb WordNet knows no noun of (``verb_only``), or a past
    form of one that names no thing ("left" of leave; not "lamp", a base form or an -ing form):
    said after a noun, a reduced relative clause ("the keys left on the counter"), no part of its
    name."""
    wn = get_wordnet()
    if verb_only(word):
        return True
    if wn is None or word.endswith(("ing", "s")):  # "the kids were playing", "trash barrels": no past form
        return False
    bases = wn.verb_bases(word)
    return bool(bases) and word not in bases and not concrete(word)


def lexfiles(wn: WordNet, word: str) -> list[int]:
    """The lexicographer files of ``word``'s noun senses, in WordNet order (plurals read)."""
    return [wn.synset(o).lexfile for o in wn.senses(word).offsets]


def concrete(word: str) -> bool | None:
    """Whether WordNet reads ``word`` as a concrete thing (see the module docstring); None when
    WordNet lacks the word or its data."""
    wn = get_wordnet()
    files = lexfiles(wn, word) if wn is not None else []
    if not files:
        return None
    return files[0] in THINGS | {PERSON} or any(f in THINGS for f in files[:3])


abstract = abstract_noun  # whether WordNet's first reading is an abstraction ("look", "lot", "moment")
TIME = 28  # noun.time: "morning", "yesterday", "tonight"


def time_word(name: str) -> bool:
    """Whether the head of ``name`` is, in WordNet's first reading, a time ("this morning",
    "yesterday", "earlier today"): never an object or a place, so never a landmark either."""
    words = V.normalize(name).split()
    wn = get_wordnet()
    if not words or wn is None or V.canonical(name):
        return False
    files = lexfiles(wn, words[-1])
    return bool(files) and files[0] == TIME


def place_word(name: str) -> str | None:
    """ "a room" / "a part of the room" / "a floor" when ``name`` names a place, not an object."""
    words = V.normalize(name).split()
    if not words:
        return "no words"
    if room_kind(name) or room_kind(words[-1]):
        return "a room"
    if words[-1] in L.STRUCTURES:
        return "a part of the room"
    if words[-1] in F.FLOOR_WORDS or words[-1] in F.FLOOR_NOUNS:
        return "a floor"
    return None


# what WordNet files a dwelling under ("house", "apartment", "home"): the whole recording
DWELLING_LEMMAS = frozenset({"dwelling", "abode", "housing", "lodging"})


def dwelling(word: str) -> bool:
    """Whether WordNet's first reading of ``word`` is a dwelling ("anywhere in the house", "in the
    apartment", "at home"): the whole recording, no object in it and no room of it."""
    wn = get_wordnet()
    senses = wn.senses(word).offsets if wn is not None else ()
    if wn is None or not senses:
        return False
    first = senses[0]
    return any(DWELLING_LEMMAS & set(wn.synset(o).lemmas) for o in {first, *wn.ancestors(first)})


def placeholder(word: str) -> bool:
    """Whether WordNet reads ``word`` only as a word for a thing whose name is not known
    ("whatchamacallit", "doohickey", "thingamajig": "something unspecified whose name is either
    forgotten or not known"): a light noun, naming no kind of object. A word with another
    reading too ("gizmo", "widget": a device) names a thing."""
    wn = get_wordnet()
    senses = wn.senses(word).offsets if wn is not None else ()
    return bool(senses) and all("whose name is" in wn.synset(o).gloss for o in senses)  # type: ignore[union-attr]


def not_an_object(
    name: str, *, known: bool = False, resolved: bool = False, after_determiner: bool = False
) -> str | None:
    """Why the head ``name`` names no object, or None when it names one (module docstring).
    ``known``: a vocabulary category; ``resolved``: the lexicon read it as one;
    ``after_determiner``: the phrase has a determiner before its head ("my phne")."""
    place = place_word(name)
    if place is not None and not (known and V.canonical(name) and not room_kind(name)):
        return place
    if known or resolved or V.canonical(name):
        return None
    *modifiers, head = V.normalize(name).split()
    if head in INDEFINITES:
        return "a pronoun that names nothing"
    if head in LIGHT_NOUNS or placeholder(head):
        return LIGHT_NOUN
    if head in C.FUNCTION_WORDS | C.OTHER_WORDS:  # "the others": a pronoun
        return "a function word that names nothing"
    reading = concrete(head)
    if reading:
        return None
    wn = get_wordnet()
    if reading is None and wn is not None and wn.is_adjective(head):  # "the odd one out"
        return "an adjective, no noun (WordNet)"
    if after_determiner and (reading is None or not abstract(head) or any(concrete(w) for w in modifiers)):
        return None  # "my phne", "the letter", "the picture fame": a compound of a thing
    if reading is None:
        return UNKNOWN_WORD
    return ABSTRACTION if abstract(head) else "not a thing"


UNKNOWN_WORD = "not a word WordNet knows, and not after a determiner"
ABSTRACTION = "not a thing (WordNet reads it as an abstraction)"
# the objections a description can outweigh: a noun said as a thing ("the lowest lam", "the phon
# on the bed": the subject of a spatial relation or a ranking is a thing, whatever WordNet reads)
WEAK = frozenset({UNKNOWN_WORD, ABSTRACTION})


def clause_remnant(name: str, text: str = "") -> str | None:
    """Why a target ``name`` is what is left of a clause, not a noun phrase, or None: it holds a
    personal pronoun ("you coffee" of "the thing you put coffee in") or its head is a word WordNet
    knows only as a verb ("you bought", "mum hung"), unless a determiner says it is a noun ("my
    kindle"). Checked on the query's final target (a later
    sentence's subject, "it's a bit scratched", keeps its own reading). ``text``: the words the
    name was read from, as said ("the scissors": a noun, though "scissor" is only a verb)."""
    words = V.normalize(name).split()
    if V.canonical(name) or not words:
        return None
    if PERSONAL & set(words):
        return "a clause with a personal pronoun, not a noun phrase"
    head = words[-1]
    told = (text or name).lower().split()
    said = [w for w in told if head in (w, V.singular_phrase(w))] or [head]
    at = [k for k, w in enumerate(told) if w in said]
    if at and at[-1] > 0 and told[at[-1] - 1] in DETERMINERS:  # "my kindle": in noun position, a name
        return None
    if concrete(head) is None and all(verb_only(w) for w in said):
        return "a verb, not a noun"
    return None


def part_of(part: str, whole: str) -> bool:
    """Whether ``part`` (a noun) names a part of ``whole`` (the target's category or words):
    WordNet has a sense of ``part`` that is a part of a sense of ``whole``, of a more general or
    more specific word for it ("leg" of a table, "arm" of an armchair, so of a chair), or of a
    word right beside it (a "drawer" of a desk, so of a table: both furniture), or ``whole``'s
    definition names it ("wardrobe: ... has a door", "teapot: usually has a spout")."""
    wn = get_wordnet()
    if wn is None:
        return False
    word = (V.normalize(part).split() or [""])[-1]
    wholes = [o for w in _whole_words(whole) for o in wn.senses(w).offsets[:3]]
    if meronym_of(part, whole):
        return True
    forms = {word, *wn.base_forms(word)}
    return any(forms & set(re.findall(r"[a-z]+", wn.synset(w).gloss.lower())) for w in wholes)


PART_SENSES = 4  # senses of a part word tried: "arm" of a chair is WordNet's fourth reading of "arm"


def meronym_of(part: str, whole: str) -> bool:
    """Whether WordNet itself files a sense of ``part`` as a part of ``whole`` (``part_of``'s
    first test, without its reading of definitions): "handle" of a mug, "rim" of a cup."""
    wn = get_wordnet()
    if wn is None:
        return False
    word = (V.normalize(part).split() or [""])[-1]
    parts = [o for b in wn.base_forms(word) for o in wn.senses(b).offsets[:PART_SENSES]]  # "drawers": drawer too
    wholes = [o for w in _whole_words(whole) for o in wn.senses(w).offsets[:3]]
    if not parts or not wholes:
        return False
    family = {o for w in wholes for o in (w, *wn.ancestors(w, depth=2))}
    holonyms = {h for o in parts for h in wn.synset(o).part_holonyms}
    holonyms |= {h2 for h in holonyms for h2 in wn.synset(h).part_holonyms}  # headboard, bedstead, bed
    for h in holonyms:  # "arm" of an armchair, so of a chair; a "drawer" of a desk, so of a table
        if h in family or any(w in wn.ancestors(h, depth=3) for w in wholes) or family & set(wn.synset(h).hypernyms):
            return True
    return False


def _whole_words(whole: str) -> list[str]:
    """The WordNet words to read the target ``whole`` by: the phrase (as one lemma), the category's
    phrases and alternatives ("nightstand": "bedside table", "night table"), and their heads."""
    name = V.normalize(whole)
    cat = V.canonical(name)
    c = V.CATEGORIES.get(cat) if cat else None
    phrases = [name, *(c.phrases + c.alternatives if c is not None else ())]
    return list(dict.fromkeys([*phrases, *(p.split()[-1] for p in phrases)]))


def target_check(name: str, query: str) -> str | None:
    """Why a planner's target ``name`` names no object of ``query`` (``not_an_object``), None
    when it does: a category, a word the lexicon reads as one, a concrete WordNet noun, or a
    phrase the query says in noun position ("find my phne": a determiner at most two words
    before it; "grab phne" is not said so in "grab my phne")."""
    words = V.normalize(name).split()
    if not words:
        return "no name"
    said, n = V.normalize(query).split(), len(words)
    starts = [i for i in range(len(said) - n + 1) if said[i : i + n] == words]  # said as one phrase
    after = any(t in DETERMINERS for i in starts for t in said[max(0, i - 2) : i])
    resolved = not place_word(name) and L.resolve_noun(" ".join(words)) is not None
    remnant = None if resolved else clause_remnant(name, query)
    if remnant is not None:
        return remnant
    return not_an_object(" ".join(words), resolved=resolved, after_determiner=after)


def colour_compound(colour: str, word: str) -> bool:
    """Whether a colour word and the head noun after it are one name WordNet knows, spaced or
    joined ("the light bulb", "the black board"), and no vocabulary category is that noun alone
    ("the white mug" keeps its colour; "a black ash bin" is black: "ash" is not its head); "light"
    before any noun that is no category names what gives light ("the light switch")."""
    wn = get_wordnet()
    if wn is None or V.canonical(word) or word in L.COLORS:
        return False
    if colour == "light" and wn.is_noun(word):  # "the light switch", "the light fixture": of light, no shade
        return True
    return any(wn.is_noun(w) for w in (f"{colour} {word}", f"{colour}{word}"))


def no_landmark(name: str, said: list[str], bare: bool = False) -> str | None:
    """Why an unknown landmark head names no object, or None: a function word or pronoun ("but it
    could be"), a word WordNet knows as no noun said with no determiner (``bare``: "on
    earlier"), a time ("this morning", "yesterday"), or an abstraction in WordNet's reading of
    the head as named and as said ("by any chance", "out of the way", "in the sunlight"; "the
    steps" are things, though "step" is first an act)."""
    head = name.split()[-1]
    if head in C.FUNCTION_WORDS or head in PERSONAL:  # "but it could be on ...", "show me the one"
        return "no object named there"
    if head in LIGHT_NOUNS:  # "the table with the most stuff on it": no kind of object
        return "a light noun that names no kind of object"
    wn = get_wordnet()
    files = lexfiles(wn, V.singular(head)) if wn is not None else []
    if files and all(f == PERSON for f in files) and not V.canonical(head):  # "my brother moved it"
        return "a person, no object"
    if bare and wn is not None and not wn.is_noun(head) and not V.canonical(head):
        return "no object named there"  # "the chair I was sitting on earlier": no noun, no determiner
    if time_word(name):
        return "a time, no object"
    if abstract(head) and not concrete(head) and not any(concrete(w) for w in said):
        return f"no object: WordNet reads {head!r} as an abstraction"
    return None
