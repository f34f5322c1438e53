"""The rule planner's parsing vocabulary: attribute, structure, floor and relation words, phrase sets.

Categories, their aliases, room types and colour matching are shared by every stage and
live in ``finder.vocab``; this module holds only what the planner reads a query with
(``finder.plan.parse``) and the phrase sets it gives each target (``phrases_for``, and
``alternative_phrases`` when a later loop retargets phrases).
"""

from __future__ import annotations

from finder import vocab as V
from finder.state import RelationType

# Structures are not detection targets; relations to them become primary relations or notes.
STRUCTURES = {"wall", "walls", "floor", "ceiling", "room", "corner"}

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

# Floor words -> storey index, 0 = ground floor (US numbering: "first floor" is the ground floor).
# "top"/"upper"/"upstairs" are resolved against the scene's floors by the planner.
FLOOR_ORDINALS: dict[str, int | str] = {
    "ground": 0,
    "first": 0,
    "1st": 0,
    "main": 0,
    "bottom": 0,
    "lower": 0,
    "second": 1,
    "2nd": 1,
    "third": 2,
    "3rd": 2,
    "fourth": 3,
    "4th": 3,
    "top": "top",
    "upper": "upper",
}
FLOOR_WORDS: dict[str, int | str] = {"upstairs": "upper", "downstairs": 0, "basement": -1}

# Relation phrases -> RelationSpec type; matched longest first. "against the wall" is special-cased.
RELATIONS: dict[str, RelationType] = {
    "on top of": "on",
    "on the top of": "on",
    "on": "on",
    "onto": "on",
    "upon": "on",
    "atop": "on",
    "above": "above",
    "over": "above",
    "under": "under",
    "underneath": "under",
    "beneath": "under",
    "below": "under",
    "next to": "next_to",
    "adjacent to": "next_to",
    "right next to": "next_to",
    "beside": "beside",
    "besides": "beside",
    "by": "beside",
    "alongside": "beside",
    "at": "near",
    "at the side of": "beside",
    "on the side of": "beside",
    "to the side of": "beside",
    "by the side of": "beside",
    "near": "near",
    "nearby": "near",
    "close to": "near",
    "near to": "near",
    # superlative and comparative proximity still name the target first and the landmark after
    # ("the vase closest to the sofa"): without these the whole query read as one noun phrase
    # whose head is the landmark. The ranking itself is not modelled yet; the nearest instance
    # wins through the "near" relation's distance score.
    "closest to": "near",
    "nearest to": "near",
    "closer to": "near",
    "nearer to": "near",
    "around": "near",
    "behind": "near",
    "with": "near",
    "against": "next_to",
    "in front of": "facing",
    "facing": "facing",
    "opposite": "facing",
    "across from": "facing",
    "in": "inside",
    "inside": "inside",
    "inside of": "inside",
    "within": "inside",
    "into": "inside",
    "left of": "left_of",
    "to the left of": "left_of",
    "on the left of": "left_of",
    "on the left side of": "left_of",
    "right of": "right_of",
    "to the right of": "right_of",
    "on the right of": "right_of",
    "on the right side of": "right_of",
    "between": "between",
    "in between": "between",
}
ANCHOR_RELATIONS = {"on", "under", "inside", "above"}

# Longest alias (category or room word) in words, so the parser knows how far to look ahead.
MAX_ALIAS_WORDS = max(len(a.split()) for a in [*V.ALIASES, *V.room_aliases()])


def plural(word: str) -> str:
    if word.endswith(("s", "x", "ch", "sh")):
        return word + "es"
    if word.endswith("y") and len(word) > 2 and word[-2] not in "aeiou":
        return word[:-1] + "ies"
    return word + "s"


def phrases_for(name: str) -> list[str]:
    """Exactly two short object phrases for ``name``: the lexicon's primary set, or a simple variant."""
    cat = V.category(name)
    if cat:
        return list(cat.phrases)
    words = V.singular_phrase(name).split() or [V.normalize(name) or name]
    full = " ".join(words)
    return [full, words[-1]] if len(words) > 1 else [full, plural(full)]


def alternative_phrases(name: str, used: list[str] | None = None) -> list[str]:
    """Two phrases for retargeting: the phrase set of ``name`` not used last time.

    Cycles primary set -> alternative set -> primary set; unknown names get a generic variant.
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
    alt = [f"{head} object", plural(head)]
    return alt if not used_n & set(alt) else base
