"""Room and floor mentions cut out of a sentence ("in the kitchen or the bathroom", "not on the
second floor") before its relations are read."""

from __future__ import annotations

from finder.language import floors as F
from finder.language import lexicon as L
from finder.language import vocab as V
from finder.language.wordnet import get_wordnet
from finder.plan import grammar as G
from finder.plan.parse.model import ParsedQuery, ScopeMention
from finder.plan.parse.words import BOUNDARY, DETERMINERS, FILLERS, NOUN_TERMINATORS, PRONOUNS, ROOM_PREPS
from finder.plan.rooms import room_kind

_FLOOR_PREPS = {"on", "at", "in", "of", "from"}


def _floor_ordinal(tok: list[str], j: int) -> tuple[int, int | str] | None:
    """(length, storey) of the ordinal floor word at ``j``: "ground", "top", "ninth", "9th",
    "twenty first" (``language.floors``: the first floor is storey 0, ``floors.storey``)."""
    t = tok[j]
    if t in F.FLOOR_ORDINALS:
        return 1, F.FLOOR_ORDINALS[t]
    m = F.ORDINAL_SUFFIX.fullmatch(t)
    if m and len(t) <= 8:  # "9th", "21st"; a longer number is no storey anyone lives on
        return 1, F.storey(int(m.group(1)))
    unit = F.ORDINAL_WORDS.get(tok[j + 1], 10) if t in F.TENS and j + 1 < len(tok) else 10
    if unit < 10:  # "twenty first": a tens word and a unit ordinal
        return 2, F.storey(F.TENS[t] + unit)
    return None


def _match_floor(tok: list[str], i: int) -> tuple[int, list[int | str]] | None:
    """(length, storeys) of a floor mention starting at ``i`` (prep and article included):
    "upstairs", "on the ninth floor", "the 12th level", "floor 3", and alternatives, "the first
    or second floor" ([0, 1])."""
    j = i
    if j < len(tok) and tok[j] in _FLOOR_PREPS:
        j += 1
    if j < len(tok) and tok[j] == "the":
        j += 1
    if j >= len(tok):
        return None
    if tok[j] in F.FLOOR_WORDS:
        return j + 1 - i, [F.FLOOR_WORDS[tok[j]]]
    values: list[int | str] = []
    k = j
    while k < len(tok) and (o := _floor_ordinal(tok, k)) is not None:
        values.append(o[1])
        k += o[0]
        if k + 1 < len(tok) and tok[k] in {"or", "and", ","} and _floor_ordinal(tok, k + 1) is not None:
            k += 1
            continue
        break
    if values and k < len(tok) and tok[k] in F.FLOOR_NOUNS:
        if k + 1 < len(tok) and V.canonical(f"{tok[k]} {tok[k + 1]}"):  # "the second floor lamp": an ordinal
            return None
        return k + 1 - i, values
    if j + 1 < len(tok) and tok[j] in F.FLOOR_NOUNS and tok[j + 1].isdigit() and len(tok[j + 1]) <= 6:
        return j + 2 - i, [int(tok[j + 1])]
    return None


def _match_room(tok: list[str], i: int) -> int:
    """Length of the longest room word at ``i`` (``rooms.room_kind``: the lexicon's room words and
    WordNet's; a following number is part of it: "bedroom 2")."""
    aliases = V.room_aliases()
    for n in range(min(L.MAX_ALIAS_WORDS, len(tok) - i), 0, -1):
        words = " ".join(tok[i : i + n])
        plain = V.normalize(words) == words and not tok[i + n - 1].isdigit()  # no "," inside, no number
        if words in aliases or (plain and room_kind(words)):
            return n + (1 if i + n < len(tok) and tok[i + n].isdigit() else 0)
    return 0


def _room_mentions(tok: list[str]) -> list[str]:
    """Every room word of ``tok``, longest first at each place ("master bedroom", not also "bedroom")."""
    found, i = [], 0
    while i < len(tok):
        n = _match_room(tok, i)
        if n:
            found.append(" ".join(tok[i : i + n]))
        i += max(n, 1)
    return found


def _room_ends(tok: list[str], j: int, n: int) -> bool:
    """Whether the room word ``tok[j:j+n]`` ends a room mention: the end, a boundary or a
    ranking word follows, or a number ends it ("office 2" is never a noun modifier)."""
    ends = BOUNDARY | G.RANK_STARTS | NOUN_TERMINATORS  # "in the kitchen for the pan"
    return n > 0 and (j + n == len(tok) or tok[j + n] in ends or tok[j + n - 1].isdigit())


def _room_alternatives(tok: list[str], j: int, names: list[str]) -> int:
    """Read "or (in) (the) kitchen" after a room mention ending at ``j`` into ``names``; the end."""
    while j < len(tok) and tok[j] == "or":
        k = j + 1 + (j + 1 < len(tok) and tok[j + 1] in ROOM_PREPS)
        while k < len(tok) and tok[k] in DETERMINERS:
            k += 1
        m = _match_room(tok, k) if k < len(tok) else 0
        if not _room_ends(tok, k, m):
            break
        names.append(" ".join(tok[k : k + m]))
        j = k + m
    return j


def _room_prep(tok: list[str], i: int) -> int:
    """Length of a room preposition at ``i``: "in", "inside", "from", ..., or "outside (of)"
    (a negated one), else 0."""
    if tok[i] in ROOM_PREPS:
        return 1
    if tok[i] == "outside":
        return 2 if i + 1 < len(tok) and tok[i + 1] == "of" else 1
    return 0


_SIDES = frozenset({"back", "front", "rear", "left", "right"})  # "at the back of the room": the room it is in


EXCEPT_WORDS = frozenset({"except", "excluding", "apart", "besides"})  # "apart from", "except for"
ANYWHERE = frozenset({"anywhere", "everywhere", "any", "room", "rooms", "house", "home", "flat"})


def _except_rooms(tok: list[str]) -> list[str]:
    """ "the mug in any room except the kitchen", "anywhere but the bathroom", "except in the
    bedroom": a room said as the exception is "not in" it (the mention ``_cut_scopes`` negates)."""
    out = list(tok)
    for i in range(len(out) - 1, 0, -1):
        t = out[i]
        if t not in EXCEPT_WORDS and not (t == "but" and out[i - 1] in ANYWHERE):
            continue
        j = i + 1 + (out[i + 1 : i + 2] in (["for"], ["from"]))
        j += out[j : j + 1] == ["in"]
        k = j + (out[j : j + 1] in (["the"], ["my"], ["our"]))
        if k < len(out) and _match_room(out, k) and (t != "apart" or out[i + 1 : i + 2] == ["from"]):
            out[i:j] = ["not", "in"]
            if out[i - 1] in ("anywhere", "everywhere"):  # "anywhere but the bathroom": the rest of the home
                del out[i - 1]
    return out


def _cut_scopes(tok: list[str], out: ParsedQuery) -> list[str]:
    """Remove floor mentions and prepositional room mentions, recording them in ``out``
    (``ParsedQuery.mentions``): "in the bathroom or the kitchen" one mention with two rooms, "not
    in the bathroom" / "outside the bathroom" a negated one, "on the first floor or on the
    second floor" one floor mention with two storeys."""
    keep: list[str] = []
    i = 0
    while i < len(tok):
        prep = _room_prep(tok, i)
        if prep:  # "in the (upstairs) kitchen": a hard room, unless a noun follows
            j = i + prep
            floors: list[int | str] = []
            while j < len(tok):
                fl = _match_floor(tok, j) if tok[j] not in _FLOOR_PREPS else None
                if tok[j] in DETERMINERS:
                    j += 1
                elif fl:
                    floors.extend(fl[1])
                    j += fl[0]
                else:
                    break
            n = _match_room(tok, j) if j < len(tok) else 0
            sided = keep[-1:] and keep[-1] in _SIDES  # not "in the middle of the room": the room's middle
            if sided and not n and j < len(tok) and tok[j] in ("room", "rooms") and _room_ends(tok, j, 1):
                i = j + 1  # "at the back of the room": the room it is in, no scope ("the back" is read)
                continue
            if _room_ends(tok, j, n):
                names = [" ".join(tok[j : j + n])]
                end = _room_alternatives(tok, j + n, names)
                said_not = _negation_before(keep)  # "not in the bathroom"
                negated = said_not != (tok[i] == "outside")  # "outside the bathroom"; "not outside" is in
                text = ("not " if said_not else "") + " ".join(tok[i:end])
                out.add_scope(ScopeMention("room", names, text, negated))
                if floors and not negated:  # "in the upstairs kitchen": the kitchen upstairs
                    out.add_scope(ScopeMention("floor", floors, text))
                i = end
                continue
        fl = _match_floor(tok, i)
        if fl:
            values, end = list(fl[1]), i + fl[0]
            while end < len(tok) and tok[end] == "or" and (alt := _match_floor(tok, end + 1)) is not None:
                values += alt[1]  # "on the first floor or on the second floor"
                end += 1 + alt[0]
            negated = _negation_before(keep)
            out.add_scope(ScopeMention("floor", values, ("not " if negated else "") + " ".join(tok[i:end]), negated))
            i = end
            continue
        keep.append(tok[i])
        i += 1
    return keep


def _negation_before(tokens: list[str]) -> bool:
    """Remove a "not" that ends ``tokens`` (fillers after it allowed: "not sitting"; a participle
    after "the one": "not the one folded on the counter"; "neither ... nor" denies both
    relations) and say so."""
    k = len(tokens)
    while k and (tokens[k - 1] in FILLERS | DETERMINERS | PRONOUNS - {"it"} | {"ones"} or _participle(tokens, k - 1)):
        k -= 1
    if k and tokens[k - 1] in {"not", "never", "neither", "nor"}:
        del tokens[k - 1 :]
        return True
    return False


def _participle(tokens: list[str], k: int) -> bool:
    """Whether ``tokens[k]`` is a participle said of a pronoun before it ("the one folded", "the
    ones piled", "the one that is folded"): a verb form in -ed or -ing that WordNet knows, and no
    category or colour."""
    w = tokens[k]
    if not k or tokens[k - 1] not in PRONOUNS | FILLERS | {"ones"} or not w.endswith(("ed", "ing")) or V.canonical(w):
        return False
    if w in L.COLORS or w in L.SIZES:  # "red" is no participle
        return False
    wn = get_wordnet()
    return wn is not None and bool(wn.verb_bases(w))
