"""Kinds of a category: which known categories are a more specific kind of another.

People name an object by a more general word than a dataset's label: "the chair" for an
armchair or an office chair, "the bag" for a backpack, "the table" for a coffee table. An
open-vocabulary detector prompted "chair" fires on armchairs too; the judge must then not call
the armchair "a different category". ``kind_of(specific, general)`` says when a label's
category is such a kind of the target's:

- by name: the specific category's name ends with the general one's ("coffee table" / "table",
  "office chair" / "chair", "kitchen counter" / "counter");
- by WordNet: one of the specific category's own senses (its first household senses, as
  ``lexicon`` defines them) has one of the general category's own senses among its hypernyms,
  at most ``KIND_DEPTH`` level(s) up, never climbing through a synset too general to name one
  kind of object (``lexicon.GENERAL_SYNSETS``: "furniture", "device").

A general noun (one too general to name one category, ``lexicon.GENERAL_WORDS`` or a general
synset, alone or as a compound's head) names its kinds too (``general_kinds``): "the appliance next
to the fridge" may be the toaster, "a piece of furniture by the door" the sofa. Its kinds are the
categories one of whose own senses lies below one of the word's first ``GENERAL_SENSES`` household
senses, at most ``GENERAL_DEPTH`` levels down, climbing through the general synsets this time
(the word is one); a sense above more than ``GENERAL_MAX`` categories says no more than "a thing"
("object": a tangible entity) and names none.

A kind is never the same category, and never the other way round (a chair is no armchair).
Where a candidate is only a kind of the target, the evidence scores its label at least
``KIND_SIMILARITY`` (the lexical measure's level for a neighbour category and the annotation
detector's default threshold: a "partial" type match, below "strong"), so an exact label still
ranks first; the annotation detector, prompted with the general word, reports the kind at that
similarity too, as an open-vocabulary detector prompted "chair" fires on armchairs.
"""

from __future__ import annotations

from functools import lru_cache

from finder.language import senses as S
from finder.language import vocab as V
from finder.language.wordnet import THING_LEXFILES, get_wordnet

KIND_DEPTH = 1  # hypernym levels between a kind's own sense and the general category's
KIND_SIMILARITY = 0.75  # label similarity of a kind of the target (type "partial", ranked below exact)
GENERAL_SENSES = 3  # a general noun's senses (WordNet order) whose kinds it names ("appliance": the second)
GENERAL_DEPTH = 8  # hypernym levels between a kind's own sense and the general noun's
GENERAL_MAX = 40  # a sense above more categories than this names no kind ("object", "artifact")


def _senses(wn, category: str) -> frozenset[int]:
    """The category's own WordNet senses (by its name; else by the aliases WordNet knows)."""
    own = S._own_senses(wn, category)
    if own or wn.is_noun(category):
        return own
    aliases = [a for a, c in V.ALIASES.items() if c == category and a != category and wn.is_noun(a)]
    return frozenset(o for a in aliases for o in S._own_senses(wn, a))


@lru_cache(maxsize=8192)
def kind_of(specific: str, general: str) -> bool:
    """True when the category ``specific`` names is a more specific kind of ``general``'s."""
    s, g = V.canonical(specific), V.canonical(general)
    if s is not None and g is None:
        return s in general_kinds(general)
    if s is None or g is None or s == g:
        return False
    gw = g.split()
    if s.split()[-len(gw) :] == gw:
        return True
    wn = get_wordnet()
    if wn is None:
        return False
    want = _senses(wn, g)
    if not want:
        return False
    for offset in _senses(wn, s):
        for level in S._climb(wn, offset, KIND_DEPTH)[1:]:
            if want & set(level):
                return True
    return False


@lru_cache(maxsize=4096)
def general_kinds(word: str) -> frozenset[str]:
    """The categories a general noun that is no category names (module docstring): "appliance" ->
    toaster, fridge, stove ...; "container" -> mug, jar, box ...; empty for a category, a word
    WordNet does not know as a noun, or one too general to name a kind."""
    wn = get_wordnet()
    w = V.normalize(word)
    if wn is None or not w or V.canonical(w) is not None:
        return frozenset()
    lemma = w if wn.is_noun(w) else V.singular_phrase(w)
    modifiers: list[str] = []
    if not wn.is_noun(lemma) and len(lemma.split()) > 1:  # "storage container": its head, unless WordNet knows it
        *modifiers, head = lemma.split()
        lemma = V.singular_phrase(head)
    if not wn.is_noun(lemma) or not S._is_general(wn, lemma.split()[-1]):
        return frozenset()
    below = _below()
    out: set[str] = set()
    for offset in wn.senses(lemma).offsets[:GENERAL_SENSES]:
        if wn.synset(offset).lexfile not in S.HOUSEHOLD_LEXFILES:
            continue
        cats = below.get(offset, frozenset())
        if len(cats) <= GENERAL_MAX:
            out |= cats
    return frozenset(out) if not _names_other(wn, modifiers, out) else frozenset()


def _names_other(wn, modifiers: list[str], kinds: set[str]) -> bool:
    """Whether a compound's modifier names a thing that no kind's own senses speak of ("espresso
    machine": espresso is food, and no laptop or printer has to do with it): the compound then
    names an object outside the kinds, not one of them ("storage container", "kitchen appliance"
    keep theirs)."""
    things = [
        m
        for m in modifiers
        if (f := [wn.synset(o).lexfile for o in wn.senses(m).offsets[:1]]) and f[0] in THING_LEXFILES
    ]
    if not things or not kinds:
        return False
    context = S._context(things)
    return not any(S._fit(wn, o, context) for c in kinds for o in _senses(wn, c))


@lru_cache(maxsize=1)
def _below() -> dict[int, frozenset[str]]:
    """Each synset above a category's own senses (``GENERAL_DEPTH`` levels at most) -> those categories."""
    wn = get_wordnet()
    out: dict[int, set[str]] = {}
    if wn is None:
        return {}
    for c in V.CATEGORIES:
        for offset in _senses(wn, c):
            for a in wn.ancestors(offset, GENERAL_DEPTH):
                out.setdefault(a, set()).add(c)
    return {o: frozenset(cs) for o, cs in out.items()}


def kinds(general: str) -> tuple[str, ...]:
    """The known categories that are a kind of ``general`` (sorted)."""
    return tuple(sorted(c for c in V.CATEGORIES if kind_of(c, general)))
