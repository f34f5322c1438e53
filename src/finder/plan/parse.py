"""Scene-independent parsing of a find-query into targets, relations, attributes, rooms and floors.

"the blue mug on the desk next to the laptop in the office" becomes::

    primary  mug (color blue)
    supports desk (on), laptop (next_to)
    hard rooms ["office"]

The grammar is deliberately shallow (English, head-final noun phrases): the query is cut at
relation phrases ("on top of", "next to", "between ... and ..."); the first piece is the
primary noun phrase, every later piece a support noun phrase (split at "and"/","), and every
relation attaches to the primary. Room and floor mentions are cut out first so that "on the
second floor" and "in the kitchen" are not read as object relations. The rule planner turns
the result into a SearchPlan against a concrete scene.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from finder import vocab as V
from finder.plan import lexicon as L
from finder.state import RelationType, TargetAttributes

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
    "both",
}
FILLERS = {
    "that",
    "which",
    "who",
    "is",
    "are",
    "was",
    "were",
    "be",
    "being",
    "sits",
    "sit",
    "sitting",
    "lies",
    "lying",
    "placed",
    "located",
    "standing",
    "stands",
    "hanging",
    "hangs",
    "kept",
    "stored",
    "found",
    "seen",
    "positioned",
    "resting",
    "rests",
    "put",
    "set",
    "just",
    "directly",
    "somewhere",
    "there",
    "here",
    "please",
    "colored",
    "coloured",
    "s",
    "thing",
    "item",
    "object",
    "right",
    "exactly",
    "immediately",
    "currently",
    "usually",
    "now",
    "again",
    "also",
    "too",
    "back",
    "pushed",
    "leaning",
    "tucked",
    "sat",
}
LEAD = {
    "find",
    "locate",
    "show",
    "me",
    "where",
    "is",
    "are",
    "can",
    "could",
    "would",
    "you",
    "please",
    "i",
    "im",
    "am",
    "looking",
    "look",
    "for",
    "at",
    "get",
    "bring",
    "point",
    "to",
    "identify",
    "search",
    "spot",
    "see",
    "what",
    "which",
    "color",
    "colour",
    "there",
    "do",
    "does",
    "we",
    "let",
    "us",
    "lets",
    "go",
    "grab",
    "fetch",
    "pick",
    "up",
    "want",
    "need",
    "help",
    "tell",
    "how",
    "many",
    "navigate",
    "walk",
    "the",
    "a",
    "an",
    "now",
    "then",
    "and",
    "hey",
    "ok",
    "okay",
}
PRONOUNS = {"it", "that", "this", "one", "them", "itself", "thing", "object"}
SAME = {"same"}
OTHER = {"another", "other", "different", "second"}
QUANTITY = {"pair", "set", "stack", "pile", "bunch", "couple", "piece"}
ROOM_PREPS = {"in", "inside", "within", "of", "from", "at", "into"}

_REL_KEYS = sorted(((tuple(k.split()), v) for k, v in L.RELATIONS.items()), key=lambda kv: -len(kv[0]))
_REL_FIRST = {k[0] for k, _ in _REL_KEYS}
BOUNDARY = _REL_FIRST | {"and", "or", ",", "that", "which", "where", "upstairs", "downstairs", "please", "who"}


@dataclass
class ParsedTarget:
    """One noun phrase: its head category (or head words when unknown) and modifiers."""

    name: str  # canonical category, or the head words when the lexicon does not know it
    known: bool
    attributes: TargetAttributes = field(default_factory=TargetAttributes)
    relation: RelationType | None = None
    rooms: list[str] = field(default_factory=list)  # room words used as modifiers ("kitchen counter")
    same: bool = False  # "the same mug"
    other: bool = False  # "another mug", "the other mug"
    text: str = ""


@dataclass
class ParsedQuery:
    primary: ParsedTarget | None
    supports: list[ParsedTarget] = field(default_factory=list)
    hard_rooms: list[str] = field(default_factory=list)  # room mentions after "in/inside/of ..."
    floors: list[int | str] = field(default_factory=list)  # 0-based storeys, or "upper"/"top"
    against_wall: bool = False
    structure_notes: list[str] = field(default_factory=list)  # "on floor", "under ceiling"


def tokenize(text: str) -> list[str]:
    text = text.lower().replace("'s", "").replace("’s", "")
    text = re.sub(r"[_\-/]+", " ", text)
    return re.findall(r"[a-z0-9]+|,", text)


def _match_floor(tok: list[str], i: int) -> tuple[int, int | str] | None:
    """(length, floor) of a floor mention starting at ``i`` (prep and article included)."""
    j = i
    if j < len(tok) and tok[j] in {"on", "at", "in", "of", "from"}:
        j += 1
    if j < len(tok) and tok[j] == "the":
        j += 1
    if j < len(tok) and tok[j] in L.FLOOR_WORDS:
        return j + 1 - i, L.FLOOR_WORDS[tok[j]]
    if j + 1 < len(tok) and tok[j] in L.FLOOR_ORDINALS and tok[j + 1] in {"floor", "level", "storey", "story"}:
        return j + 2 - i, L.FLOOR_ORDINALS[tok[j]]
    if j + 1 < len(tok) and tok[j] in {"floor", "level"} and tok[j + 1].isdigit():
        return j + 2 - i, int(tok[j + 1])
    return None


def _match_room(tok: list[str], i: int) -> int:
    """Length of the longest room word at ``i`` (a following number is part of it: "bedroom 2")."""
    aliases = V.room_aliases()
    for n in range(min(L.MAX_ALIAS_WORDS, len(tok) - i), 0, -1):
        if " ".join(tok[i : i + n]) in aliases:
            return n + (1 if i + n < len(tok) and tok[i + n].isdigit() else 0)
    return 0


def _cut_scopes(tok: list[str], out: ParsedQuery) -> list[str]:
    """Remove floor mentions and prepositional room mentions, recording them in ``out``."""
    keep: list[str] = []
    i = 0
    while i < len(tok):
        if tok[i] in ROOM_PREPS:  # "in the (upstairs) kitchen": a hard room, unless a noun follows
            j = i + 1
            floors: list[int | str] = []
            while j < len(tok):
                fl = _match_floor(tok, j) if tok[j] not in {"on", "at", "in", "of", "from"} else None
                if tok[j] in DETERMINERS:
                    j += 1
                elif fl:
                    floors.append(fl[1])
                    j += fl[0]
                else:
                    break
            n = _match_room(tok, j) if j < len(tok) else 0
            if n and (j + n == len(tok) or tok[j + n] in BOUNDARY):
                out.hard_rooms.append(" ".join(tok[j : j + n]))
                out.floors.extend(floors)
                i = j + n
                continue
        fl = _match_floor(tok, i)
        if fl:
            out.floors.append(fl[1])
            i += fl[0]
            continue
        keep.append(tok[i])
        i += 1
    return keep


def _segments(tok: list[str]) -> list[tuple[RelationType | None, tuple[str, ...], list[str]]]:
    """Cut tokens at relation phrases: [(None, (), primary tokens), (relation, phrase, tokens), ...].

    The longest relation phrase wins at each position, so "on the left of" beats "on"; the
    "and" of "between X and Y" stays inside its segment and splits it into two supports.
    """
    segs: list[tuple[RelationType | None, tuple[str, ...], list[str]]] = [(None, (), [])]
    i = 0
    while i < len(tok):
        hit = None
        if tok[i] in _REL_FIRST:
            hit = next(((k, r) for k, r in _REL_KEYS if tuple(tok[i : i + len(k)]) == k), None)
        if hit:
            segs.append((hit[1], hit[0], []))
            i += len(hit[0])
            continue
        segs[-1][2].append(tok[i])
        i += 1
    return segs


def _split_np(tokens: list[str]) -> list[list[str]]:
    parts: list[list[str]] = []
    cur: list[str] = []
    for t in tokens:
        if t in {"and", "or", ","}:
            if cur:
                parts.append(cur)
            cur = []
        else:
            cur.append(t)
    if cur:
        parts.append(cur)
    return parts


_MODIFIERS = set(L.COLORS) | set(L.SIZES) | set(L.MATERIALS) | PRONOUNS


def _split_of(tok: list[str]) -> tuple[list[str], list[str]]:
    """ "cup of coffee" -> head side ["cup"], rest ["of coffee"]; "pair of shoes" -> ["shoes"].

    An alias that contains "of" ("chest of drawers") stays whole.
    """
    if "of" not in tok:
        return tok, []
    k = tok.index("of")
    if 0 < k < len(tok) - 1 and V.canonical(" ".join(tok[k - 1 : k + 2])):
        return tok, []
    left, right = tok[:k], tok[k + 1 :]
    if not left or all(t in QUANTITY for t in left):
        return right, []
    return left, (["of " + " ".join(right)] if right else [])


def parse_np(tokens: list[str]) -> ParsedTarget | None:
    """Head category, attributes and modifier rooms of one noun phrase; None for a bare pronoun."""
    same = any(t in SAME for t in tokens)
    other = any(t in OTHER for t in tokens)
    tok = [t for t in tokens if t not in DETERMINERS | FILLERS | SAME | OTHER and t != ","]
    tok, of_rest = _split_of(tok)
    if not tok or all(t in PRONOUNS for t in tok):
        return ParsedTarget(name="", known=False, same=same, other=other) if (same or other or tok) else None
    used = [False] * len(tok)
    rooms: list[str] = []
    # head: the category span ending last (English noun phrases are head-final), longest on ties
    best = None
    for i in range(len(tok)):
        for n in range(min(L.MAX_ALIAS_WORDS, len(tok) - i), 0, -1):
            c = V.canonical(" ".join(tok[i : i + n]))
            if c and (best is None or (i + n, n) > (best[0] + best[1], best[1])):
                best = (i, n, c)
    i = 0
    while i < len(tok):  # room words as modifiers, unless they are the head itself
        n = _match_room(tok, i)
        if n and not (best and best[0] <= i < best[0] + best[1]):
            rooms.append(" ".join(tok[i : i + n]))
            used[i : i + n] = [True] * n
            i += n
        else:
            i += 1
    if best and any(not used[k] and t not in _MODIFIERS for k, t in enumerate(tok) if k >= best[0] + best[1]):
        best = None  # "towel rack": an unknown noun follows the category, so it is the head
    if best:
        used[best[0] : best[0] + best[1]] = [True] * best[1]
    attrs = TargetAttributes()
    rest: list[int] = []
    for k, t in enumerate(tok):
        if used[k]:
            continue
        nxt = tok[k + 1] if k + 1 < len(tok) else ""
        if t in L.COLOR_MODIFIERS and nxt in L.COLORS and not used[k + 1]:
            attrs.color = f"{t} {nxt}"
            used[k + 1] = True
        elif t in L.COLORS and not attrs.color:
            attrs.color = "gray" if t == "grey" else t
        elif t in L.SIZES and not attrs.size:
            attrs.size = t
        elif t in L.MATERIALS and not attrs.material:
            attrs.material = L.MATERIALS[t]
        elif t not in PRONOUNS:
            rest.append(k)
        used[k] = True
    if best:
        name, known = best[2], True
        attrs.other = [tok[k] for k in rest if tok[k] not in QUANTITY] + of_rest
    else:
        words = [tok[k] for k in rest]
        if not words and tok[-1] not in PRONOUNS:  # "the light": the only noun was read as a modifier
            words = [tok[-1]]
            for f in ("color", "size", "material"):
                if getattr(attrs, f) in (tok[-1], L.MATERIALS.get(tok[-1])):
                    setattr(attrs, f, None)
        if not words:
            return ParsedTarget(name="", known=False, attributes=attrs, same=same, other=other, rooms=rooms)
        if words[0] in QUANTITY and len(words) > 1:  # "pair of slippers"
            words = words[1:]
        words = words[-2:]
        name, known = V.singular_phrase(" ".join(words)), False
        attrs.other = attrs.other + of_rest
    return ParsedTarget(
        name=name, known=known, attributes=attrs, rooms=rooms, same=same, other=other, text=" ".join(tokens)
    )


def parse_query(query: str) -> ParsedQuery:
    """Parse a find-query (see module docstring). Never raises; an unusable query has primary None."""
    out = ParsedQuery(primary=None)
    tok = tokenize(query)
    while tok and tok[0] in LEAD:
        tok = tok[1:]
    tok = _cut_scopes(tok, out)
    extra_other: list[str] = []
    for rel, key, seg in _segments(tok):
        parts = _split_np(seg)
        if rel is None:
            out.primary = parse_np(parts[0]) if parts else None
            continue
        for part in parts:
            np_ = parse_np(part)
            if np_ is None:
                continue
            if not np_.name:
                if np_.rooms and rel in ("inside", "near"):  # "in the upstairs bathroom"
                    out.hard_rooms.extend(np_.rooms)
                continue
            head = np_.name.split()[-1]
            if head in L.STRUCTURES:
                if head.startswith("wall"):
                    out.against_wall = True
                else:
                    out.structure_notes.append(f"{rel} {head}")
                continue
            if key == ("with",) and not np_.known:  # "the mug with a red handle": a feature, not an object
                extra_other.append(" ".join(t for t in part if t not in DETERMINERS))
                continue
            np_.relation = rel
            out.supports.append(np_)
    if out.primary is not None:
        out.primary.attributes.other.extend(extra_other)
    return out
