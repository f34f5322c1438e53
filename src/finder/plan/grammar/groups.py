"""Group phrases (``cut_group``): the target as one of a group of candidates of its own kind
(isolation, centrality, membership; definitions in ``finder.evidence.groups``)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

from finder.language import vocab as V
from finder.language.wordnet import get_wordnet
from finder.plan.grammar.ranking import _join_two_word
from finder.plan.grammar.words import COMPARATIVES, NUMBERS, ORDINALS, SUPERLATIVES, Order, RankMatch
from finder.state import RankQuantity


def cut_partitive(tok: list[str], dets: set[str]) -> tuple[list[str], list[str]]:
    """ "of all the chairs, the one nearest the door" -> (the rest, ["chairs"])."""
    for lead in (["out", "of"], ["of"], ["among"], ["amongst"], ["from"]):
        n = len(lead)
        if tok[:n] == lead and "," in tok[n:]:
            k = tok.index(",", n)
            group = [t for t in drop_arrangement(tok[n:k]) if t not in dets]  # "in a row": the group itself
            if group:
                return tok[k + 1 :], group
    return tok, []


# ---------------------------------------------------------------- groups
# A group phrase reads the target as one of a group of candidates of its own category
# (``finder.evidence.groups`` defines the groups, ``GroupSpec`` / ``RankingSpec`` carry them):
# a group ranking - isolation max ("the lone stool", "the chair on its own", "the stool apart from
# the others") or centrality min ("the middle chair of the row", "the centre one", "the lamp in the
# middle", "the chair between the other two") - and / or a membership ("one of the twin lamps",
# "either of the two mugs", "one of the pair of chairs", "whichever of the four mugs ..." (a size
# hint only), "the only lamp on the desk"). Each table below is one kind of word; a phrase is read
# only where the words say "of the group": "the middle of the table" (a part) and "in the middle of
# the room" (the room as a landmark) are left to the relations.
_ISOLATED: tuple[RankQuantity, Order] = ("isolation", "max")

_CENTRAL: tuple[RankQuantity, Order] = ("centrality", "min")

_END: tuple[RankQuantity, Order] = ("centrality", "max")  # "the chair at the end of the row": an end member

# said before the head noun, after a determiner ("the lone stool"), unless the two words are a
# category of their own ("single bed")
GROUP_ADJECTIVES: dict[str, tuple[RankQuantity, Order]] = {
    **dict.fromkeys(("lone", "lonely", "solitary", "isolated", "standalone", "separate", "secluded"), _ISOLATED),
    **dict.fromkeys(("middle", "centre", "center", "central", "centremost", "centermost", "midmost"), _CENTRAL),
}

# said after the head noun ("the stool on its own"); ``True``: the rest of the group follows and
# is consumed with it ("apart from the others", "between the other two chairs")
GROUP_PHRASES: list[tuple[tuple[str, ...], tuple[RankQuantity, Order], bool]] = [
    *((("on", p, "own"), _ISOLATED, False) for p in ("its", "it", "their")),
    *((("on", p, "lonesome"), _ISOLATED, False) for p in ("its", "it")),
    *((("by", p, "lonesome"), _ISOLATED, False) for p in ("its", "it")),
    (("by", "itself"), _ISOLATED, False),
    (("by", "themselves"), _ISOLATED, False),
    (("all", "alone"), _ISOLATED, False),
    (("alone",), _ISOLATED, False),
    (("apart",), _ISOLATED, False),
    *(((w, "from"), _ISOLATED, True) for w in ("apart", "away", "separate", "separated", "far", "isolated", "distant")),
    *(((w, "from"), _ISOLATED, True) for w in ("furthest", "farthest", "furthermost")),  # "... from everything"
    *(((w, "away", "from"), _ISOLATED, True) for w in ("furthest", "farthest", "far")),
    *((("not", *w), _ISOLATED, True) for w in (("near",), ("next", "to"), ("close", "to"), ("beside",))),
    *((("in", "the", w), _CENTRAL, False) for w in ("middle", "centre", "center")),
    *((("at", "the", w), _CENTRAL, False) for w in ("middle", "centre", "center")),
    *((("in", "the", "very", w), _CENTRAL, False) for w in ("middle", "centre", "center")),
    *(((p, d, "end"), _END, False) for p in ("at", "on") for d in ("the", "either", "one", "each")),
    (("not", "with"), _ISOLATED, True),  # "the stool that isn't with the other stools"
    (("between",), _CENTRAL, True),
    (("in", "between"), _CENTRAL, True),
    (("flanked", "by"), _CENTRAL, True),
    (("sandwiched", "between"), _CENTRAL, True),
]

GROUP_PHRASES.sort(key=lambda p: -len(p[0]))

# the rest of the group, after "apart from" / "between": "the others", "the other two (chairs)"
OTHERS_HEADS = {"others", "rest", "remainder"}

# ... or everything else: "the chair away from everything", "furthest from anything else"
OTHERS_HEADS |= {"everything", "anything", "everyone", "everybody", "anyone", "anybody"}

# nouns that name the group itself: "the middle chair of the row", "in the middle of the line"
GROUP_NOUNS = {"row", "line", "group", "set", "cluster", "bunch", "lot", "series", "column", "rank", "trio", "batch"}

GROUP_NOUNS |= {w + "s" for w in GROUP_NOUNS} | {"them", "those", "these", "others"}

COMPLEMENT_PREPS = {"of", "in", "among", "amongst", "within"}

# a membership: "one of the ..." (size said after it, or by the lead: "either of" - two);
# ``False``: the size is a hint, never a contradiction ("whichever of the four mugs ...")
MEMBER_LEADS: dict[tuple[str, ...], tuple[int | None, bool]] = {
    ("one", "of"): (None, True),
    ("any", "of"): (None, True),
    ("any", "one", "of"): (None, True),
    ("one", "among"): (None, True),
    ("either", "of"): (2, True),
    ("either", "one", "of"): (2, True),
    ("whichever", "of"): (None, False),
    ("whichever", "one", "of"): (None, False),
}

# said before the head noun: the group's size and likeness ("the twin lamps", "the matching chairs")
PAIR_WORDS: dict[str, int | None] = {"twin": 2, "twins": 2, "twinned": 2, "paired": 2, "matching": None}

PAIR_WORDS |= {"matched": None, "identical": None}

PAIR_NOUNS = {"pair", "couple"}  # "one of the pair of chairs"

ONLY_WORDS = {"only", "sole", "single"}  # "the only lamp on the desk": the one that fits

# how the group stands, said beside a group word or in a partitive ("of the three counters in a
# row, the middle one", "either of the two toys next to each other"): the group itself, dropped
ARRANGEMENTS: list[tuple[str, ...]] = [
    *(("in", d, n) for d in ("a", "the", "one") for n in ("row", "line", "group", "cluster", "bunch", "column")),
    ("in", "line"),
    ("lined", "up"),
    ("side", "by", "side"),
    *((p, "each", "other") for p in ("beside", "by", "near", "with")),
    ("next", "to", "each", "other"),
    ("close", "to", "each", "other"),
    ("close", "together"),
    ("together",),
]

ARRANGEMENTS.sort(key=len, reverse=True)


def drop_arrangement(tok: list[str]) -> list[str]:
    """``tok`` without the phrases that say how a group stands (``ARRANGEMENTS``)."""
    out: list[str] = []
    i = 0
    while i < len(tok):
        hit = next((a for a in ARRANGEMENTS if tuple(tok[i : i + len(a)]) == a), None)
        if hit is not None and i > 0:
            i += len(hit)
            continue
        out.append(tok[i])
        i += 1
    return out


@dataclass
class GroupMatch:
    """The group words of a sentence (``cut_group``): a group ranking (``rank``) and / or a
    membership (``kind`` "pair" | "group" | "only"; None: words read, nothing to measure, e.g.
    "one of the lamps"), with its ``size`` and whether a non-member contradicts (``strict``)."""

    word: str
    kind: str | None = None
    size: int | None = None
    strict: bool = True
    rank: RankMatch | None = None


@cache
def _named_phrases() -> frozenset[str]:
    """Every phrase the vocabulary lists for a category, as an alias or an alternative."""
    return frozenset(V.singular_phrase(x) for c in V.CATEGORIES.values() for x in c.alternatives)


def _compound(a: str, b: str) -> bool:
    """Whether "a b" names a thing of its own ("single bed", "twin bed", "center table"): a
    category, a phrase the vocabulary lists, or a WordNet noun; then ``a`` is no group word."""
    words = f"{a} {b}"
    if V.canonical(words) is not None or V.singular_phrase(words) in _named_phrases():
        return True
    wn = get_wordnet()
    return wn is not None and wn.is_noun(words)


def _others(tok: list[str], k: int, boundary: set[str]) -> int | None:
    """End of "the others" / "the rest (of them)" / "the other two (chairs)" at ``k``, else None."""
    j = k + (k < len(tok) and tok[k] == "all")
    j += j < len(tok) and tok[j] in ("the", "those", "these")
    if j < len(tok) and tok[j] in OTHERS_HEADS:
        j += 1
        j += j < len(tok) and tok[j] == "else"  # "everything else"
        return j + 2 if tok[j : j + 2] == ["of", "them"] else j
    if j < len(tok) and tok[j] == "other" and j > k:  # not "between them": a pronoun names landmarks
        j += 1
        while j < len(tok) and tok[j] not in boundary and tok[j] not in COMPLEMENT_PREPS:
            j += 1
        return j
    return None


def _complement(tok: list[str], j: int, boundary: set[str]) -> tuple[int, list[str], int | None] | None:
    """ "of the row", "in the line (of chairs)", "of the three (chairs)", "of them" at ``j``: (end,
    the noun said in it, the size said); None when ``tok[j:]`` names no group ("of the table")."""
    if j >= len(tok) or tok[j] not in COMPLEMENT_PREPS:
        return None
    k = j + 1 + (j + 1 < len(tok) and tok[j + 1] in ("the", "that", "this", "those", "these", "its", "all"))
    if k >= len(tok):
        return None
    size = None
    if tok[k] in NUMBERS and tok[j] != "in":
        size = NUMBERS[tok[k]]
    elif tok[k] not in GROUP_NOUNS:
        return None
    k += 1
    if size is None and k < len(tok) and tok[k] == "of":  # "the line of chairs"
        k += 1 + (k + 1 < len(tok) and tok[k + 1] in ("the", "those", "these"))
    start = k
    while k < len(tok) and tok[k] not in boundary and tok[k] not in COMPLEMENT_PREPS:
        k += 1
    return k, tok[start:k], size


def _with_noun(before: list[str], noun: list[str]) -> list[str]:
    """The noun of a complement put in place of "one" ("the middle one of the three chairs" ->
    "the chairs"), or dropped when the phrase has its head already."""
    if noun and before and before[-1] in ("one", "ones"):
        return [*before[:-1], *noun]
    return before


# said before the head noun of a member of a row ("the last chair in the row", "the first stool of
# the line"): an end member, read only with the row said ("the first chair" alone is an ordinal)
ROW_ADJECTIVES = frozenset({"last", "first", "end", "outermost"})


def _row_end(tok: list[str], i: int, boundary: set[str]) -> tuple[list[str], RankMatch] | None:
    """ "the last chair in the row" -> ("the chair", an end member of the row); None when no row or
    line follows within a few words ("in / of the row")."""
    rest = [*tok[:i], *tok[i + 1 :]]
    for j in range(i + 1, min(len(rest), i + 4)):
        if rest[j] in boundary and rest[j] not in COMPLEMENT_PREPS:
            return None
        ahead = [w for w in rest[j + 1 : j + 3] if w not in {"the", "a", "this", "that"}]
        if rest[j] in COMPLEMENT_PREPS and ahead[:1] and ahead[0] in GROUP_NOUNS - {"them", "those", "these", "others"}:
            end = j + 1 + rest[j + 1 : j + 3].index(ahead[0]) + 1
            q, o = _END
            return [*rest[:j], *rest[end:]], RankMatch("superlative", q, o, f"{tok[i]} in the {ahead[0]}")
    return None


def _adjective_ranking(tok: list[str], dets: set[str], boundary: set[str]) -> tuple[list[str], RankMatch] | None:
    """ "the lone stool", "the middle chair (of the row)", "the middle of the three chairs"."""
    for i, t in enumerate(tok):
        if t in ROW_ADJECTIVES and (i == 0 or tok[i - 1] in dets):  # "the last chair in the row"
            row = _row_end(tok, i, boundary)
            if row is not None:
                return row
        if t not in GROUP_ADJECTIVES or not (i == 0 or tok[i - 1] in dets or tok[i - 1] == "very"):
            continue
        if i >= 2 and tok[i - 2] in ("in", "at"):  # "in the middle (of ...)": a phrase, ``_phrase_ranking``
            continue
        nxt = tok[i + 1] if i + 1 < len(tok) else ""
        if not nxt or nxt in boundary or _compound(t, nxt):
            continue
        q, o = GROUP_ADJECTIVES[t]
        match = RankMatch("superlative", q, o, t)
        if nxt == "of":  # "the middle of the three chairs"; not "the middle of the table"
            found = _complement(tok, i + 1, boundary)
            if found is None:
                continue
            end, noun, match.group = found
            return [*tok[:i], *(noun or ["one"]), *tok[end:]], match
        rest = [*tok[:i], *tok[i + 1 :]]
        for j in range(i + 1, min(len(rest), i + 6)):  # "the middle chair of the row"
            found = _complement(rest, j, boundary) if rest[j] in COMPLEMENT_PREPS else None
            if found is not None:
                end, noun, match.group = found
                return [*_with_noun(rest[:j], noun), *rest[end:]], match
            if rest[j] in boundary:
                break
        return rest, match
    return None


def _phrase_ranking(tok: list[str], boundary: set[str]) -> tuple[list[str], RankMatch] | None:
    """ "the stool on its own", "the chair in the middle (of the row)", "apart from the others"."""
    for i in range(1, len(tok)):
        for words, (q, o), needs_others in GROUP_PHRASES:
            n = len(words)
            if tuple(tok[i : i + n]) != words:
                continue
            end, noun, group = i + n, [], None
            if needs_others:
                found_end = _others(tok, end, boundary)
                if found_end is None:
                    continue
                noun = [t for t in tok[end:found_end] if t not in NUMBERS and t not in ("the", "other", "all")]
                end = found_end
            elif end < len(tok) and tok[end] in ("of", "in"):
                found = _complement(tok, end, boundary)
                if found is None:
                    continue  # "in the middle of the room": the room as a landmark
                end, noun, group = found
            elif (end < len(tok) and tok[end] not in boundary and tok[end] != ",") or (q, o) == _END:
                continue  # an end is said of the group ("of the row"): "at the end (of the hallway)" is a place
            word = " ".join(tok[i:end])
            return [*_with_noun(tok[:i], noun), *tok[end:]], RankMatch("superlative", q, o, word, group=group)
    return None


def _membership(tok: list[str], dets: set[str], boundary: set[str]) -> tuple[list[str], GroupMatch] | None:
    """ "one of the twin lamps", "either of the two mugs", "one of the pair of chairs", "whichever
    of the four mugs", "the twin lamps", "the only lamp", "either lamp"."""
    for lead, (size, strict) in sorted(MEMBER_LEADS.items(), key=lambda kv: -len(kv[0])):
        n = len(lead)
        for p in range(min(2, len(tok))):
            if tuple(tok[p : p + n]) != lead or not all(t in dets for t in tok[:p]):
                continue
            k = p + n
            det = tok[k] if k < len(tok) and tok[k] in dets and tok[k] not in NUMBERS else "the"
            k += k < len(tok) and tok[k] == det
            words = [*lead, det]
            if k < len(tok) and tok[k] in NUMBERS and tok[k] != "pair":
                size, words = NUMBERS[tok[k]], [*words, tok[k]]
                k += 1
            if k + 1 < len(tok) and tok[k] in PAIR_NOUNS and tok[k + 1] == "of":
                size, words = 2, [*words, tok[k], "of"]
                k += 2
            kind: str | None
            if k < len(tok) and tok[k] in PAIR_WORDS:
                size, words = PAIR_WORDS[tok[k]] or size, [*words, tok[k]]
                kind = "pair" if PAIR_WORDS[tok[k]] == 2 or size == 2 else "group"
                k += 1
            else:
                kind = None if size is None else ("pair" if size == 2 else "group")
            return [*tok[:p], det, *tok[k:]], GroupMatch(" ".join(words), kind, size, strict)
    return _said_before_noun(tok, dets, boundary)


def _said_before_noun(tok: list[str], dets: set[str], boundary: set[str]) -> tuple[list[str], GroupMatch] | None:
    """ "the twin lamps", "the matching chairs", "the only lamp", "the one and only clock",
    "either lamp", "whichever mug"."""
    for i, t in enumerate(tok):
        nxt = tok[i + 1] if i + 1 < len(tok) else ""
        after_det = i == 0 or tok[i - 1] in dets  # (the parser has dropped a leading "the")
        if not nxt or _compound(t, nxt):
            continue
        if t in PAIR_WORDS and after_det:
            size = PAIR_WORDS[t]
            return [*tok[:i], *tok[i + 1 :]], GroupMatch(t, "pair" if size == 2 else "group", size)
        if t in ONLY_WORDS and after_det:
            return [*tok[:i], *tok[i + 1 :]], GroupMatch(t, "only", strict=False)
        if tok[i : i + 3] == ["one", "and", "only"] and after_det:
            return [*tok[:i], *tok[i + 3 :]], GroupMatch("one and only", "only", strict=False)
        if t in ("either", "whichever") and after_det and nxt not in {"of", "one", *dets, *boundary}:
            kind, size = ("pair", 2) if t == "either" else (None, None)
            return [*tok[:i], "the", *tok[i + 1 :]], GroupMatch(t, kind, size, strict=t == "either")
    return None


def _ranks(tok: list[str]) -> str | None:
    """ "comparative" / "superlative" when the sentence says one (an ordinal counts as a
    superlative), else None."""
    words = _join_two_word(tok)
    if any(t in COMPARATIVES for t in words):
        return "comparative"
    return "superlative" if any(t in SUPERLATIVES or t in ORDINALS for t in words) else None


def cut_group(tok: list[str], boundary: set[str], dets: set[str]) -> tuple[list[str], GroupMatch | None]:
    """The sentence's group words (see the tables above): the tokens without them, and what they
    say; a membership and a group ranking may both be said ("the middle one of the three chairs")."""
    ranked = _adjective_ranking(tok, dets, boundary) or _phrase_ranking(tok, boundary)
    rank = None
    if ranked is not None:
        tok, rank = ranked
    ranked_too = _ranks(tok)
    # "the one of the two vases that is nearer the clock": the comparative's group, not a pair
    member = _membership(tok, dets, boundary) if ranked_too != "comparative" else None
    if member is not None and ranked_too == "superlative":  # "whichever of the four mugs is furthest"
        member[1].strict = False  # the ranking picks the one; the size only hints the group
    if member is None:
        return (drop_arrangement(tok), GroupMatch(rank.word, rank=rank)) if rank is not None else (tok, None)
    tok, match = member[0] if member[1].kind is None else drop_arrangement(member[0]), member[1]
    if rank is not None:
        match.rank, match.word = rank, f"{match.word}; {rank.word}"
    return tok, match
