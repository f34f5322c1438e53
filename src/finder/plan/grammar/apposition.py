"""A category said again as a general noun after a copula: "our dresser is a vintage mahogany piece
with brass handles" is the vintage mahogany dresser with brass handles (issue 26, long
descriptions). The predicate's head ("piece", "unit", "thing", "piece of furniture": a noun too
general to be one category, ``purpose.general_head``) or the subject's own category again ("the
towel is a fluffy white towel") names nothing new; its modifiers describe the subject.

A predicate naming another category is left as said ("the cabinet is a dresser, really": the
reader's corrections and merges decide). ``speaker_clause`` drops the speaker's clause before the
copula ("the vase i want is small"), ``pronoun_verb`` a verb of place after the sentence's pronoun
("it leans against the wall"). ``coloured`` drops the participle of a colour said with
it ("it's painted white": white).
"""

from __future__ import annotations

from finder.language import lexicon as L
from finder.language import vocab as V
from finder.language.purpose import general_head
from finder.language.wordnet import get_wordnet

COPULAS = frozenset({"is", "s", "was"})
ARTICLES = frozenset({"a", "an"})
STOPS = frozenset({",", ".", "with", "that", "which", "and", "but", "in", "on", "by", "near", "next", "under"})


CLAUSE_SUBJECTS = frozenset({"i", "we", "you"})  # "the towel i want is ...": the speaker's clause
MAX_CLAUSE_WORDS = 4


def _subject_head(tok: list[str]) -> tuple[int, int] | None:
    """Where the subject's category stands, as (start, end) of its words ("dresser", "coffee
    table"), when only the speaker's clause follows it ("the towel i want"); None otherwise."""
    for end in range(len(tok), 0, -1):
        after = tok[end:]
        if after and (after[0] not in CLAUSE_SUBJECTS or len(after) > MAX_CLAUSE_WORDS):
            continue
        for n in (2, 1):
            if end - n >= 0 and V.canonical(" ".join(tok[end - n : end])):
                return end - n, end
    return None


def speaker_clause(tok: list[str]) -> list[str]:
    """ "the vase i want is small and white" -> "the vase is small and white": the speaker's clause
    between the subject's category and its copula ("i want", "i need", "i'm talking about", "we
    mean") says nothing of the object; the description after the copula is the subject's."""
    at = next((i for i, t in enumerate(tok) if t in COPULAS), None)
    if at is None or at == 0:
        return tok
    found = _subject_head(tok[:at])
    if found is None or found[0] > 2 or at - found[1] < 2:  # "the book i was reading": the clause's own copula
        return tok
    return [*tok[: found[1]], *tok[at:]]


def copula_apposition(tok: list[str]) -> list[str]:
    """The sentence with "SUBJECT is a MODIFIERS GENERAL-NOUN" said as "MODIFIERS SUBJECT"
    (module docstring); any other sentence as it is."""
    at = next((i for i, t in enumerate(tok) if t in COPULAS), None)
    if at is None or at == 0 or at + 2 >= len(tok) or tok[at + 1] not in ARTICLES:
        return tok
    found = _subject_head(tok[:at])
    if found is None or found[0] > 2:  # a determiner and one modifier at most before the category
        return tok
    start, stop = found
    n = stop - start
    end = next((k for k in range(at + 2, len(tok)) if tok[k] in STOPS), len(tok))
    if end - (at + 2) < 1:
        return tok
    head = tok[end - 1]
    subject = " ".join(tok[start:stop])
    same = V.canonical(" ".join(tok[max(at + 2, end - n) : end])) == V.canonical(subject)
    if not (general_head(head) or same):
        return tok
    mods = tok[at + 2 : end - (n if same else 1)]
    rest = tok[end:]
    if not same and rest[:1] == ["of"] and len(rest) > 1 and general_head(rest[1]):  # "a piece of furniture"
        rest = rest[2:]
    return [*tok[:start], *mods, *tok[start:stop], *rest]


def coloured(tok: list[str]) -> list[str]:
    """The sentence without a past participle said right before a colour ("it's painted white",
    "stained dark brown", "dyed blue"): the colour is the object's, the verb says how it got it."""
    wn = get_wordnet()
    if wn is None:
        return tok
    colours = set(L.COLORS) | L.COLOR_MODIFIERS
    return [
        t
        for i, t in enumerate(tok)
        if not (t.endswith("ed") and tok[i + 1 : i + 2] and tok[i + 1] in colours and wn.verb_bases(t))
    ]


PRONOUNS = frozenset({"it", "this", "that", "they"})
PLACE_WORDS = frozenset(
    """against on in by next near beside under over above below behind at inside along up down across
    around between opposite""".split()
)


def pronoun_verb(tok: list[str]) -> list[str]:
    """ "it leans against the wall next to the coat rack" -> "it against the wall ...": a verb in the
    third person after the sentence's pronoun, before a place, says where the object is; it names
    no other object (before: a sentence about a "lean")."""
    if len(tok) < 3 or tok[0] not in PRONOUNS or tok[2] not in PLACE_WORDS or not tok[1].endswith("s"):
        return tok
    wn = get_wordnet()
    if wn is None or V.canonical(tok[1]) or not any(b in (tok[1][:-1], tok[1][:-2]) for b in wn.verb_bases(tok[1])):
        return tok
    return [tok[0], *tok[2:]]
