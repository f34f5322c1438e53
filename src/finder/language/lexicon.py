"""The rule planner's parsing vocabulary: attribute, structure, floor and relation words, phrase sets.

Categories, their aliases, room types and colour matching are shared by every stage and
live in ``finder.language.vocab``; this module holds only what the planner reads a query with
(``finder.plan.parse``) and the phrase sets it gives each target (``phrases_for``, and
``alternative_phrases`` when a later loop retargets phrases). How a noun it does not list is
read (WordNet, MiniLM) lives in ``finder.language.senses``; its public names are re-exported here.
"""

from __future__ import annotations

from finder.language import relations as R
from finder.language import vocab as V

# re-exported: ordinal and floor words (storey numbers, 0 = ground floor) live in ``finder.language.floors``
from finder.language.floors import FLOOR_NOUNS as FLOOR_NOUNS
from finder.language.floors import FLOOR_ORDINALS as FLOOR_ORDINALS
from finder.language.floors import FLOOR_WORDS as FLOOR_WORDS
from finder.language.floors import ORDINAL_WORDS as ORDINAL_WORDS
from finder.language.floors import TENS as TENS
from finder.language.senses import GENERAL_WORDS as GENERAL_WORDS

# re-exported: the planner reads nouns through the lexicon
from finder.language.senses import SIMILARITY_MARGIN as SIMILARITY_MARGIN
from finder.language.senses import SIMILARITY_THRESHOLD as SIMILARITY_THRESHOLD
from finder.language.senses import STRUCTURES as STRUCTURES
from finder.language.senses import TYPO_SOURCE as TYPO_SOURCE
from finder.language.senses import Resolution as Resolution
from finder.language.senses import described_as as described_as
from finder.language.senses import modifiers_choose_sense as modifiers_choose_sense
from finder.language.senses import resolve_noun as resolve_noun
from finder.language.senses import similarity_scores as similarity_scores
from finder.state import RelationType

COLORS = (
    "red",
    "orange",
    "yellow",
    "green",
    "blue",
    "purple",
    "violet",
    "pink",
    "brown",
    "black",
    "white",
    "gray",
    "grey",
    "beige",
    "silver",
    "gold",
    "golden",
    "teal",
    "navy",
    "cream",
    "tan",
    "turquoise",
    "maroon",
    "olive",
    "ivory",
    "cyan",
    "magenta",
    "dark",
    "light",
    "colorful",
    "multicolored",
)
COLOR_MODIFIERS = {"dark", "light", "pale", "bright", "deep"}
SIZES = (
    "small",
    "little",
    "tiny",
    "big",
    "large",
    "huge",
    "tall",
    "short",
    "long",
    "wide",
    "narrow",
    "medium",
    "giant",
    "mini",
    "low",
    "high",
)
MATERIALS = {
    "wooden": "wood",
    "wood": "wood",
    "metal": "metal",
    "metallic": "metal",
    "steel": "metal",
    "glass": "glass",
    "plastic": "plastic",
    "ceramic": "ceramic",
    "porcelain": "ceramic",
    "leather": "leather",
    "fabric": "fabric",
    "cloth": "fabric",
    "cotton": "fabric",
    "wicker": "wicker",
    "marble": "marble",
    "stone": "stone",
    "paper": "paper",
    "velvet": "fabric",
    "rattan": "wicker",
    "granite": "stone",
    "iron": "metal",
}


# Relation phrases -> RelationSpec type; matched longest first (the one table:
# ``finder.language.relations``). A relation to a wall or corner becomes the primary's
# against_wall / in_corner. Superlative and comparative proximity ("closest to", "nearer to") is
# a ranking, read by ``finder.plan.grammar``, not a relation.
RELATIONS: dict[str, RelationType] = R.WORDS
# phrases whose relation is stated as NOT holding ("the chair far from the door")
NEGATIVE_RELATIONS = R.NEGATED_WORDS
# Determiners the parser skips before a noun phrase (articles, possessives, demonstratives,
# quantifiers, small numbers); "that" is not one: the parser reads it as a relative pronoun.
# The WordNet reader strips its own short list (``senses.DETERMINER_WORDS``).
DETERMINERS = {
    "the",
    "a",
    "an",
    "some",
    "my",
    "your",
    "his",
    "her",
    "our",
    "their",
    "its",
    "this",
    "these",
    "those",
    "any",
    "two",
    "three",
    "four",
    "five",
    "six",
    "both",
    "all",
    "every",
    "each",
    "the only",
    *[str(n) for n in range(2, 21)],
}
# The determiners the grammar's idiom and ranking rules look for right before a noun phrase
# ("thinking of a lamp", "the chair nearest (to) the door"): articles, demonstratives ("that"
# included) and a few possessives; numbers and "some" / "any" are not, as there a count or a
# quantifier follows.
NP_DETERMINERS = frozenset({"the", "a", "an", "this", "that", "these", "those", "my", "your", "our", "all"})
# subject pronouns: after a noun one opens a relative clause without "that" ("the chair I want")
SUBJECT_PRONOUNS = frozenset({"i", "you", "we", "they", "he", "she"})
# state words: kept as attributes ("the open door", "the door that is open"), never a head noun
STATES = {
    "open",
    "opened",
    "closed",
    "shut",
    "empty",
    "full",
    "filled",
    "folded",
    "unfolded",
    "broken",
    "dirty",
    "clean",
    "lit",
    "unlit",
    "plugged",
    "unplugged",
    "stacked",
    "rolled",
    "messy",
    "tidy",
    "made",
    "unmade",
    "used",
    "new",
    "old",
    "wet",
    "dry",
    "upright",
    "upside",
    "down",
    "turned",
    "switched",
    "off",
    "half",
    "round",
    "square",
    "rectangular",
    "striped",
    "patterned",
    "shiny",
    "matte",
    "soft",
    "padded",
    "cushioned",
    "folding",
}
ANCHOR_RELATIONS = {"on", "under", "inside", "above"}

# Longest alias (category or room word) in words, so the parser knows how far to look ahead.
MAX_ALIAS_WORDS = max(len(a.split()) for a in [*V.ALIASES, *V.room_aliases()])


def phrases_for(name: str) -> list[str]:
    """Exactly two short object phrases for ``name``: the lexicon's primary set, or a simple variant."""
    cat = V.category(name)
    if cat:
        return list(cat.phrases)
    words = V.singular_phrase(name).split() or [V.normalize(name) or name]
    full = " ".join(words)
    return [full, words[-1]] if len(words) > 1 else [full, V.plural(full)]


def alternative_phrases(name: str, used: list[str] | None = None) -> list[str]:
    """Two phrases for retargeting: the phrase set of ``name`` not used last time.

    Cycles primary set -> alternative set -> primary set; unknown names get what WordNet
    describes them with (``described_as``), else a generic variant.
    """
    used_n = {V.normalize(u) for u in used or []}
    cat = V.category(name)
    if cat:
        for cand in (list(cat.alternatives), list(cat.phrases)):
            if not used_n & {V.normalize(c) for c in cand}:
                return cand
        return list(cat.alternatives)
    base = phrases_for(name)
    head = base[0].split()[-1]
    described = [p for p in described_as(base[0]) if V.normalize(p) not in used_n]
    alt = [*described, f"{head} object", V.plural(head)][:2]
    return alt if not used_n & set(alt) else base
