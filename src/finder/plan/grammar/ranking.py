"""Ranking phrases cut out of a sentence (``cut_ranking``): superlatives, comparatives, ordinals
"from" a side or a landmark, side phrases, and partitives (``cut_partitive``)."""

from __future__ import annotations

from functools import cache

from finder.language import vocab as V
from finder.language.wordnet import get_wordnet
from finder.plan.grammar.words import (
    _DETS,
    COMPARATIVES,
    DISTANCE_PREPS,
    NUMBERS,
    ORDINALS,
    SIDES,
    SUPERLATIVES,
    TWO_WORD,
    Order,
    RankMatch,
)
from finder.state import RankForm, RankQuantity

# "farthest to the left", "the one most to the right", "the chair furthest back": a distance
# superlative (or "most") pointing at a side is that side's superlative
SIDE_SUPERLATIVE = {"left": "leftmost", "right": "rightmost", "front": "frontmost", "back": "backmost"}

_SIDE_LEADS = {"farthest", "furthest", "most"}

_SIDE_PREPS = {"to", "toward", "towards", "on", "at"}


def _side_superlative(tok: list[str], i: int) -> tuple[int, str] | None:
    """ "furthest (to the) left (side)" at ``i``: (length, superlative word), unless the side opens
    a relation ("furthest to the left of the sofa" keeps its landmark)."""
    if tok[i] not in _SIDE_LEADS:
        return None
    j = i + 1
    if j < len(tok) and tok[j] in _SIDE_PREPS:
        j += 1 + (j + 1 < len(tok) and tok[j + 1] == "the")
    if j >= len(tok) or tok[j] not in SIDE_SUPERLATIVE or _side_is_relation(tok, j):
        return None
    end = j + 1 + (j + 1 < len(tok) and tok[j + 1] in {"side", "end"})
    return end - i, SIDE_SUPERLATIVE[tok[j]]


def _join_two_word(tok: list[str]) -> list[str]:
    out: list[str] = []
    i = 0
    while i < len(tok):
        side = _side_superlative(tok, i)
        if side is not None:
            out.append(side[1])
            i += side[0]
            continue
        pair = tuple(tok[i : i + 2])
        if len(pair) == 2 and pair in TWO_WORD and not (pair[0] == "far" and _side_is_relation(tok, i + 1)):
            out.append(TWO_WORD[(pair[0], pair[1])])
            i += 2
        else:
            out.append(tok[i])
            i += 1
    return out


def _side_is_relation(tok: list[str], i: int) -> bool:
    """Whether the side word at ``i`` opens a binary relation ("left of", "left side of the bed")."""
    rest = tok[i + 1 : i + 4]
    return bool(rest) and (rest[0] == "of" or rest[:2] == ["side", "of"] or rest[:3] == ["hand", "side", "of"])


def _reference_span(tok: list[str], start: int, boundary: set[str]) -> int:
    """End (exclusive) of the landmark noun phrase starting at ``start``."""
    j = start
    while j < len(tok) and (tok[j] not in boundary or (j == start and tok[j] in _DETS)):
        j += 1
    return j


def _take_reference(tok: list[str], i: int, boundary: set[str]) -> tuple[list[str], list[str]]:
    """After a distance word at ``i``: (tokens without the word and its landmark, landmark)."""
    j = i + 1
    if j < len(tok) and tok[j] == "away":
        j += 1
    if j < len(tok) and tok[j] in DISTANCE_PREPS:
        j += 1
    if j < len(tok) and tok[j] in _DETS | {"it", "me", "us"}:  # post-nominal: "nearest (to) the door", "to me"
        end = _reference_span(tok, j, boundary)
        return tok[:i] + tok[end:], tok[j:end]
    rest = tok[:i] + tok[j:]  # pre-nominal: "the nearest chair to the door"
    for k in range(i, len(rest)):
        if rest[k] in boundary - {"to", "from"}:
            break
        if rest[k] in {"to", "from"}:
            end = _reference_span(rest, k + 1, boundary)
            return rest[:k] + rest[end:], rest[k + 1 : end]
    return rest, []


def _from_side(tok: list[str], i: int, boundary: set[str]) -> tuple[list[str], RankMatch | None]:
    """An ordinal at ``i``: "second chair from the door", "third from the left", "first on the right"."""
    index = ORDINALS[tok[i]]
    rest = tok[:i] + tok[i + 1 :]
    word = tok[i]
    if i + 1 < len(tok) and tok[i + 1] in SUPERLATIVES:  # "second largest", "second closest to"
        q, o = SUPERLATIVES[tok[i + 1]]
        if q == "distance":
            rest, ref = _take_reference(rest, i, boundary)
            if not ref:
                return rest, RankMatch("ordinal", "depth", o, f"{word} {tok[i + 1]}", index)
            return rest, RankMatch("ordinal", q, o, f"{word} {tok[i + 1]}", index, reference=ref)
        return rest[:i] + rest[i + 1 :], RankMatch("ordinal", q, o, f"{word} {tok[i + 1]}", index)
    for k in range(i, len(rest)):
        if rest[k] in {"from", "on", "at", "to"} and k + 1 < len(rest):
            j = k + 1 + (rest[k + 1] in _DETS)
            j += j < len(rest) and rest[j] == "far"
            side = rest[j] if j < len(rest) else ""
            if side in SIDES and not _side_is_relation(rest, j):
                q, o = SIDES[side]
                end = j + 1 + (j + 1 < len(rest) and rest[j + 1] in {"side", "end"})
                return rest[:k] + rest[end:], RankMatch("ordinal", q, o, f"{word} {rest[k]} the {side}", index)
            if rest[k] == "from":
                end = _reference_span(rest, k + 1, boundary)
                ref = rest[k + 1 : end]
                return rest[:k] + rest[end:], RankMatch(
                    "ordinal", "distance", "min", f"{word} from", index, reference=ref
                )
        if rest[k] in boundary:
            break
    return tok, None


def _side_phrase(tok: list[str], i: int) -> tuple[int, str] | None:
    """ "on the (far) left" / "to the right (side)" / "at the (very) top" / "in the back" at ``i``
    without a landmark: (length, side)."""
    if tok[i] not in {"on", "to", "at", "in"}:
        return None
    j = i + 1 + (i + 1 < len(tok) and tok[i + 1] in _DETS)
    j += j < len(tok) and tok[j] in {"far", "very"}
    sides = {"left", "right"} | ({"top", "bottom", "front", "back"} if tok[i] in {"at", "in"} else set())
    if j >= len(tok) or tok[j] not in sides or _side_is_relation(tok, j):
        return None
    n = j + 1 - i
    if j + 1 < len(tok) and tok[j + 1] == "end":  # "at the left end"
        n += 1
    elif j + 1 < len(tok) and tok[j + 1] in {"side", "hand"}:
        n += 1 + (tok[j + 1] == "hand" and j + 2 < len(tok) and tok[j + 2] == "side")
    return n, tok[j]


def _group(tok: list[str], i: int) -> tuple[list[str], int | None]:
    """ "of (the) two" right after a comparative at ``i``: the group size, its words removed."""
    j = i
    if j < len(tok) and tok[j] == "of":
        k = j + 1 + (j + 1 < len(tok) and tok[j + 1] == "the")
        if k < len(tok) and tok[k] in NUMBERS:
            return tok[:j] + tok[j:k] + tok[k + 1 :], NUMBERS[tok[k]]
    for t in tok:  # "the smaller of two vases", "of the two vases, the smaller"
        if t in NUMBERS and t not in {"pair"}:
            return tok, NUMBERS[t]
    return tok, None


# "counting from the door, the second chair": where an ordinal is counted from, said apart
COUNTING_VERBS = {"counting", "starting", "going", "numbering"}


def counting_from(tok: list[str]) -> list[str]:
    """ "counting from the Y, the second X" / "the second X, counting from the left" -> "the
    second X from the Y": the origin phrase moved after the ordinal's noun phrase, where
    ``_from_side`` reads it. Only in a sentence with an ordinal."""
    if not any(t in ORDINALS for t in tok):
        return tok
    for i in range(len(tok) - 2):
        if tok[i] in COUNTING_VERBS and tok[i + 1] == "from":
            end = tok.index(",", i) if "," in tok[i:] else len(tok)
            origin = tok[i + 1 : end]
            before = tok[:i]
            after = tok[end + 1 :] if end < len(tok) else []
            if before and before[-1] == ",":
                before = before[:-1]
            rest = before + after
            if not any(t in ORDINALS for t in rest):
                return tok
            return rest + origin
    return tok


@cache
def _graded_bases() -> dict[str, tuple[RankQuantity, Order]]:
    """The adjective each comparative grades, read off the comparatives' spelling ("taller":
    tall, "bigger": big, "larger": large; "farther": far), with its quantity and order."""
    from finder.language.spelling import parts_of_speech

    out: dict[str, tuple[RankQuantity, Order]] = {"far": COMPARATIVES["farther"]}
    for w, qo in COMPARATIVES.items():
        if w.endswith("er"):
            stem = w[:-2]
            for base in (stem, stem + "e", stem[:-1] if len(stem) > 2 and stem[-1] == stem[-2] else ""):
                pos = parts_of_speech(base) if base else ""
                if base and base not in out and (pos is None or "3" in pos or "5" in pos):  # an adjective
                    out[base] = qo
    return out


def _opposite(words: dict[str, tuple[RankQuantity, Order]], q: RankQuantity, o: Order) -> str | None:
    want = (q, "min" if o == "max" else "max")
    return next((w for w, qo in words.items() if qo == want), None)


def less_than(tok: list[str]) -> list[str]:
    """ "less tall" -> "shorter", "the least far" -> "the nearest": "less" / "least" before an
    adjective a comparative grades is the opposite comparative / superlative of the same quantity."""
    out: list[str] = []
    i = 0
    while i < len(tok):
        t, nxt = tok[i], tok[i + 1] if i + 1 < len(tok) else ""
        qo = _graded_bases().get(nxt) if t in ("less", "least") else None
        word = _opposite(COMPARATIVES if t == "less" else SUPERLATIVES, *qo) if qo else None
        if word is not None:
            out.append(word)
            i += 2
            continue
        out.append(t)
        i += 1
    return out


def _out_of(tok: list[str]) -> list[str]:
    """ "the bigger one out of the vase and the jar" -> "the bigger of the vase and the jar": a
    ranking's "(one) out of" is its "of"."""
    for i, t in enumerate(tok[:-2]):
        if t in SUPERLATIVES or t in COMPARATIVES:
            n = 3 if tok[i + 1 : i + 4] == ["one", "out", "of"] else 2 if tok[i + 1 : i + 3] == ["out", "of"] else 0
            if n:
                return [*tok[: i + 1], "of", *tok[i + 1 + n :]]
    return tok


def _ranked_of(tok: list[str]) -> list[str]:
    """ "the nearer of the two lamps to the bed" -> "the two lamps nearer to the bed": a distance
    ranking said before the group it ranks, its landmark after; the group is the subject."""
    tok = _out_of(tok)
    for i, t in enumerate(tok[:-3]):
        q = (SUPERLATIVES.get(t) or COMPARATIVES.get(t) or ("", ""))[0]
        if q != "distance" or tok[i + 1] != "of":
            continue
        k = next((j for j in range(i + 3, len(tok)) if tok[j] in ("to", "from")), None)
        if k is not None:
            return [*tok[: i - (i > 0 and tok[i - 1] == "the")], *tok[i + 2 : k], t, *tok[k:]]
    return tok


def cut_ranking(tok: list[str], boundary: set[str], dets: set[str]) -> tuple[list[str], RankMatch | None]:
    """Find the sentence's first ranking phrase; return the tokens without it, and the ranking."""
    tok = _join_two_word(counting_from(less_than(_ranked_of(tok))))
    for i, t in enumerate(tok):
        prev = tok[i - 1] if i else ""
        nxt = tok[i + 1] if i + 1 < len(tok) else ""
        storey = nxt in {"floor", "level", "storey", "story"} and not V.canonical(" ".join(tok[i + 1 : i + 3]))
        if t in ORDINALS and not storey:  # "second floor" is a storey, "second floor lamp" an ordinal
            rest, match = _from_side(tok, i, boundary)
            if match:
                return rest, match
        elif t in SUPERLATIVES or t in COMPARATIVES:
            form: RankForm = "superlative" if t in SUPERLATIVES else "comparative"
            q, o = SUPERLATIVES.get(t) or COMPARATIVES[t]
            if q == "distance":
                rest, ref = _take_reference(tok, i, boundary)
                if ref:
                    return rest, RankMatch(form, q, o, t, reference=ref)
                return rest, RankMatch(form, "depth", o, t)
            rest = tok[:i] + tok[i + 1 :]
            group = None
            if form == "comparative":
                rest, group = _group(rest, i)
            return rest, RankMatch(form, q, o, t, group=group)
        elif (side := _side_phrase(tok, i)) is not None and (i + side[0] == len(tok) or tok[i + side[0]] in boundary):
            q, o = SIDES[side[1]]
            start = i - 3 if tok[max(i - 3, 0) : i] == ["all", "the", "way"] else i  # "all the way to the left"
            return tok[:start] + tok[i + side[0] :], RankMatch("superlative", q, o, f"on the {side[1]}")
        elif (
            t in SIDES
            and (prev in dets or i == 0)
            and nxt
            and nxt not in boundary | {"of", "side", "hand", "end"} | _OBJECT_PRONOUNS  # "I left it on ..."
            and not any(x in boundary for x in tok[:i])  # a landmark's "front door", "back burner"
            and not _side_name(t, nxt)  # "the front door", "the back room": one name
        ):
            q, o = SIDES[t]  # "the left chair", "the top shelf", "the bottom drawer"
            return tok[:i] + tok[i + 1 :], RankMatch("superlative", q, o, t)
    return tok, None


# after "left" these make it the verb ("I left it on the table"), never the side
_OBJECT_PRONOUNS = frozenset({"it", "them", "him", "her", "me", "us", "this", "that", "these", "those", "my", "your"})


def _side_name(side: str, noun: str) -> bool:
    """Whether a side word and the noun after it are one name WordNet knows ("front door", "back
    room", "back burner"): the side is then no ranking ("the top shelf", "the left chair" are)."""
    wn = get_wordnet()
    return wn is not None and wn.is_noun(f"{side} {noun}")
