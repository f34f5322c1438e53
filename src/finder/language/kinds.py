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
from finder.language.wordnet import get_wordnet

KIND_DEPTH = 1  # hypernym levels between a kind's own sense and the general category's
KIND_SIMILARITY = 0.75  # label similarity of a kind of the target (type "partial", ranked below exact)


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


def kinds(general: str) -> tuple[str, ...]:
    """The known categories that are a kind of ``general`` (sorted)."""
    return tuple(sorted(c for c in V.CATEGORIES if kind_of(c, general)))
