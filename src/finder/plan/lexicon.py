"""The rule planner's parsing vocabulary: attribute, structure, floor and relation words, phrase sets.

Categories, their aliases, room types and colour matching are shared by every stage and
live in ``finder.vocab``; this module holds only what the planner reads a query with
(``finder.plan.parse``) and the phrase sets it gives each target (``phrases_for``, and
``alternative_phrases`` when a later loop retargets phrases).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

from finder import vocab as V
from finder.state import RelationType
from finder.wordnet import WordNet, get_wordnet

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
    "by": "beside",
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


# ---------------------------------------------------------------- synonyms of unknown head nouns
HYPERNYM_DEPTH = 3  # how far up WordNet's hypernyms an unknown noun may climb to a known category
HYPONYM_DEPTH = 2  # how far down a general noun may look for its one known category
MAX_SENSES = 4  # senses of a word considered (WordNet orders them by frequency)
SIMILARITY_THRESHOLD, SIMILARITY_MARGIN = 0.85, 0.08  # MiniLM fallback: a clear, single winner only


@dataclass(frozen=True)
class Resolution:
    """How an unknown head noun was read as a known category.

    ``source``: "wordnet synonym" (a lemma of one of its synsets is a category or alias),
    "wordnet hypernym" (a category ``depth`` levels up, the nearest wins), "wordnet hyponym"
    (the only category below a general word) or "text similarity" (MiniLM, above threshold
    and ahead of the runner-up by the margin).
    """

    word: str
    category: str
    source: str
    depth: int = 0

    def describe(self) -> str:
        how = f"{self.source} ({self.depth} level{'s' if self.depth != 1 else ''} up)" if self.depth else self.source
        return f"{self.word!r} read as {self.category} ({how})"


def _category_of_synset(wn: WordNet, offset: int, head_only: bool = False) -> str | None:
    """The known category one of the synset's lemmas (or only its head lemma) names exactly (no
    singularising: WordNet's "glasses" are spectacles, not drinking glasses)."""
    lemmas = wn.synset(offset).lemmas
    for lemma in lemmas[:1] if head_only else lemmas:
        cat = V.ALIASES.get(V.normalize(lemma))
        if cat:
            return cat
    return None


def _in_phrase_sets(word: str, category: str) -> bool:
    """Whether the lexicon lists ``word`` among the category's phrases (a tie-breaker only)."""
    cat = V.CATEGORIES[category]
    return V.singular_phrase(word) in {V.singular_phrase(p) for p in (*cat.phrases, *cat.alternatives)}


def _by_hypernyms(wn: WordNet, word: str) -> Resolution | None:
    """The nearest category at or above the word's senses. Ranking: the sense's frequency rank
    (untagged senses share one rank), then depth, then the lexicon's own phrase sets. Only the
    first sense(s) may climb all ``HYPERNYM_DEPTH`` levels; a rarer sense counts only as a
    synonym or a direct hyponym ("coffee" the bean is a seed, a fruit: not an apple)."""
    senses = wn.senses(word)
    found: list[tuple[tuple[int, int, int, int], Resolution]] = []
    for rank, offset in enumerate(senses.offsets[:MAX_SENSES]):
        sense_rank = min(rank, senses.tagged)
        climb = HYPERNYM_DEPTH if sense_rank == 0 else 1
        for depth, level in enumerate(wn.hypernym_levels(offset, climb)):
            cats = [c for c in (_category_of_synset(wn, o) for o in level) if c]
            if cats:
                src = "wordnet synonym" if depth == 0 else "wordnet hypernym"
                key = (sense_rank, depth, 0 if _in_phrase_sets(word, cats[0]) else 1, rank)
                found.append((key, Resolution(word, cats[0], src, depth)))
                break
    return min(found, key=lambda kv: kv[0])[1] if found else None


def _by_hyponyms(wn: WordNet, word: str) -> Resolution | None:
    """A general word whose first sense covers exactly one known category ("timepiece" -> clock)."""
    senses = wn.senses(word)
    if not senses.offsets:
        return None
    below = wn.hyponyms_within(senses.offsets[0], HYPONYM_DEPTH)
    cats = {c for c in (_category_of_synset(wn, o, head_only=True) for o in below) if c}
    return Resolution(word, cats.pop(), "wordnet hyponym") if len(cats) == 1 else None


def _by_similarity(word: str) -> Resolution | None:
    """MiniLM text similarity to the category names, when MiniLM is what "auto" gives."""
    from finder.textsim import get_text_similarity

    sim = get_text_similarity("auto")
    if sim.name != "minilm":  # the lexical measure adds nothing to the alias table
        return None
    names = list(V.CATEGORIES)
    scores = sorted(zip(sim.matrix([word], names)[0].tolist(), names), reverse=True)
    (best, cat), (second, _) = scores[0], scores[1]
    if best >= SIMILARITY_THRESHOLD and best - second >= SIMILARITY_MARGIN:
        return Resolution(word, cat, "text similarity")
    return None


@lru_cache(maxsize=4096)
def resolve_noun(word: str) -> Resolution | None:
    """The known category an unknown noun (or compound) means, or None (see ``Resolution``).

    The alias table of ``finder.vocab`` comes first; WordNet (synonyms, then the nearest
    hypernym up to ``HYPERNYM_DEPTH`` levels, then a single hyponym) second; MiniLM last.
    """
    word = V.normalize(word)
    if not word:
        return None
    known = V.canonical(word)
    if known:
        return Resolution(word, known, "alias")
    wn = get_wordnet()
    if wn is not None and wn.is_noun(word):
        found = _by_hypernyms(wn, word) or _by_hyponyms(wn, word)
        if found:
            return found
    try:
        return _by_similarity(word)
    except Exception:  # a model that cannot load is no synonym
        return None
