"""Objects named by their use: "something to light the room with", "where the dirty plates go",
"a place to hang my jacket" (issue 26, deliverable 3).

A *purpose phrase* is a light noun in the target slot ("something", "anything", "somewhere", "a
place", "a spot", "a thing", "stuff") followed by what it is for: an infinitive ("to sit on"), a
"for" phrase ("for brewing tea"), a relative clause ("that keeps food cold", "where I can sit",
"I can sit on"); or a "where" clause with a verb of putting or going ("where the dirty plates
go", "where should I put my shoes"); or a question about a use ("what can I wipe my hands on",
"where could we take a long soak": "what" / "where", a modal of ability or advice, a person, a
verb that is no verb of finding, leaving or having; "where did I put my keys" asks for an object;
"what keeps food cold", "what switches the tv over": "what" and a verb in the third person with
its object ask for the thing that does it, "what sits on the desk" asks for an object by its place).
"the thing that keeps food cold" is one too, "the thing that sits on the desk" (a verb of position)
and "something to the left of the sofa" (a determiner after "to") are not. ``find_purpose``
finds one at the start of a sentence's tokens (after wrapper words like "find", "I need").

The categories that serve it come from a resource, not a hand list: each vocabulary category is
described by the WordNet glosses and usage examples of the senses it maps to
(``finder.language.senses`` decides which senses are the category's: the bed's "a piece of
furniture that provides a place to sleep; 'he sat on the edge of the bed'"), prefixed by the
category's name. The phrase is scored against every description with the shared text
similarity (``finder.language.textsim``): MiniLM's cosine where it loads, else the lexical
measure applied word by word (each content word of the phrase against its best word of the
description, stemmed: "wiping" ~ "wipe"). A category serves when its best description scores at
least the backend's threshold and within the margin of the best category; at most
``MAX_SERVING`` serve, best first. With MiniLM a category's score is the mean of its best
description's and of its bare name's (``NAME_WEIGHT``: what the model knows a "tv" or a "desk" is
for, which glosses often omit), except where the name holds a word of the phrase ("night" in
"nightstand" for "a place to spend the night": the name then echoes the word, not the use). A
category the phrase itself names is the served object, not the server ("where the dirty plates
go" is not a plate). When none clears the threshold, the best one is still a *weak* reading if
it clears ``WEAK_FLOORS`` (MiniLM only; noted in the reading); else the parser cuts the phrase
and notes it, never reading its words ("the news") as the object.

Thresholds and margins were calibrated on the even half of tests/support/purpose_cases.py and
reported on the other half (benchmarks/bench_purpose.py prints the sweep and the figures). The
MiniLM margin is 0.08, not the calibration optimum 0.05 (F1 0.70 against 0.72): any category read
may answer, so coverage counts more than precision.

Neutral ground: imports only ``finder.language`` modules (vocab, senses, wordnet, textsim).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from functools import lru_cache

from finder.language import chat as C
from finder.language import lexicon as L
from finder.language import vocab as V
from finder.language.senses import (
    HOUSEHOLD_LEXFILES,
    TOPS_LEXFILE,
    Resolution,
    _category_senses,
    _is_general,
)
from finder.language.wordnet import WordNet, abstract_noun, get_wordnet

# ---------------------------------------------------------------- detection
LIGHT_WORDS = frozenset({"something", "anything", "somewhere", "someplace", "anywhere", "stuff"})
LIGHT_HEADS = frozenset({"place", "spot", "thing", "surface", "object", "item", "stuff"})
LIGHT_DETS = frozenset({"a", "an", "some", "any"})
DEFINITES = frozenset({"the", "that", "this"})  # "the thing that keeps food cold", "that thing you use to ..."
# words a request may open with before the light noun ("could you find me", "I need", "is there")
LEAD_WORDS = frozenset(
    """find locate show me i im am need needs want looking look for get grab fetch bring is there do
    you have we can could please give us let lets got hey ok okay would like help search where s
    which what a an some any""".split()
)
SUBJECTS = L.SUBJECT_PRONOUNS | {"one", "someone"}
MODALS = frozenset({"can", "could", "might", "would", "should", "may", "will", "to", "do", "does"})
# "where" clauses: a verb of putting, keeping or going makes it a purpose ("where the plates go");
# "where the mug is" stays an object query; "where do I leave my shoes" asks for a use, "where did I
# leave my keys" (a past question, ``PAST_AUXILIARIES``) for an object
WHERE_VERBS = frozenset(
    """go goes belong belongs put keep kept store stored hang hung sit sleep lie wash dry cook eat
    throw thrown dump live lives leave""".split()
)
COPULAS = frozenset({"is", "are", "was", "were", "s"})
SCOPE_PREPS = frozenset({"in", "inside", "on", "at"})
FLOOR_WORDS = frozenset({"upstairs", "downstairs"})
LANDMARK_PREPS = frozenset({"near", "next", "beside", "by", "under", "behind", "above", "below", "against", "opposite"})


@dataclass(frozen=True)
class PurposeSpan:
    """Where a purpose phrase lies in a sentence's tokens: ``tokens[start:end]`` is the light noun
    and its clause (``start`` includes a determiner: "a place"); ``text`` those words."""

    start: int
    end: int
    text: str
    clause: str  # the clause alone ("to light the room with", "where the dirty plates go")
    modifiers: tuple[str, ...] = ()  # adjectives after the light noun ("something soft to sit on"), not in ``text``
    place: tuple[str, ...] = ()  # a place said between the light noun and its clause ("in front of the couch")


def _scope_at(tok: list[str], j: int) -> bool:
    """Whether a room or floor scope starts at ``tok[j]`` ("in the kitchen", "upstairs")."""
    if tok[j] in FLOOR_WORDS:
        return True
    if tok[j] not in SCOPE_PREPS:
        return False
    rest = tok[j + 1 : j + 4]
    if rest[:1] and rest[0] in {"the", "a", "my", "our"}:
        rest = rest[1:]
    if tok[j] == "on" and "floor" in rest:
        return True
    return any(V.room_type(" ".join(rest[:n])) for n in (1, 2) if len(rest) >= n)


def _landmark_at(tok: list[str], j: int) -> bool:
    """Whether a landmark of the target starts at ``tok[j]``: a spatial preposition, a
    determiner and a known category ("near the window"; "to sit on" goes on)."""
    if tok[j] not in LANDMARK_PREPS:
        return False
    k = j + 2 if tok[j] == "next" and tok[j + 1 : j + 2] == ["to"] else j + 1
    if tok[k : k + 1] not in (["the"], ["a"], ["an"]):
        return False
    return any(V.canonical(" ".join(tok[k + 1 : k + 1 + n])) for n in (1, 2, 3))


def _clause_end(tok: list[str], j: int) -> int:
    """The end of a clause starting at ``j``: a comma, a room / floor scope or a landmark ends it."""
    for k in range(j, len(tok)):
        if tok[k] == "," or (k > j and (_scope_at(tok, k) or _landmark_at(tok, k))):
            return k
    return len(tok)


def _marker(tok: list[str], j: int) -> bool:
    """Whether ``tok[j:]`` opens a purpose clause: "to V", "for ...", "that / which ...",
    "where ...", "used to / for", "I can V" / "I use to V"."""
    if j >= len(tok):
        return False
    t = tok[j]
    nxt = tok[j + 1] if j + 1 < len(tok) else ""
    if t in {"that", "which"}:  # "something that keeps food cold"; "something that is red" is no use
        return bool(nxt) and nxt not in COPULAS
    if t == "to" and nxt in L.DETERMINERS:  # "something to the left of the sofa": a place, no use
        return False
    if t in {"to", "for", "where"}:
        return bool(nxt)
    if t == "used":
        return nxt in {"to", "for"}
    if t in GENERIC_SUBJECTS and _generic_verb(nxt):  # "something you put coffee in"
        return True
    return t in SUBJECTS and nxt in MODALS - {"to", "do", "does"} | {"use"}  # "I can sit on", "I use to"


GENERIC_SUBJECTS = frozenset({"you", "one", "people"})  # a use said of anyone, not of one event


def _generic_verb(word: str) -> bool:
    """Whether ``word`` reads as a verb in the present ("put", "keep", "hang"; WordNet's verbs):
    "the thing you put coffee in" is a use, "something you left here" (a verb of finding or
    leaving) or "the thing you bought" (a past form only) is an object by an event."""
    wn = get_wordnet()
    bases = wn.verb_bases(word) if wn is not None else []
    if not bases or word in FINDING_VERBS | COPULAS:
        return False
    return word in bases or word.endswith("s")  # the base or the third person: no past form


CLAUSE_BREAKS = frozenset({"and", ","})  # a purpose may follow an errand or a situation


def _lead_ok(tok: list[str], i: int) -> bool:
    """Whether only wrapper words come before ``tok[i]`` (after an errand's "and": "go to the
    kitchen and find something to ...", or a situation and its comma: "my hands are wet, anything
    to dry them?")."""
    head = tok[:i]
    after = max((k + 1 for k, t in enumerate(head) if t in CLAUSE_BREAKS), default=0)
    return all(t in LEAD_WORDS for t in head[after:])


# a question asking what serves ("what can I sit on", "where could we take a long soak"): a
# modal of ability or advice and a person, then a verb that is no verb of finding or leaving
QUESTION_MODALS = frozenset({"can", "could", "should", "might", "may", "would", "do"})
PERSONS = frozenset({"i", "we", "you", "one"})
FINDING_VERBS = frozenset(
    """find see locate get spot look search buy grab fetch leave left lose lost check view have has
    got""".split()
)
PAST_AUXILIARIES = frozenset({"did", "had", "have", "has"})
QUESTION_WORDS = frozenset({"what", "where", "how"})
_HEADS = [[h] for h in sorted(LIGHT_HEADS)]
# "the thing that sits on the desk" names an object by its place, not its use
POSITION_VERBS = frozenset({"sits", "stands", "lies", "hangs", "rests", "sat", "stood", "lay", "hung"})


def _question(tok: list[str], i: int) -> PurposeSpan | None:
    """ "what can I sit on", "where can I take a long soak", "how can I tell the time": the
    whole question is the purpose ("how" asks for the means: an instrument)."""
    if tok[i] not in QUESTION_WORDS:
        return None
    if tok[i] == "what" and _agent_verb(tok, i + 1):  # "what keeps food cold": the thing that does it
        end = _clause_end(tok, i + 1)
        return PurposeSpan(i, end, " ".join(tok[i:end]), " ".join(tok[i + 1 : end]))
    if len(tok) < i + 4:
        return None
    modal, person, verb = tok[i + 1 : i + 4]
    if modal not in QUESTION_MODALS or person not in PERSONS or verb in COPULAS:
        return None
    # "what can I see", "how can I find the remote": a verb of finding asks for an object, unless
    # "how" / "where" asks the means of a clause ("how / where can I check what time it is") or what is to be seen
    # is no object ("where can I see my reflection", "where can I check the time")
    end = _clause_end(tok, i + 1)
    if verb in FINDING_VERBS and not (
        (tok[i] in {"how", "where"} and tok[i + 4 : i + 5] and tok[i + 4] in QUESTION_WORDS | {"if", "whether"})
        or _abstract_object(tok[i + 4 : end])
    ):
        return None
    text = " ".join(tok[i:end])
    return PurposeSpan(i, end, text, " ".join(tok[i + 3 : end]))


def _agent_verb(tok: list[str], j: int) -> bool:
    """Whether ``tok[j]`` is a verb in the third person with an object after it, as in "what
    switches the tv over" or "what keeps food cold" (the question asks for the thing that does
    it); not a plural noun ("what lights are on": a copula follows, "what lamps": a category),
    a verb of position ("what sits on the desk" asks for an object by its place) or of having."""
    word, nxt = tok[j] if j < len(tok) else "", tok[j + 1] if j + 1 < len(tok) else ""
    if not word.endswith("s") or word in POSITION_VERBS | PAST_AUXILIARIES | {"does", "is", "was"}:
        return False
    if not nxt or nxt in COPULAS | MODALS | PAST_AUXILIARIES | {"did", "does", "do"} or V.canonical(word):
        return False
    return _generic_verb(word)


def _abstract_object(words: list[str]) -> bool:
    """Whether a verb's object is one noun (after a determiner) that WordNet reads first as an
    abstraction and no category names: "my reflection", "the time", "some light"; not "the
    mug", "my keys", nor a compound or a described noun ("the wax light", "the entertainment
    unit", "the sink in a corner"), which the reader resolves as an object."""
    rest = [w for w in words if w.isalpha()]
    if rest and rest[0] in L.DETERMINERS | L.NP_DETERMINERS:
        rest = rest[1:]
    return len(rest) == 1 and not V.canonical(rest[0]) and abstract_noun(rest[0])


def general_head(word: str) -> bool:
    """A noun too general to be one category ("furniture", "a device", "a container": WordNet's
    general synsets), which a purpose clause after it narrows as "a thing" would be: "some
    furniture to sit on"."""
    return word.isalpha() and not V.canonical(word) and _is_general(get_wordnet(), word)


MAX_MODIFIERS = 2  # adjectives between a light noun and its clause ("something soft and warm to ...")


def _after_adjectives(tok: list[str], j: int) -> int:
    """Where the words after a light noun stop being adjectives (a colour, size, material or
    state of the lexicon, or an adjective WordNet knows and no category names: "soft", "comfy",
    "clean"; or "else"), at most ``MAX_MODIFIERS`` of them; ``j`` when there is none."""
    wn = get_wordnet()
    k = j
    while k < len(tok) and k - j < MAX_MODIFIERS:
        w = tok[k]
        said = w in L.COLORS or w in L.SIZES or w in L.MATERIALS or w in L.STATES or w == "else"
        wordnet = wn is not None and wn.is_adjective(w) and w not in C.FUNCTION_WORDS  # not "i" (a numeral)
        if not (said or (wordnet and not V.canonical(w))) or w in LIGHT_HEADS:  # "surface": an adjective too
            break
        k += 1
    return k


def find_purpose(tok: list[str]) -> PurposeSpan | None:
    """The purpose phrase opening a sentence's tokens (see module docstring), or None."""
    for i, t in enumerate(tok):
        if t in QUESTION_WORDS and _lead_ok(tok, i):
            span = (_where_clause(tok, i) if t == "where" else None) or _question(tok, i)
            if span is not None:
                return span
        definite = t in LIGHT_HEADS and i > 0 and tok[i - 1] in DEFINITES  # "the thing", "that thing"
        the_head = (
            definite
            and (
                tok[i + 1 : i + 2] in (["that"], ["which"])
                or (
                    _marker(tok, i + 1)
                    and (
                        tok[i + 1] in GENERIC_SUBJECTS | {"for", "to", "used"}  # "the thing for boiling water"
                        or tok[i + 2 : i + 3] == ["use"]  # "that thing I use to boil water"
                    )
                )
            )
        )
        if the_head and tok[i + 2 : i + 3] and tok[i + 2] in POSITION_VERBS:
            the_head = False  # "the thing that sits on the desk": a place, not a use
        if the_head and tok[i + 1] in ("that", "which") and _describing(tok, i + 2):
            the_head = False  # "the thing that's red", "the thing that is big": a description, not a use
        head = t in LIGHT_HEADS or general_head(t)
        start = i - 1 if head and i and (tok[i - 1] in LIGHT_DETS or the_head) else i
        if head and start == i:  # "a good spot to read", "a comfy place to sit"
            start = _det_before(tok, i)
        light = t in LIGHT_WORDS or (head and start < i)
        j = _after_adjectives(tok, i + 1) if light else i + 1  # "something soft to sit on"
        w = _after_phrase(tok, j, {"with"}) if light else j  # "something with two straps to haul my gear"
        p = _after_phrase(tok, w, PLACE_PREPS) if light else w  # "a low surface in front of the couch to ..."
        if light and _lead_ok(tok, start) and _marker(tok, p):
            end = _clause_end(tok, p)
            said = [tok[start], *tok[i : i + 1], *tok[j:end]] if start < i else [*tok[i : i + 1], *tok[j:end]]
            kept = tuple(w for w in [*tok[start + 1 : i], *tok[i + 1 : j]] if w != "else" and w not in LIGHT_DETS)
            return PurposeSpan(start, end, " ".join(said), " ".join(tok[p:end]), kept, tuple(tok[w:p]))
        if (
            t not in LEAD_WORDS
            and not CLAUSE_BREAKS & set(tok[i:])
            and not (t in DEFINITES and tok[i + 1 : i + 2] in _HEADS)
        ):
            if not _before_light_head(tok, i):
                return None
    return None


MAX_PHRASE_WORDS = 6  # a "with" phrase or a place between a light noun and its clause, at most this long
# a place said of the light noun before its clause ("somewhere by the entrance to hang hats")
PLACE_PREPS = LANDMARK_PREPS | SCOPE_PREPS | {"along", "up", "right", "in", "at", "beside", "front"}


def _after_phrase(tok: list[str], j: int, leads: set[str] | frozenset[str]) -> int:
    """Where a purpose clause starts after a phrase opened by one of ``leads`` on the light noun:
    a "with" phrase ("something with two shoulder straps to haul my gear", "somewhere with
    drawers to put away clothes": part of the scored text, it describes the thing that serves) or
    a place ("a low surface in front of the couch to set my drink on": kept as the target's
    place). The marker must come within ``MAX_PHRASE_WORDS`` words, no comma between; ``j`` when
    there is no such phrase."""
    if j >= len(tok) or tok[j] not in leads:
        return j
    for k in range(j + 2, min(j + 2 + MAX_PHRASE_WORDS, len(tok))):
        if tok[k] in {",", "."}:
            return j
        if tok[k] in {"to", "for", "that", "which"} and _marker(tok, k):
            return k
    return j


def _describing(tok: list[str], k: int) -> bool:
    """Whether the words from ``k`` describe a thing rather than say what it does: a copula, or
    an adjective ("red", "big", "broken": ``_after_adjectives``) first."""
    return k < len(tok) and (tok[k] in COPULAS or _after_adjectives(tok, k) > k)


def _before_light_head(tok: list[str], i: int) -> bool:
    """Whether ``tok[i]`` opens the adjectives of a light noun after its determiner ("good" in "a
    good spot to read"): the search goes on to the noun."""
    ahead = _after_adjectives(tok, i)
    return i < ahead < len(tok) and tok[ahead] in LIGHT_HEADS and _det_before(tok, ahead) < ahead


def _det_before(tok: list[str], i: int) -> int:
    """Where a light noun's determiner stands when adjectives come between them ("a good spot",
    "some quiet place": at most ``MAX_MODIFIERS``); ``i`` when there is none."""
    for k in range(i - 1, max(i - 1 - MAX_MODIFIERS, 0) - 1, -1):
        if tok[k] in LIGHT_DETS and k < i - 1 and _after_adjectives(tok, k + 1) >= i:
            return k
    return i


def _where_clause(tok: list[str], i: int) -> PurposeSpan | None:
    """ "where the dirty plates go", "where do I put my shoes": a verb of putting or going (not
    "where did I put my keys": a past question asks for an object, not for a use)."""
    if i + 1 >= len(tok) or tok[i + 1] in COPULAS | PAST_AUXILIARIES:
        return None
    end = _clause_end(tok, i + 1)
    if not WHERE_VERBS & set(tok[i + 1 : end]):
        return None
    text = " ".join(tok[i:end])
    return PurposeSpan(i, end, text, text)


# ---------------------------------------------------------------- descriptions
MAX_SERVING = 3  # categories a purpose reads as, at most ("a place to lie down": bed, sofa)
# Calibrated on the even half of tests/support/purpose_cases.py (benchmarks/bench_purpose.py)
THRESHOLDS = {"minilm": 0.36, "lexical": 0.26}
MARGINS = {"minilm": 0.08, "lexical": 0.08}
# below the threshold, the best category is still read when it scores this much (a weak reading,
# noted): the words of an unserved purpose ("to watch the news on") are no object to look for.
# The floor is the one below which a category serves nothing in later loops (RETARGET_FLOORS)
WEAK_FLOORS = {"minilm": 0.25}  # none for the lexical measure: its low scores are noise
QUERY_TEMPLATE = "{}"
# MiniLM: a category's score also weighs the phrase against its name alone (the model's own
# knowledge of what a "tv" or a "desk" is for, which glosses often omit: "a piece of furniture
# with a writing surface")
NAME_WEIGHT = 0.5
NAME_TEMPLATE = "{}"
DESCRIPTION_TEMPLATE = "{}: {}"
_FUNCTION_WORDS = frozenset(
    """a an the of for and or in on to with by as at from is are be used that which its it my me i you
    your we our one something anything somewhere someplace anywhere stuff place spot thing surface
    object item where can could should would might do does up down away off into onto out over under
    after before usually especially often etc some any very more than other this these those their
    myself yourself go goes get put how""".split()
)


def _household(lexfile: int) -> bool:
    return lexfile in HOUSEHOLD_LEXFILES or lexfile == TOPS_LEXFILE


SUBSTANCE_LEXFILE = 27  # noun.substance: "tissue paper", a fallback sense only (not glass the material)


def _fallback_senses(wn: WordNet, cat: V.Category) -> list[int]:
    """The first household sense of the category's words (name, phrases, alternatives, aliases),
    else of their head nouns ("bedside table": the table), for a category ``senses`` gives no
    sense of ("nightstand", "tv stand")."""
    words = list(dict.fromkeys((cat.name, *cat.phrases, *cat.alternatives, *cat.aliases)))
    for word in [*words, *dict.fromkeys(w.split()[-1] for w in words)]:
        lexfiles = HOUSEHOLD_LEXFILES | {TOPS_LEXFILE, SUBSTANCE_LEXFILE}
        first = [o for o in wn.senses(word).offsets[:2] if wn.synset(o).lexfile in lexfiles]
        if first:
            return first[:1]
    return []


@lru_cache(maxsize=1)
def descriptions() -> tuple[tuple[str, str], ...]:
    """(category, description) pairs: one per WordNet sense of the category (its gloss and usage
    examples, after the category's name); a category ``senses`` gives no sense of is described
    by a sense of its other words (``_fallback_senses``), else by its name alone. (The glosses of
    the category's kinds one level down were tried as more uses, "hand towel: ... used to dry the
    hands": with MiniLM purpose S@1 on household-v1's forms fell from 69.4 to 65.7.)"""
    wn = get_wordnet()
    by_cat: dict[str, list[int]] = {}
    if wn is not None:
        for offset, cats in sorted(_category_senses(wn).items()):
            if _household(wn.synset(offset).lexfile):
                for c in cats:
                    by_cat.setdefault(c, []).append(offset)
    out: list[tuple[str, str]] = []
    for name, cat in V.CATEGORIES.items():
        offsets = by_cat.get(name, []) or (_fallback_senses(wn, cat) if wn is not None else [])
        glosses = [wn.synset(o).gloss for o in offsets] if wn is not None else []
        out += [(name, DESCRIPTION_TEMPLATE.format(name, g)) for g in glosses] or [(name, name)]
    return tuple(out)


# ---------------------------------------------------------------- scoring
def _stem(word: str) -> str:
    """A crude stem: "wiping" ~ "wipe", "cutting" ~ "cut", "cooks" ~ "cook", "dishes" ~ "dish"."""
    w = word
    for suffix in ("ing", "ed", "es", "s"):
        if w.endswith(suffix) and len(w) > len(suffix) + 2:
            w = w[: -len(suffix)]
            break
    if len(w) > 3 and w[-1] == w[-2] and w[-1] not in "aeiouls":
        w = w[:-1]  # "cutt" -> "cut"
    return w.rstrip("e") if len(w) > 3 else w


def _content(text: str) -> list[str]:
    words = re.findall(r"[a-z]+", text.lower())
    return [_stem(w) for w in words if w not in _FUNCTION_WORDS and len(w) > 1]


# a description's verbs of position in the present say where the category stands, not its use:
# "table lamp: a lamp that sits on a table" is no thing to sit on
_PLACED = frozenset({"sits", "stands", "lies", "hangs", "rests"})


def _described(text: str) -> list[str]:
    """A description's content words (``_content``) without its verbs of position (``_PLACED``)."""
    return _content(" ".join(w for w in re.findall(r"[a-z]+", text.lower()) if w not in _PLACED))


@lru_cache(maxsize=1)
def _idf() -> dict[str, float]:
    """Inverse document frequency of each description word over the categories ("place" or
    "keep" say little; "sleep" or "wipe" much)."""
    docs: dict[str, set[str]] = {}
    for cat, d in descriptions():
        docs.setdefault(cat, set()).update(_described(d))
    n = len(docs)
    df: dict[str, int] = {}
    for words in docs.values():
        for w in words:
            df[w] = df.get(w, 0) + 1
    return {w: math.log((n + 1) / (k + 0.5)) for w, k in df.items()}


def _word_match(w: str, dwords: set[str]) -> float:
    if w in dwords:
        return 1.0
    from finder.language.textsim import lexical_similarity

    best = max((lexical_similarity(w, x) for x in dwords), default=0.0)
    return best if best >= 0.75 else 0.0


def lexical_scores(text: str, descs: list[str]) -> list[float]:
    """Each description's lexical score: the IDF-weighted mean, over the phrase's content words,
    of each word's best match among the description's words (equal stems 1.0, else the lexical
    similarity of the words, ``textsim.lexical_similarity``, counted from 0.75 up)."""
    idf = _idf()
    words = list(dict.fromkeys(_content(text)))
    top = max(idf.values(), default=1.0)
    weights = [idf.get(w, top) for w in words]
    if not words or not sum(weights):
        return [0.0] * len(descs)
    out = []
    for d in descs:
        dwords = set(_described(d))
        out.append(sum(wt * _word_match(w, dwords) for w, wt in zip(words, weights)) / sum(weights))
    return out


def _name_echoes(category: str, said: list[str]) -> bool:
    """Whether the category's name holds a content word of the phrase (stemmed; as a part of a
    word when it has 4 letters or more): "tv" in "tv stand", "night" in "nightstand" for "a place
    to spend the night", "wash" in "washing machine" for "where could I wash my hands". The
    name's similarity to the phrase then measures the shared word, not what the object is for,
    so the category is scored by its descriptions alone."""
    parts = [_stem(part) for part in category.split()]
    return any(w == part or (len(w) >= 4 and w in part) for w in said for part in parts)


def category_scores(text: str, backend: str = "auto") -> tuple[str, list[tuple[float, str]]]:
    """(the similarity's name, [(score, category)] best first): each category's best description."""
    from finder.language.textsim import get_text_similarity

    name, scores = _category_scores(text, get_text_similarity(backend).name)
    return name, list(scores)


@lru_cache(maxsize=256)
def _category_scores(text: str, backend: str) -> tuple[str, tuple[tuple[float, str], ...]]:
    from finder.language.textsim import get_text_similarity

    sim = get_text_similarity(backend)
    pairs = descriptions()
    descs = [d for _, d in pairs]
    if sim.name == "minilm":
        row = sim.matrix([QUERY_TEMPLATE.format(text)], descs)[0].tolist()
    else:
        row = lexical_scores(text, descs)
    best: dict[str, float] = {}
    for (cat, _), s in zip(pairs, row):
        best[cat] = max(best.get(cat, 0.0), float(s))
    if sim.name == "minilm" and NAME_WEIGHT:  # what the model knows of the name itself ("tv": watching)
        names = list(best)
        by_name = sim.matrix([QUERY_TEMPLATE.format(text)], [NAME_TEMPLATE.format(n) for n in names])[0].tolist()
        said = _content(text)
        best = {
            c: best[c] if _name_echoes(c, said) else (1 - NAME_WEIGHT) * best[c] + NAME_WEIGHT * float(s)
            for c, s in zip(names, by_name)
        }
    return sim.name, tuple(sorted(((s, c) for c, s in best.items()), key=lambda sc: (-sc[0], sc[1])))


LIGHT_VERBS = frozenset({"take", "have", "taking", "having"})  # "take a shower": the activity names the server


def _verb_at(words: list[str], k: int) -> bool:
    """Whether ``words[k]`` is the clause's verb, not a noun: after the infinitive's "to" ("to
    brush my teeth": no hairbrush named) or after a modal and a person ("can i brush")."""
    if k and words[k - 1] == "to" and words[k] not in L.DETERMINERS:
        return True
    return k > 1 and words[k - 1] in PERSONS and words[k - 2] in QUESTION_MODALS | MODALS


def named_categories(text: str) -> set[str]:
    """The served objects: categories the phrase names itself ("plates" in "where the plates
    go"; not after a light verb: "somewhere to take a shower" is a shower; never its verb:
    "something to brush my teeth with" names no brush) and their near-synonyms (categories the
    lexicon's alternatives name so: "my coffee cup" is no mug either)."""
    words = V.normalize(text).split()
    spans = [
        " ".join(words[k : k + n])
        for n in (1, 2, 3)
        for k in range(len(words) - n + 1)
        if not (k and words[k - 1] in LIGHT_VERBS)
        and not (k > 1 and words[k - 2] in LIGHT_VERBS)
        and not _verb_at(words, k)
    ]
    named = {c for c in (V.canonical(s) for s in spans) if c}
    said = {V.singular_phrase(s) for s in spans}
    return named | {n for n, c in V.CATEGORIES.items() if said & {V.singular_phrase(p) for p in c.alternatives}}


def serving(
    text: str, backend: str = "auto", threshold: float | None = None, margin: float | None = None
) -> tuple[str, list[tuple[float, str]]]:
    """(the similarity's name, the categories serving the purpose with their scores, best first)."""
    name, scores = category_scores(text, backend)
    thr = THRESHOLDS[name] if threshold is None else threshold
    mar = MARGINS[name] if margin is None else margin
    named = named_categories(text)
    scores = [(s, c) for s, c in scores if c not in named]
    if not scores or scores[0][0] < thr:
        return name, []
    top = scores[0][0]
    return name, [(s, c) for s, c in scores if s >= thr and s >= top - mar][:MAX_SERVING]


def read_purpose(tok: list[str]) -> tuple[list[str], Resolution] | None:
    """A sentence's tokens with its purpose phrase replaced by the best serving category's words,
    and the reading (all serving categories, best first, with their scores in ``source``);
    None when the sentence has no purpose phrase or no category serves it."""
    span = find_purpose(tok)
    if span is None:
        return None
    found = _serving_reading(span.text, "", best_weak=1)
    if found is None:
        return None
    res, cats = found, [found.category, *found.others]
    before = tok[: span.start]
    comma = max((k for k, t in enumerate(before) if t == ","), default=-1)
    situation = before[:comma]
    if comma >= 0 and not all(t in LEAD_WORDS for t in situation) and not _places(situation):
        before = before[comma + 1 :]  # "my hands are wet, anything to ...": the situation names no object
    return before + list(span.modifiers) + cats[0].split() + list(span.place) + tok[span.end :], res


def _places(words: list[str]) -> bool:
    """Whether ``words`` say a room, a floor or a landmark ("go to the kitchen, find ..."): kept."""
    return any(_scope_at(words + ["."], k) or _landmark_at(words + ["."] * 4, k) for k in range(len(words)))


def read_need(text: str) -> Resolution | None:
    """A whole request that names no object ("i really need to pee", "i m freezing , anything to
    cover up with") read as the categories serving it, as a purpose phrase is; None when none clears
    the threshold (no weak reading: the words of a need name nothing else to fall back on)."""
    return _serving_reading(text, " (a need said whole)", best_weak=0)


def read_description(text: str) -> Resolution | None:
    """A request that describes an object without naming it ("round and white, hangs on the wall,
    tells you when to leave for school") read as the categories serving it, as a need is; below
    the threshold, the best of all is a weak reading where it clears ``WEAK_FLOORS`` (a
    description says more than a need: its shape, parts and place), with the others within the
    margin of it."""
    return _serving_reading(text, " (a description said whole)", best_weak=MAX_SERVING)


WEAK_NOTE = " (weak: below the threshold, the best of all)"


def _serving_reading(text: str, what: str, best_weak: int) -> Resolution | None:
    """The reading of ``text`` as the categories serving it (``serving``), its scores in the
    source ("purpose{what}, ..."); below the threshold, where ``best_weak`` > 0, the best category
    (and the next within the margin of it, ``best_weak`` at most) when it clears ``WEAK_FLOORS``;
    None when nothing serves."""
    backend, found = serving(text)
    weak = ""
    if not found and best_weak:
        _, scores = ranked(text, backend)
        floor = WEAK_FLOORS.get(backend)
        if not scores or floor is None or scores[0][0] < floor:
            return None
        found, weak = [(s, c) for s, c in scores if s >= scores[0][0] - MARGINS[backend]][:best_weak], WEAK_NOTE
    if not found:
        return None
    scored = ", ".join(f"{c} {s:.2f}" for s, c in found)
    source = f"purpose{what}, {backend} similarity to WordNet glosses{weak}: {scored}"
    return Resolution(text, found[0][1], source, others=tuple(c for _, c in found[1:]))


# ---------------------------------------------------------------- later loops and answers
# The serving categories are the first loop's reading. When none of them is seen, a later loop
# looks for the next ones in the ranking (``next_window``): the closed loop's answer to a use the
# first reading got wrong ("something to eat soup from": pot, then bowl). A detected label that
# serves the purpose nearly as well as the best category answers too (``serves_loosely``: "a
# mug" for "something to drink tea out of", read as cup and teapot); it is never a wrong object.
RETARGET_FLOORS = {"minilm": 0.25, "lexical": 0.2}  # a category below this serves nothing
LOOSE_MARGINS = {"minilm": 0.16, "lexical": 0.16}  # twice the serving margin


def ranked(text: str, backend: str = "auto") -> tuple[str, list[tuple[float, str]]]:
    """(the similarity's name, every category but those the phrase names, best first, scored)."""
    name, scores = category_scores(text, backend)
    named = named_categories(text)
    return name, [(s, c) for s, c in scores if c not in named]


def next_window(text: str, tried: list[str], backend: str = "auto") -> list[str]:
    """The categories to look for once none of ``tried`` was seen: the next ``MAX_SERVING`` of
    the ranking after the last one tried that clear ``RETARGET_FLOORS``; [] when none is left."""
    name, scores = ranked(text, backend)
    after = max((i for i, (_, c) in enumerate(scores) if c in set(tried)), default=-1)
    return [c for s, c in scores[after + 1 :] if s >= RETARGET_FLOORS[name] and c not in tried][:MAX_SERVING]


def serves_loosely(text: str, category: str, backend: str = "auto") -> bool:
    """Whether ``category`` serves the purpose ``text`` nearly as well as the best one: within
    ``LOOSE_MARGINS`` of the best score and above ``RETARGET_FLOORS``."""
    name, scores = ranked(text, backend)
    score = next((s for s, c in scores if c == category), None)
    if score is None or not scores:
        return False
    return score >= max(RETARGET_FLOORS[name], scores[0][0] - LOOSE_MARGINS[name])
