"""Places said relative to the room itself, brought to the words the parser reads (issue 26, item 7).

``read(tokens, match_room, ends)`` runs on one sentence's tokens before room and floor mentions
are cut (``finder.plan.parse.parse_sentence``) and returns the tokens rewritten and the notes to
show in the plan. It reads four kinds of place, each by its grammar, not by listed examples:

- **the whole recording**: a scope over every room, "anywhere in the house", "in any room",
  "all over the flat", "throughout the apartment", "in every one of the rooms", a bare
  "anywhere" / "everywhere" / "wherever" at a sentence's end. A scope word (``SCOPE_ADVERBS``,
  ``SCOPE_PREPS``) or a quantifier (``QUANTIFIERS``) before "room(s)" or a home word: a noun no
  vocabulary category or room names whose WordNet senses include a dwelling or a building
  (``home_word``: "house", "flat", "apartment", "home", "cottage", "building"; not an outbuilding,
  "the shed", which is a place of its own). The words are
  cut and noted ("the whole recording (no room scope)"): no room is searched first;
- **the middle of the room**: "in / at / near (the very) middle / centre / center of the room /
  the floor / <a room>", "the room's centre", "mid-room", "centrally" become "in the middle of the
  room" (the in_middle relation, ``language.relations``), and a named room stays as a scope ("in
  the middle of the kitchen": in_middle, in the kitchen). "the middle of the table" (an object)
  is left as said (near the table), and so are "the middle chair" / "the middle one of the row"
  (group rankings, ``plan.grammar``);
- **a corner**: "corner" or "cornered" said as a modifier of a category ("the corner chair",
  "the cornered armchair"), where "corner X" is no category itself ("corner sofa" may be one),
  becomes "X in the corner" (in_corner); "cornered" said of the target ("it is cornered") "in the
  corner";
- **which wall**: a wall named with a qualifier ("the back wall", "the far left wall", "the north
  wall", "the window wall") is read as a wall (against_wall) and the qualifier is noted as not
  measured: which wall is the back or the far one depends on where the speaker stands or on the
  room's entrance, neither of which the recording gives. A wall named by a landmark on it ("along
  the wall with the window", "the window wall", "on the wall where the door is") becomes "on the
  same wall as the window": against_wall measured to that landmark (the target's nearest wall is
  the landmark's wall: ``evidence.relations.same_wall``);
- **which room**: a room named by what is in it ("in the room with the piano", "in whichever
  room has the bathtub", "in the room where the tv is", "in the room that has a fireplace",
  "in the bedroom that has the desk") becomes "in the same room as the piano" (the same_room
  relation, ``language.relations``), a named room staying as a scope. The landmark must name a
  category ("the room with a view" is left as said), and words that say what the target holds
  are left too ("the bookcase in the living room with two books on top");
- **which side of the room**: "on the left side of the room", "at the right-hand end of the
  kitchen" become "on the left" / "on the right" (the lateral extreme, in the recording's view,
  ``plan.grammar``), a named room staying as a scope ("on the left in the kitchen").
"""

from __future__ import annotations

from collections.abc import Callable, Collection

from finder.language import lexicon as L
from finder.language import vocab as V
from finder.language.wordnet import get_wordnet
from finder.plan import objecthood as O

MatchRoom = Callable[[list[str], int], int]

DETS = L.DETERMINERS | {"very", "dead", "exact", "whole", "entire"}
# the whole recording
SCOPE_ADVERBS = frozenset({"anywhere", "everywhere", "somewhere", "wherever", "anyplace", "everyplace"})
SCOPE_PREPS = frozenset({"in", "inside", "within", "around", "throughout", "across", "through", "about", "at", "of"})
QUANTIFIERS = frozenset({"any", "every", "all", "each", "whole", "entire", "either"})
ROOM_WORDS = frozenset({"room", "rooms"})
# words that end a clause: a bare "anywhere" ends one, and so does a scope ("every room for my glasses")
STOP = frozenset({",", ".", "and", "or", "but", "please", "then", "for", "because", "so", "if", "when", "while"})
# the middle of the room
MIDDLE = frozenset({"middle", "centre", "center"})
MIDDLE_PREPS = frozenset({"in", "at", "into", "near", "around", "towards", "toward", "on"})
# a relation phrase starts with one; "away from", "off": the middle said after them is theirs
REL_FIRST = frozenset(w.split()[0] for w in L.RELATIONS) | {"from", "off", "of", "to"}
GROUND = frozenset({"room", "floor"})
MIDDLE_WORDS = ["in", "the", "middle", "of", "the", "room"]
# which wall
WALLS = frozenset({"wall", "walls"})
WALL_LANDMARK = frozenset({"with", "where", "that", "which", "holding", "having"})
SAME_WALL = ["on", "the", "same", "wall", "as"]
WALL_PREPS = frozenset({"on", "along", "against", "by", "alongside", "beside", "near", "at", "to"})
# what WordNet files a building under (a home word names the dwelling or building recorded)
HOME_LEMMAS = O.DWELLING_LEMMAS | {"building", "edifice"}


def home_word(word: str) -> bool:
    """Whether ``word`` names the home or building a recording is of (module docstring): no
    vocabulary category and no room, and one of its WordNet noun senses a dwelling or a building."""
    wn = get_wordnet()
    if wn is None or not word or V.canonical(word) or V.room_type(word):
        return False
    if O.dwelling(word):
        return True
    for s in wn.senses(word).offsets:
        chain = {lemma for o in {s, *wn.ancestors(s)} for lemma in wn.synset(o).lemmas}
        if HOME_LEMMAS & chain and "outbuilding" not in chain:  # a shed or a barn is a place of its own
            return True
    return False


def read(tokens: list[str], match_room: MatchRoom, ends: Collection[str]) -> tuple[list[str], list[str]]:
    """The sentence's tokens with the room-relative places rewritten, and the notes (module docstring)."""
    notes: list[str] = []
    tok = _whole_recording(tokens, match_room, ends, notes)
    tok = _middle(tok, match_room, ends)
    tok = _corner(tok)
    tok = _walls(tok, match_room, ends, notes)
    tok = _rooms_with(tok, match_room)
    tok = _room_sides(tok, match_room)
    return tok, notes


def _ends_at(tok: list[str], j: int, ends: Collection[str]) -> bool:
    return j >= len(tok) or tok[j] in ends or tok[j] in STOP


def _skip(tok: list[str], j: int, words: Collection[str]) -> int:
    while j < len(tok) and tok[j] in words:
        j += 1
    return j


def _home_span(tok: list[str], i: int, match_room: MatchRoom, ends: Collection[str]) -> int:
    """End of a whole-recording scope starting at ``i``, or 0 (module docstring)."""
    j = i + (tok[i] in SCOPE_ADVERBS)
    adverb = j > i
    prep = j < len(tok) and (tok[j] in SCOPE_PREPS or tok[j : j + 2] == ["all", "over"])
    j += 2 if prep and tok[j] == "all" else int(prep)
    k = _skip(tok, j, DETS | QUANTIFIERS | {"of", "one", "ones", "the"})
    quantified = any(t in QUANTIFIERS for t in tok[j:k])
    if k < len(tok) and (_ends_at(tok, k + 1, ends) or tok[k + 1 : k + 2] == ["there"]):  # "in the house there's a mug"
        room = tok[k] in ROOM_WORDS and quantified  # "in any room", "all the rooms"
        home = not match_room(tok, k) and home_word(tok[k])  # "in the flat", "throughout the house"
        if (room and (prep or adverb or tok[i] in QUANTIFIERS)) or (home and (prep or adverb)):
            return k + 1
    if adverb and tok[i] != "somewhere" and (i + 1 >= len(tok) or tok[i + 1] in STOP):
        return i + 1  # "is there a mug anywhere"
    return 0


def _whole_recording(tok: list[str], match_room: MatchRoom, ends: Collection[str], notes: list[str]) -> list[str]:
    out: list[str] = []
    i = 0
    while i < len(tok):
        end = _home_span(tok, i, match_room, ends) if tok[i] in SCOPE_ADVERBS | SCOPE_PREPS | QUANTIFIERS else 0
        if tok[i : i + 2] == ["all", "over"]:
            end = _home_span(tok, i, match_room, ends)
        if end:
            notes.append(f"{' '.join(tok[i:end])!r}: the whole recording (no room scope)")
            i = end
            continue
        out.append(tok[i])
        i += 1
    return out


def _ground(tok: list[str], k: int, match_room: MatchRoom) -> tuple[int, list[str]]:
    """(length, room words) of the room's ground at ``k``: "room" / "floor" ([]), a room word
    (its words), else (0, [])."""
    if k < len(tok) and tok[k] in GROUND and not (k + 1 < len(tok) and tok[k + 1].isdigit()):
        return 1, []
    n = match_room(tok, k) if k < len(tok) else 0
    if n and k + n < len(tok) and tok[k + n] in GROUND:  # "the bedroom floor"
        return n + 1, tok[k : k + n]
    return n, tok[k : k + n]


def _middle_span(tok: list[str], i: int, match_room: MatchRoom, ends: Collection[str]) -> tuple[int, list[str]]:
    """(end, room words) of a middle-of-the-room phrase starting at ``i``, or (0, [])."""
    j = _skip(tok, i + (tok[i] in MIDDLE_PREPS), DETS)
    if j < len(tok) and tok[j] == "mid":  # "mid room", "in mid floor"
        n, room = _ground(tok, j + 1, match_room)
        return (j + 1 + n, room) if n and _ends_at(tok, j + 1 + n, ends) else (0, [])
    if j < len(tok) and tok[j] in {"midroom", "midfloor"}:
        return j + 1, []
    if j < len(tok) and tok[j] == "centrally":  # "placed centrally (in the room)"
        k = _skip(tok, j + 1 + (j + 1 < len(tok) and tok[j + 1] in {"in", "within", "of"}), DETS)
        n, room = _ground(tok, k, match_room)
        if n and _ends_at(tok, k + n, ends):
            return k + n, room
        return (j + 1, []) if _ends_at(tok, j + 1, ends) else (0, [])
    if j + 1 < len(tok) and tok[j] in MIDDLE and tok[j + 1] == "of":  # "in the middle of the kitchen"
        k = _skip(tok, j + 2, DETS)
        n, room = _ground(tok, k, match_room)
        return (k + n, room) if n and _ends_at(tok, k + n, ends) else (0, [])
    n, room = _ground(tok, j, match_room)  # "in the room's centre", "the kitchen centre"
    if n and j + n < len(tok) and tok[j + n] in MIDDLE and _ends_at(tok, j + n + 1, ends):
        return j + n + 1, room
    return 0, []


def _middle(tok: list[str], match_room: MatchRoom, ends: Collection[str]) -> list[str]:
    out: list[str] = []
    i = 0
    while i < len(tok):
        # without its preposition ("the room's centre") only where no relation word comes before it
        before = next((t for t in reversed(out) if t not in DETS), "")
        said_bare = tok[i] not in MIDDLE_PREPS and (tok[i] in ends or before in REL_FIRST)
        end, room = (0, []) if said_bare else _middle_span(tok, i, match_room, ends)
        if end:
            out += MIDDLE_WORDS + (["in", "the", *room] if room else [])
            i = end
            continue
        out.append(tok[i])
        i += 1
    return out


def _corner(tok: list[str]) -> list[str]:
    """ "the corner chair" -> "the chair in the corner"; "it is cornered" -> "it is in the corner"."""
    out = list(tok)
    for i in range(len(out) - 1, -1, -1):
        if out[i] not in {"corner", "cornered"} or any(t in REL_FIRST for t in out[:i]):
            continue  # the target's own modifier only: a landmark's keeps it ("by the corner sofa")
        longest = min(L.MAX_ALIAS_WORDS, len(out) - i - 1)
        n = next((n for n in range(longest, 0, -1) if V.canonical(" ".join(out[i + 1 : i + 1 + n]))), 0)
        if n and not V.canonical(" ".join(out[i : i + 1 + n])):
            out[i : i + 1 + n] = [*out[i + 1 : i + 1 + n], "in", "the", "corner"]
        elif out[i] == "cornered":
            out[i : i + 1] = ["in", "the", "corner"]
    return out


def _walls(tok: list[str], match_room: MatchRoom, ends: Collection[str], notes: list[str]) -> list[str]:
    """Qualified walls (module docstring): a landmark's wall becomes "on the same wall as" it, any
    other qualifier is cut with a note. Right to left, so an edit leaves the words before it."""
    out = list(tok)
    i = len(out) - 1
    while i > 0:
        head = out[i] in WALLS and (_ends_at(out, i + 1, ends) or out[i + 1] in WALL_LANDMARK)
        i = _one_wall(out, i, match_room, notes) if head else i - 1  # not "the wall clock"
    return out


def _one_wall(out: list[str], i: int, match_room: MatchRoom, notes: list[str]) -> int:
    """Read the wall at ``out[i]`` in place; the index to go on from (before its phrase)."""
    if any(m + match_room(out, m) == i for m in range(max(0, i - 3), i) if match_room(out, m)):
        return i - 1  # "the kitchen wall": a room's wall, no qualifier
    k = i
    while k > 0 and out[k - 1] not in DETS | WALL_PREPS and not match_room(out, k - 1):
        k -= 1
    quals = out[k:i] if k > 0 and out[k - 1] in DETS | WALL_PREPS else []
    start = _skip_back(out, k, DETS | WALL_PREPS)
    said_after = start < k and out[start] in WALL_PREPS | REL_FIRST  # "on the window wall", not "the shelf wall"
    n = next((n for n in range(len(quals), 0, -1) if V.canonical(" ".join(quals[-n:]))), 0)
    if n and said_after:  # "on the window wall": the wall the window is on
        out[start : i + 1] = [*SAME_WALL, "the", *quals[-n:]]
        return start - 1
    if quals:
        notes.append(f"{' '.join(quals)!r} of {' '.join(out[k : i + 1])!r}: which wall is not measured (any wall)")
        del out[k:i]
        i = k
    after = _landmark_after(out, i)
    if after is not None:  # "the wall with the window", "the wall where the door is"
        out[start:after] = SAME_WALL
    return start - 1


ROOM_PREPS = frozenset({"in", "inside", "within", "into"})
ROOM_DETS = DETS | {"whichever", "whatever", "which", "what"}
ROOM_HAVING = frozenset({"with", "has", "have", "having", "holds", "holding", "contains", "containing"})
ROOM_RELATIVE = frozenset({"that", "which"})  # "the room that has the piano"
ROOM_WHERE_ENDS = frozenset({"is", "are", "stands", "sits", "lives", "goes", "was", "be"})
SAME_ROOM = ["in", "the", "same", "room", "as"]
COUNT_WORDS = frozenset({"two", "three", "four", "five", "six", "seven", "eight", "several", "many", "both"})
DESCRIBING = frozenset(L.COLORS) | frozenset(L.SIZES) | frozenset(L.MATERIALS)  # words before the landmark's name


def _rooms_with(tok: list[str], match_room: MatchRoom) -> list[str]:
    """Rooms named by what is in them (module docstring): "in the room with the piano" -> "in the
    same room as the piano"; "in the bedroom with the desk" -> "in the bedroom in the same room
    as the desk". Left to right; each rewrite keeps the landmark's words."""
    out, i = list(tok), 0
    while i < len(out):
        if out[i] not in ROOM_PREPS:
            i += 1
            continue
        k = _skip(out, i + 1, ROOM_DETS)
        n = 1 if k < len(out) and out[k] in ROOM_WORDS else match_room(out, k)
        span = _room_landmark(out, k + n, named=bool(n) and out[k] not in ROOM_WORDS) if n else None
        if span is None:
            i += 1
            continue
        start, end = span
        named = [] if out[k] in ROOM_WORDS else out[i : k + n]  # a named room stays a scope
        out[i:end] = [*named, *SAME_ROOM, *out[start:end]]
        i += len(named) + len(SAME_ROOM) + (end - start)
    return out


def _room_landmark(tok: list[str], j: int, named: bool = False) -> tuple[int, int] | None:
    """(start, end) of the landmark after a room word at ``j`` ("with the piano", "that has a
    fireplace", "where the tv is": the landmark's determiner and words, and a "where" clause's
    verb); None when none follows, it names no category, or the words say what the target holds
    ("the bookcase in the living room with two books on top", "the counter in the kitchen with 2
    jars on it": a count, or a relation after the landmark). After a named room only a clause
    ("the bedroom that has the desk", "where the desk is") says which room; "in the bedroom with
    the desk" may say the target is with the desk."""
    where = j < len(tok) and (tok[j] == "where" or _reduced_where(tok, j))  # "whatever room the piano is in"
    relative = j < len(tok) and tok[j] in ROOM_RELATIVE
    j += 1 if (where and tok[j] == "where") or relative else 0
    if not where and (j >= len(tok) or tok[j] not in ROOM_HAVING or (named and not relative)):
        return None
    start = j if where else j + 1
    k = _skip(tok, _skip(tok, start, DETS), DESCRIBING)  # "with the blue sofa"
    n = next(
        (n for n in range(min(L.MAX_ALIAS_WORDS, len(tok) - k), 0, -1) if V.canonical(" ".join(tok[k : k + n]))), 0
    )
    counted = any(w.isdigit() or w in COUNT_WORDS for w in tok[start:k])
    if not n or counted or (not where and k + n < len(tok) and tok[k + n] in REL_FIRST):
        return None
    end = k + n
    if where and end < len(tok) and tok[end] in ROOM_WHERE_ENDS:  # "where the tv is": the verb goes
        del tok[end]
        if end < len(tok) and tok[end] in ROOM_PREPS:  # "the room the piano is in"
            del tok[end]
    return start, end


SIDE_PREPS = frozenset({"on", "at", "to", "in", "towards", "toward"})
SIDE_NOUNS = frozenset({"side", "end", "part", "half", "corner"}) - {"corner"}


def _room_sides(tok: list[str], match_room: MatchRoom) -> list[str]:
    """ "on the left side of the room" -> "on the left"; "... of the kitchen" -> "on the left in
    the kitchen" (module docstring)."""
    out, i = list(tok), 0
    while i < len(out):
        j = _skip(out, i + 1, DETS | {"far", "very"}) if out[i] in SIDE_PREPS else i
        side = out[j] if j < len(out) and out[j] in {"left", "right"} else None
        k = j + 1 + (j + 1 < len(out) and out[j + 1] == "hand")
        if side is None or k + 1 >= len(out) or out[k] not in SIDE_NOUNS or out[k + 1] != "of":
            i += 1
            continue
        r = _skip(out, k + 2, DETS)
        n = 1 if r < len(out) and out[r] in ROOM_WORDS else match_room(out, r)
        if not n:
            i += 1
            continue
        named = [] if out[r] in ROOM_WORDS else ["in", *out[k + 2 : r + n]]
        out[i : r + n] = ["on", "the", side, *named]
        i += 3 + len(named)
    return out


def _reduced_where(tok: list[str], j: int) -> bool:
    """ "(whatever) room the piano is in": a landmark and "is in" right after the room word."""
    k = _skip(tok, _skip(tok, j, DETS), DESCRIBING)
    if k == j:
        return False
    n = next(
        (n for n in range(min(L.MAX_ALIAS_WORDS, len(tok) - k), 0, -1) if V.canonical(" ".join(tok[k : k + n]))), 0
    )
    return bool(n) and tok[k + n : k + n + 2] in (["is", "in"], ["are", "in"], ["s", "in"])


def _skip_back(tok: list[str], k: int, words: Collection[str]) -> int:
    while k > 0 and tok[k - 1] in words:
        k -= 1
    return k


def _landmark_after(tok: list[str], i: int) -> int | None:
    """Start of the landmark phrase after "wall with (the)" / "wall where (the)" / "wall that has",
    when it names a category; None otherwise ("the wall with a crack" is no landmark)."""
    j = i + 1
    if j >= len(tok) or tok[j] not in WALL_LANDMARK:
        return None
    j += 1 + (j + 1 < len(tok) and tok[j + 1] in {"has", "have", "holds", "is"})
    k = _skip(tok, j, DETS)
    n = next(
        (n for n in range(min(L.MAX_ALIAS_WORDS, len(tok) - k), 0, -1) if V.canonical(" ".join(tok[k : k + n]))), 0
    )
    return j if n else None
