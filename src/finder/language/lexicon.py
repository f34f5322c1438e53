"""The rule planner's parsing vocabulary: attribute, structure, floor and relation words, phrase sets.

Categories, their aliases, room types and colour matching are shared by every stage and
live in ``finder.language.vocab``; this module holds only what the planner reads a query with
(``finder.plan.parse``) and the phrase sets it gives each target (``phrases_for``, and
``alternative_phrases`` when a later loop retargets phrases). How a noun it does not list is
read (WordNet, MiniLM) lives in ``finder.language.senses``; its public names are re-exported here.
"""

from __future__ import annotations

from finder.language import vocab as V

# re-exported: the planner reads nouns through the lexicon
from finder.language.senses import SIMILARITY_MARGIN as SIMILARITY_MARGIN
from finder.language.senses import SIMILARITY_THRESHOLD as SIMILARITY_THRESHOLD
from finder.language.senses import STRUCTURES as STRUCTURES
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

# Ordinal words -> their number ("ninth" 9); the parser also reads "9th", "21st" by pattern and
# "twenty first" as a tens word (``TENS``) and a unit ordinal.
ORDINAL_WORDS: dict[str, int] = {
    w: k + 1
    for k, w in enumerate(
        """first second third fourth fifth sixth seventh eighth ninth tenth eleventh twelfth thirteenth
        fourteenth fifteenth sixteenth seventeenth eighteenth nineteenth twentieth""".split()
    )
} | {"thirtieth": 30, "fortieth": 40, "fiftieth": 50, "sixtieth": 60, "seventieth": 70, "eightieth": 80}
ORDINAL_WORDS |= {"ninetieth": 90, "hundredth": 100}
TENS = {"twenty": 20, "thirty": 30, "forty": 40, "fifty": 50, "sixty": 60, "seventy": 70, "eighty": 80, "ninety": 90}
# Floor words -> storey index, 0 = ground floor (US numbering: "first floor" is the ground floor,
# "ninth floor" storey 8). "top"/"upper"/"upstairs" are resolved against the scene's floors by the planner.
FLOOR_ORDINALS: dict[str, int | str] = {w: n - 1 for w, n in ORDINAL_WORDS.items()}
FLOOR_ORDINALS |= {
    "ground": 0,
    "1st": 0,
    "main": 0,
    "bottom": 0,
    "lower": 0,
    "2nd": 1,
    "3rd": 2,
    "4th": 3,
    "top": "top",
    "upper": "upper",
}
FLOOR_NOUNS = {"floor", "floors", "level", "levels", "storey", "storeys", "story", "stories"}
FLOOR_WORDS: dict[str, int | str] = {"upstairs": "upper", "downstairs": 0, "basement": -1}

# Relation phrases -> RelationSpec type; matched longest first. A relation to a wall or corner
# becomes the primary's against_wall / in_corner. Superlative and comparative proximity
# ("closest to", "nearer to") is a ranking, read by ``finder.plan.grammar``, not a relation.
# left/right/in front of/behind are in the viewer's frame (the camera of the frames; see grammar).
RELATIONS: dict[str, RelationType] = {
    "on top of": "on",
    "on the top of": "on",
    "on": "on",
    "onto": "on",
    "upon": "on",
    "atop": "on",
    "on the edge of": "on",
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
    "by": "near",  # "by the window": near it, at any height (a mirror by the sink hangs above it)
    "alongside": "beside",
    "along": "beside",
    "at": "near",
    "at the side of": "beside",
    "on the side of": "beside",
    "to the side of": "beside",
    "by the side of": "beside",
    "at the end of": "near",
    "at the foot of": "near",
    "at the head of": "near",
    "at the edge of": "near",
    "in the middle of": "near",
    "in the center of": "near",
    "in the centre of": "near",
    "near": "near",
    "nearby": "near",
    "close to": "near",
    "close by": "near",
    "near to": "near",
    "around": "near",
    "among": "near",
    "amongst": "near",
    "surrounded by": "near",
    "with": "near",
    "far from": "near",
    "far away from": "near",
    "away from": "near",
    "out from": "near",  # "the chair pulled out from the table"
    "without": "near",
    "against": "next_to",
    "behind": "behind",
    "in back of": "behind",
    "at the back of": "behind",
    "in front of": "in_front_of",
    "at the front of": "in_front_of",
    "facing": "facing",
    "opposite": "facing",
    "opposite to": "facing",
    "opposite of": "facing",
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
    "to the left side of": "left_of",
    "on the left hand side of": "left_of",
    "right of": "right_of",
    "to the right of": "right_of",
    "on the right of": "right_of",
    "on the right side of": "right_of",
    "to the right side of": "right_of",
    "on the right hand side of": "right_of",
    "between": "between",
    "in between": "between",
    # the target holds the landmark (it is on or in the target); "with N Ys on it" is rewritten
    # to "holding N Ys" by ``grammar.possession``
    "holding": "holds",
    "carrying": "holds",
    "containing": "holds",
    "supporting": "holds",
    "bearing": "holds",
}
# phrases whose relation is stated as NOT holding ("the chair far from the door")
NEGATIVE_RELATIONS = {"far from", "far away from", "away from", "without"}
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
    alt = [*described, f"{head} object", plural(head)][:2]
    return alt if not used_n & set(alt) else base
