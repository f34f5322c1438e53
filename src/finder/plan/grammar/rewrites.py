"""Idioms rewritten before a sentence is parsed: introducers, question tails, a robot addressed by
name, errands, viewpoints and clauses about the speaker, possession, distances and far sides,
places an object was moved to, the opposite side from a landmark, terse queries."""

from __future__ import annotations

from finder.language import lexicon as L
from finder.language import vocab as V
from finder.language.relations import TABLE as RELATION_TABLE
from finder.language.relations import relation
from finder.language.wordnet import get_wordnet
from finder.plan.grammar.words import _DETS, COMPARATIVES, NP_OPENERS, NUMBERS

# ---------------------------------------------------------------- ranking
# ---------------------------------------------------------------- idioms rewritten before parsing
# a lead-in that introduces the object ("I'm thinking of a lamp", "I mean the chair")
INTRODUCERS: list[tuple[str, ...]] = [
    ("thinking", "of"),
    ("think", "of"),
    ("talking", "about"),
    ("referring", "to"),
    ("asking", "about"),
]

INTRODUCERS += [("mean",), ("means",), ("want",), ("happened", "to")]  # "what happened to my keys"

# the verb a where-question ends on: "where'd the lamp go", "where has my phone got to", "where
# are my keys at" (contractions already expanded); dropped, so the question reads as its object
QUESTION_TAILS: list[tuple[str, ...]] = [
    *((v,) for v in ("go", "gone", "went", "goes", "at", "be", "disappeared", "vanished")),
    *((v, "to") for v in ("get", "got", "gotten", "go", "gone", "went", "disappear", "disappeared", "vanish")),
    *((v, "up") for v in ("end", "ended", "wind", "wound")),
    ("run", "off", "to"),
    ("wandered", "off", "to"),
]

QUESTION_TAILS.sort(key=len, reverse=True)


def drop_question_tail(tok: list[str]) -> list[str]:
    """ "where the lamp on the desk go" -> "where the lamp on the desk": a where-question's final
    verb (``QUESTION_TAILS``), when "where" is among the first four words and opens no clause on
    a noun ("the shelf where the books go": ``where_is``)."""
    at = tok.index("where") if "where" in tok[:4] else None
    if at is None or (at >= 2 and tok[at - 2] in _DETS):
        return tok
    for tail in QUESTION_TAILS:
        n = len(tail)
        if len(tok) > n + 2 and tuple(tok[-n:]) == tail:
            return tok[:-n]
    return tok


def drop_introducer(tok: list[str]) -> list[str]:
    """ "i thinking of a lamp" (contractions already expanded) -> "a lamp"; only near the start."""
    for i in range(min(4, len(tok))):
        for intro in INTRODUCERS:
            if tuple(tok[i : i + len(intro)]) == intro and i + len(intro) < len(tok):
                rest = tok[i + len(intro) :]
                if rest[0] in _DETS or rest[0] in ("one", "some", "any"):
                    return rest
    return tok


# "go to the kitchen and find the kettle": the errand's verbs after "and"
COMMAND_VERBS = {"find", "get", "bring", "grab", "fetch", "locate", "pick", "look", "show", "check", "search"}

# what a request addressed to the robot opens with after its name ("robot, go to the fridge")
ADDRESSED = COMMAND_VERBS | {"go", "navigate", "move", "head", "drive", "come", "can", "could", "would", "will"}


def vocative(tok: list[str]) -> list[str]:
    """ "robot, go to the fridge", "hey finder, find my keys": the one or two words before a first
    comma that a request follows name who is asked (said with no article), no object; dropped."""
    k = tok.index(",") if "," in tok[:3] else -1
    if 0 < k <= 2 and not _DETS & set(tok[:k]) and len(tok) > k + 2 and tok[k + 1] in ADDRESSED:
        return tok[k + 1 :]
    return tok


def errand(tok: list[str]) -> tuple[list[str], list[str]]:
    """ "go to the kitchen and find the red kettle" -> (["find", "the", "red", "kettle"], ["go",
    "to", "the", "kitchen"]): the request after "and <command verb>", and what came before it
    (where to go, read for rooms only)."""
    for k in range(1, len(tok) - 2):
        if tok[k] == "and" and tok[k + 1] in COMMAND_VERBS:
            if set(tok[k + 2 :]) <= BACK_HERE or tok[k + 2] in HANDED:  # "... and bring it (here / to the kitchen)"
                return tok[:k], []
            return tok[k + 1 :], tok[:k]
    return tok, []


# what a later request says when it only hands back what the first one named
HANDED = frozenset({"it", "them", "this", "that"})  # a later request's object that is the first one's
BACK_HERE = frozenset({"it", "them", "this", "that", "here", "there", "over", "to", "me", "us", "back", "please", "up"})


VIEWPOINT_OPENERS: list[tuple[str, ...]] = [
    ("if", "you", "are", "facing"),
    ("when", "you", "face"),
    ("if", "you", "face"),
    ("when", "facing"),
    ("while", "facing"),
    ("facing",),
    ("looking", "at"),
    ("standing", "in", "front", "of"),
    ("when", "you", "enter"),
    ("as", "you", "enter"),
]

# a later clause of the speaker's own doing: "the monitor on the left when you sit at the desk",
# "the lamp on the right as you walk in", "the mug I use when I work"
STANCE_CONJUNCTIONS = frozenset({"when", "whenever", "if", "as", "while", "once"})

STANCE_SUBJECTS = frozenset({"you", "i", "we", "someone", "somebody", "u"})

STANCE_PARTICIPLES = frozenset({"looking", "seen", "viewed", "entering", "coming"})  # after a comma


# the speaker's posture or way in, opening a sentence ("standing at the door, ...", "if you're
# sitting on the bed, ...", "as you walk in, ..."), after an optional conjunction and person
STANCE_VERBS = frozenset(
    {"facing", "looking", "standing", "sitting", "seated", "sat", "stood", "lying", "entering", "walking", "coming"}
)
STANCE_VERBS |= {"face", "look", "stand", "sit", "enter", "walk", "come"}


def _stance_opener(tok: list[str]) -> list[tuple[str, ...]]:
    """The opening words of ``tok`` up to a stance verb (``STANCE_VERBS``), as one opener; [] when
    it does not open so: "standing at the door", "if you are sitting on the bed", "when i walk in"."""
    k = int(tok[:1] != [] and tok[0] in STANCE_CONJUNCTIONS)
    k += int(tok[k : k + 1] != [] and tok[k] in STANCE_SUBJECTS)
    k += int(k > 0 and tok[k : k + 1] != [] and tok[k] in ("are", "am", "is"))
    bare = k == 0 and tok[:1] != [] and tok[0].endswith("ing")  # "standing at ...", not "look at the mug, ..."
    if k >= len(tok) or tok[k] not in STANCE_VERBS or tok[k + 1 : k + 2] == ["for"]:  # "i'm looking for"
        return []
    return [tuple(tok[: k + 1])] if k or bare else []


def viewpoint(tok: list[str]) -> tuple[list[str], list[str]]:
    """ "facing the bed, the nightstand on the left" -> (the rest, the viewpoint clause): an
    opening clause that says where the speaker stands (Nr3D's "facing ..."), up to its comma, or a
    later one a conjunction and a person open ("... when you sit at the desk", ``STANCE_*``), up to
    a comma or the end. Finder reads left and right in the viewer's frame of the recording, not
    from that stance."""
    for words in [*VIEWPOINT_OPENERS, *_stance_opener(tok)]:
        if tuple(tok[: len(words)]) == words and "," in tok[len(words) : len(words) + 8]:
            comma = tok.index(",", len(words))
            if comma + 1 < len(tok):
                return tok[comma + 1 :], tok[:comma]
    for i in range(2, len(tok) - 2):
        trail = tok[i - 1] == "," and tok[i] in STANCE_PARTICIPLES  # "..., looking at the bed from the foot"
        said = tok[i] in STANCE_CONJUNCTIONS and tok[i + 1] in STANCE_SUBJECTS | STANCE_PARTICIPLES  # "when looking"
        if trail or said:
            end = tok.index(",", i) if "," in tok[i:] else len(tok)
            return tok[:i] + tok[end + 1 :], tok[i:end]
    return tok, []


# which way an object faces: axis boxes carry no front, so these are cut and noted, never read as
# a relation ("facing away from the tv" is no "away from": the sofa may stand right by it)
FACING_VERBS = ("face", "faces", "faced", "facing", "turn", "turns", "turned", "turning", "point", "points", "pointed")
FACING_AWAY: tuple[tuple[str, ...], ...] = (
    *((v, "away", "from") for v in (*FACING_VERBS, "pointing")),
    ("with", "its", "back", "to"),
    ("with", "their", "backs", "to"),
    ("its", "back", "to"),
)


# a place the object was in before: "it used to be on the mantelpiece but ...", "it was originally by the door"
PAST_MARKERS: tuple[tuple[str, ...], ...] = (
    *(("used", "to", v) for v in ("be", "sit", "stand", "live", "hang", "go")),
    *(("was", w) for w in ("originally", "previously", "once", "formerly")),
)
_PAST_ENDS = frozenset({"but", ",", ".", "now", "and"})


def past_places(tok: list[str]) -> tuple[list[str], list[str]]:
    """(the tokens without a place said as past, the words cut): "it used to be on the mantelpiece
    but my brother moved it" says where it was, not where it is (``PAST_MARKERS``), up to "but",
    "now", "and" or a comma."""
    for i in range(len(tok)):
        words = next((w for w in PAST_MARKERS if tuple(tok[i : i + len(w)]) == w), None)
        if words is not None:
            end = next((k for k in range(i + len(words), len(tok)) if tok[k] in _PAST_ENDS), len(tok))
            return [*tok[:i], *tok[end:]], tok[i:end]
    return tok, []


def facing_away(tok: list[str], boundary: set[str]) -> tuple[list[str], list[str]]:
    """(the tokens without "facing away from the tv" / "with its back to the window", the words
    cut): which way an object faces is not measured (``FACING_AWAY``)."""
    for i in range(len(tok)):
        words = next((w for w in FACING_AWAY if tuple(tok[i : i + len(w)]) == w), None)
        if words is None:
            continue
        end = i + len(words)
        while end < len(tok) and tok[end] not in boundary and tok[end] != ",":
            end += 1
        return [*tok[:i], *tok[end:]], tok[i:end]
    return tok, []


def either_side(tok: list[str]) -> list[str]:
    """ "with the A on one side and the B on the other (side)" -> "between the A and the B"."""
    for i in range(len(tok) - 4):
        if tok[i] not in ("with", "has", "having"):
            continue
        for j in range(i + 1, len(tok) - 2):
            if tok[j : j + 3] == ["on", "one", "side"]:
                rest = tok[j + 3 :]
                if rest[:1] != ["and"]:
                    break
                for k in range(1, len(rest) - 2):
                    if rest[k : k + 3] == ["on", "the", "other"]:
                        end = k + 3 + (1 if rest[k + 3 : k + 4] in (["side"], ["one"]) else 0)
                        return [*tok[:i], "between", *tok[i + 1 : j], "and", *rest[1:k], *rest[end:]]
                break
    return tok


# "the table with two cups on it", "which shelf has three books sitting on it", "the desk that
# has a lamp next to it": the landmark named after a verb of having stands in a relation to the
# target itself ("it"), so the relation is read the other way round: on/in it -> the target
# holds the landmark; next to/beside/by/near/around it -> the same (symmetric) proximity.
HAVING = {"with", "has", "have", "having", *relation("holds").words}

_THE_TARGET = {"it", "them", "itself"}

_PARTICIPLES = {"set", "put", "sat", "kept", "laid", "left", "stood"}

# locative of the pronoun -> the relation phrase that replaces the verb of having: the landmark's
# relation to the target seen from the target (``RelationDef.having_locatives``, its inverse):
# on / in it -> "holding" (the target holds it), next to / near it -> the same phrase (symmetric);
# longest first, so "on top of" is tried before "on top" and "on"
_LOCATIVES: list[tuple[tuple[str, ...], list[str]]] = sorted(
    (
        (tuple(loc.split()), [relation("holds").words[0]] if d.inverse == "holds" else loc.split())
        for d in RELATION_TABLE
        for loc in d.having_locatives
    ),
    key=lambda lr: -len(lr[0]),
)


def _pronoun_locative(tok: list[str], j: int) -> tuple[int, list[str]] | None:
    """(end, relation phrase) when a locative aimed at the target starts at ``j``: "on it", "on
    top (of it)", "inside (it)", "next to it", "nearby"."""
    for loc, rel in _LOCATIVES:
        k = j + len(loc)
        if tuple(tok[j:k]) != loc:
            continue
        if k < len(tok) and tok[k] in _THE_TARGET:
            return k + 1, list(rel)
        if k + 1 < len(tok) and tok[k] in ("every", "each", "its"):  # "with books on every shelf": its parts
            return k + 2, list(rel)
        if loc[-1] in ("top", "inside") and (k == len(tok) or tok[k] not in ("of", "the", "a")):
            return k, list(rel)  # "with three clocks on top", "with two cups inside"
        return None
    if tok[j] == "nearby":
        return j + 1, ["near"]
    return None


CREATION_LEXFILE = 36  # WordNet's verb.creation: "paint", "embroider", "print", "write", "etch"


def _depicted(word: str) -> bool:
    """Whether ``word`` is a participle of a verb whose first WordNet sense makes an image or a
    text ("painted", "embroidered", "printed"): what is so made on an object is its pattern."""
    wn = get_wordnet()
    if wn is None or not word.endswith(("ed", "en")):
        return False
    return any(wn.verb_lexfiles(b)[:1] == (CREATION_LEXFILE,) for b in wn.verb_bases(word))


def possession(tok: list[str], boundary: set[str]) -> list[str]:
    """ "the counter with two cups on it" -> "the counter holding two cups"; "the table that has
    two chairs next to it" -> "the table next to two chairs"; "which shelf has three books" ->
    "which shelf with three books" (see ``HAVING``). A participle before the locative ("sitting",
    "stacked", "placed") goes with it; a relative pronoun before the verb is dropped. A participle
    of depicting ("with blue flowers painted on it", ``_depicted``) says a pattern: "with blue
    flowers pattern", a detail, never an object held."""
    out = list(tok)
    i = 1
    while i < len(out):
        if out[i] not in HAVING:
            i += 1
            continue
        verb = i - 1 if out[i - 1] in ("that", "which", "who") else i
        rel, span = (["with"] if out[i] in ("has", "have", "having") else [out[i]]), (i + 1, i + 1)
        for j in range(i + 1, min(len(out), i + 9)):
            found = _pronoun_locative(out, j)
            if found is not None:
                p = j - 1 if j - 1 > i and (out[j - 1].endswith(("ing", "ed")) or out[j - 1] in _PARTICIPLES) else j
                rel, span = found[1], (p, found[0])
                if p < j and _depicted(out[p]):  # "with blue flowers painted on it": a pattern, no object
                    out[p] = "pattern"
                    rel, span = ["with"], (p + 1, found[0])
                break
            if out[j] in boundary:
                break
        out = [*out[:verb], *rel, *out[i + 1 : span[0]], *out[span[1] :]]
        i = verb + len(rel)
    return out


def not_but_other(tok: list[str], relation_starts: set[str]) -> list[str]:
    """ "not the ball near the table but the other one" -> "the ball not near the table": the
    description says which object is *not* meant, so its relations are negated."""
    if not tok or tok[0] != "not" or "but" not in tok:
        return tok
    b = tok.index("but")
    after = tok[b + 1 : b + 4]
    if "other" not in after and "another" not in after:
        return tok
    desc = tok[1:b]
    for i, w in enumerate(desc):
        if i > 0 and w in relation_starts:
            return [*desc[:i], "not", *desc[i:], *tok[b + 4 :]]
    return tok


# ---------------------------------------------------------------- distances and far sides
DISTANCE_WORDS = frozenset(
    """m metre metres meter meters cm centimetre centimetres centimeter centimeters foot feet ft yard
    yards inch inches step steps pace paces arm arms length reach sight distance""".split()
)


def within_distance(tok: list[str]) -> list[str]:
    """ "within a metre of the sink", "within arm's reach of the bed": near the landmark, not
    inside it (the distance said is not measured: the relation's own threshold is used)."""
    for i, t in enumerate(tok):
        j = next((k for k in range(i + 2, min(i + 6, len(tok))) if tok[k] == "of"), None)
        if t == "within" and j is not None and DISTANCE_WORDS & set(tok[i + 1 : j]):
            return [*tok[:i], "near", *within_distance(tok[j + 1 :])]
    return tok


# the verbs that end "the table where the laptop is": the object is there
WHERE_VERBS = frozenset({"is", "are", "s", "sits", "sit", "stands", "goes", "go", "lives", "live", "belongs", "belong"})
WHERE_VERBS |= {"hang", "hangs", "hung", "lie", "lies", "rest", "rests", "stay", "stays", "stand", "sat", "stood"}


def where_is(tok: list[str]) -> list[str]:
    """ "the table where the laptop is", "the shelf where the books go": a category, "where", a
    noun phrase and a verb of being there say the object is at the category's place, read as by it
    ("the table by the laptop"); so does a noun WordNet knows after an article ("the stand where
    the tv is"). Not a clause with a subject pronoun ("where we keep the plates")."""
    wn = get_wordnet()
    for i in range(1, len(tok) - 3):
        if tok[i] != "where" or tok[i + 1] not in _DETS:
            continue
        place = tok[i - 1] in L.STRUCTURES or V.room_type(tok[i - 1]) is not None  # "the room where the tv is"
        noun = i > 1 and tok[i - 2] in _DETS and not place and wn is not None and wn.is_noun(tok[i - 1])
        if V.canonical(tok[i - 1]) is None and not noun:
            continue
        end = next((k for k in range(i + 2, len(tok)) if tok[k] in WHERE_VERBS), None)
        rest = tok[end + 1 :] if end is not None else []
        if end is not None and end > i + 2 and (not rest or rest[0] in {",", ".", "and", "usually", "normally"}):
            return [*tok[:i], "by", *tok[i + 1 : end], *rest]
    return tok


LEANING = frozenset({"leaning", "leant", "leaned", "propped", "tilted", "tipped"})
_LEANED_ON = L.STRUCTURES | {"door", "window", "doorframe"}  # what a thing leans against, not by


def leaning(tok: list[str]) -> list[str]:
    """ "the backpack leaning on the bed", "the guitar propped against the sofa": by the object it
    leans on, not on top of it ("leaning against the wall" stays against the wall)."""
    for i in range(len(tok) - 2):
        if tok[i] not in LEANING:
            continue
        j = i + 1 + (tok[i + 1] == "up")
        if j < len(tok) and tok[j] in ("on", "against"):
            head = next((t for t in tok[j + 1 : j + 4] if t not in _DETS), "")
            if head not in _LEANED_ON:
                return [*tok[:i], "by", *leaning(tok[j + 1 :])]
    return tok


# words that compare the object with another one ("identical to the one by the window"): what
# follows is the other object, and its place is not the object's
SIMILAR: tuple[tuple[str, ...], ...] = (
    ("identical", "to"),
    ("similar", "to"),
    ("same", "as"),
    ("just", "like"),
    ("like",),
    ("matching",),
    ("matches",),
    ("resembling",),
    ("resembles",),
)


def compared_with(tok: list[str]) -> tuple[list[str], list[str]]:
    """ "the chair that's identical to the one by the window", "the pillow matching the blanket":
    (the tokens without the comparison, the comparison's words); the object compared with is
    another one, so neither it nor its place is the target's (noted, not measured)."""
    for i in range(1, len(tok)):
        n = next((len(w) for w in SIMILAR if tuple(tok[i : i + len(w)]) == w), 0)
        j = i + n
        if not n or j >= len(tok) or tok[j] not in _DETS | {"this", "that", "those", "these"}:
            continue
        if tok[i - 1] in L.SUBJECT_PRONOUNS | {"would", "d", "really", "do", "not", "also"}:
            continue  # "i like the mug on the desk": a verb of the speaker
        end = next((k for k in range(j + 1, len(tok)) if tok[k] in (",", ".", "and", "but")), len(tok))
        start = i - 1 if tok[i - 1] in ("that", "which", "is", "s", "looks", "look") else i
        start -= start > 0 and tok[start - 1] in ("that", "which") and tok[start] in ("is", "s", "looks")
        return [*tok[:start], *tok[end:]], tok[start:end]
    return tok, []


# participles of laying a thing down: "over" / "across" after one is on it ("the coat draped over
# the chair"); "hanging over the table" stays above (a lamp hangs over a table, not on it)
LAID = frozenset({"draped", "thrown", "slung", "spread", "flung", "tossed", "laid", "folded", "strewn"})


def laid_over(tok: list[str]) -> list[str]:
    """ "the coat draped over the chair", "a blanket thrown across the sofa": on the object."""
    for i in range(len(tok) - 2):
        if tok[i] in LAID and tok[i + 1] in ("over", "across"):
            return [*tok[: i + 1], "on", *laid_over(tok[i + 2 :])]
    return tok


def keyword_places(tok: list[str]) -> list[str]:
    """ "mug desk blue", "remote sofa": two category words side by side with no article before
    them, that are no name together (no category, no WordNet compound), a smaller thing then large
    furniture or a fixture (the vocabulary's size class), are a terse query's object and where it
    is: "mug by desk"; attribute words said last are the object's ("mug desk blue": "blue mug by
    desk")."""
    wn = get_wordnet()
    for i in range(len(tok) - 1):
        a = V.canonical(tok[i])
        # the place may be said in two words ("cup kitchen counter", "remote coffee table")
        b = (V.canonical(" ".join(tok[i + 1 : i + 3])) if i + 2 < len(tok) else None) or V.canonical(tok[i + 1])
        if a is None or b is None or V.canonical(f"{tok[i]} {tok[i + 1]}") is not None:
            continue
        if (i and tok[i - 1] in NP_OPENERS) or tok[i] in L.MATERIALS:
            continue  # "the lamp table", "glass table": a noun phrase, its last noun the head
        if wn is not None and wn.is_noun(f"{tok[i]} {tok[i + 1]}"):
            continue
        if V.CATEGORIES[b].size == "large" != V.CATEGORIES[a].size and not V.room_type(tok[i]):
            n = 2 if V.canonical(" ".join(tok[i + 1 : i + 3])) == b and i + 2 < len(tok) else 1
            tail = tok[i + 1 + n :]
            if tail and all(w in L.COLORS or w in L.SIZES or w in L.MATERIALS for w in tail):  # "mug desk blue"
                return [*tok[:i], *tail, tok[i], "by", *tok[i + 1 : i + 1 + n]]  # the object's, not the desk's
            return [*tok[: i + 1], "by", *tok[i + 1 :]]
    return tok


# words of degree before a place: "all the way at the back", "way up on the shelf"
_WAY_PLACES = frozenset({"over", "up", "down", "back", "at", "in", "on", "to", "behind", "out", "across", "under"})


def opposite_from(tok: list[str]) -> list[str]:
    """ "all the way at the back of the room" -> "at the back of the room" (a degree said, no
    "way" to find); "in the opposite corner from the door" -> "... far from the door": the far one
    of the room's corners from it ("the opposite side of the room from the tv" is facing it,
    ``finder.language.relations``)."""
    out: list[str] = []
    i = 0
    while i < len(tok):
        if tok[i : i + 3] == ["all", "the", "way"]:
            i += 3
            continue
        if tok[i] == "way" and (not out or out[-1] not in _DETS) and tok[i + 1 : i + 2] and tok[i + 1] in _WAY_PLACES:
            i += 1
            continue
        said = out[len(out) - out[::-1].index("opposite") :] if "opposite" in out[-6:] else None
        if tok[i] == "from" and said is not None and "room" not in said and out[-1:] != ["far"]:
            out.append("far")
        out.append(tok[i])
        i += 1
    return out


_OTHER_SIDE = frozenset({"other", "far", "opposite"})


def other_side_of(tok: list[str]) -> list[str]:
    """ "the chair across the table from the window", "the chair on the other side of the table
    from the window": by the object between, and far from the one it is across from ("across
    from the window" alone, and the other side of the room, stay facing: ``relations``). Without
    a "from", "on the far side of the table" is by the table."""
    for i in range(len(tok) - 2):
        if tok[i] == "across" and tok[i + 1] in _DETS:
            j = i + 1
        elif (
            tok[i] in ("on", "at")
            and tok[i + 1 : i + 2] == ["the"]
            and tok[i + 2 : i + 3]
            and tok[i + 2] in _OTHER_SIDE
        ):
            if tok[i + 3 : i + 5] not in (["side", "of"], ["end", "of"]) or i + 5 >= len(tok):
                continue
            j = i + 5
        else:
            continue
        end = next((k for k in range(j + 1, len(tok)) if tok[k] in ("from", ",", "and", "that", "which")), len(tok))
        named = [t for t in tok[j:end] if t not in _DETS]
        if not named or "room" in named or V.room_type(" ".join(named)) or V.room_type(named[-1]):
            continue  # "across the room from the tv": facing it
        rest = tok[end:]
        if rest[:1] == ["from"]:
            rest = ["far", *rest]
        return [*tok[:i], "by", *tok[j:end], *rest]
    return tok


# participles that say where a thing was taken, not that it is going anywhere ("moved to the window")
GOAL_PARTICIPLES = frozenset({"stuck", "brought", "taken", "put", "set", "pinned", "held"})

NOT_GOALS = frozenset({"used", "supposed", "meant", "going", "belonged", "related", "next", "close"})


def goal_place(tok: list[str]) -> list[str]:
    """ "the plant that's been moved to the window", "the chair pulled up to the desk", "the note
    taped to the fridge": a participle and "to" a landmark say where the thing is now, read as by
    it (near it; a relation to a wall is the wall's). "used to", "going to" and a bare verb ("to
    get to the bathroom") are left."""
    wn = get_wordnet()
    for i in range(1, len(tok) - 2):
        k = i - 1 - (tok[i - 1] == "up" and i > 1)  # "pulled up to the desk"
        verb = tok[k]
        if tok[i] != "to" or verb in NOT_GOALS or tok[i + 1] not in NP_OPENERS:
            continue
        said = verb in GOAL_PARTICIPLES or (verb.endswith("ed") and wn is not None and bool(wn.verb_bases(verb)))
        if said:
            return [*tok[:k], "by", *goal_place(tok[i + 1 :])]
    return tok


def far_side(tok: list[str]) -> list[str]:
    """ "the mug on the far left of the counter", "at the far right end of the shelf": on the
    landmark, and the side's extreme among what is there ("... on the counter on the far left":
    the leftmost); "to the far left of the sofa" is left of it."""
    for i in range(len(tok) - 4):
        prep, the, far, side = tok[i : i + 4]
        j = i + 4 + (tok[i + 4 : i + 5] in (["side"], ["end"]))
        if the != "the" or far != "far" or side not in ("left", "right") or tok[j : j + 1] != ["of"]:
            continue
        k = j + 1 + (tok[j + 1 : j + 2] == ["the"])
        if tok[k : k + 1] in (["room"], ["rooms"]) or V.room_type(" ".join(tok[k : k + 2])) or V.room_type(tok[k]):
            continue  # "on the far left side of the kitchen": a side of the room (``plan.room_places``)
        if prep == "to":
            return [*tok[: i + 2], side, *tok[j:]]
        if prep in ("on", "at"):
            return [*tok[:i], "on", *tok[j + 1 :], "on", "the", "far", side]
    return tok


def named_for(tok: list[str]) -> list[str]:
    """ "the stand for the tv" -> "the tv stand", "a rack for shoes" -> "a shoe rack": a head noun
    and its "for" phrase that together name another category than the head's; any other "for"
    phrase is left ("the lid for the pot", "a cup for the tea", "the remote for the tv")."""
    out = list(tok)
    for i in range(len(out) - 2, 0, -1):
        if out[i] != "for":
            continue
        j = i + 1 + (out[i + 1] in NP_OPENERS)
        if j >= len(out):
            continue
        named = V.canonical(f"{V.singular_phrase(out[j])} {out[i - 1]}")
        if named is not None and named != V.canonical(out[i - 1]):  # another category than the head's
            out[i - 1 : j + 1] = [V.singular_phrase(out[j]), out[i - 1]]
    return out


def side_one(tok: list[str]) -> list[str]:
    """ "the two chairs by the window, the left one" -> "..., the one on the left": a side word
    before "one" after a comma is the side's extreme, said as its phrase."""
    out = list(tok)
    for i in range(len(out) - 3, 0, -1):
        if out[i - 1] == "," and out[i] == "the" and out[i + 1] in ("left", "right") and out[i + 2] in ("one", "ones"):
            out[i : i + 3] = ["the", out[i + 2], "on", "the", out[i + 1]]
    return out


# words that soften the adjective after them: "the mug that's kind of blue", "a sort of tall lamp"
SOFTENERS = (("kind", "of"), ("sort", "of"), ("a", "bit"), ("a", "little"), ("slightly",), ("somewhat",), ("kinda",))


SOFTENED_PLACES = frozenset(
    {"to", "behind", "above", "below", "under", "over", "beside", "off", "away", "left", "right"}
)


def softened(tok: list[str]) -> list[str]:
    """ "kind of blue", "a bit big", "slightly taller", "a little to the left of": a softener
    before an adjective (the lexicon's colours, sizes and states, or WordNet's), a comparative
    (the grammar's) or a place word is dropped; the word after it is what was said ("a kind of vase" and "a little
    mug" name a vase and a small mug, and stay)."""
    wn = get_wordnet()
    out: list[str] = []
    i = 0
    while i < len(tok):
        n = next((len(s) for s in SOFTENERS if tuple(tok[i : i + len(s)]) == s), 0)
        after = tok[i + n] if n and i + n < len(tok) else ""
        adjective = after in L.COLORS or after in L.STATES or (wn is not None and wn.is_adjective(after))
        said = adjective or after in COMPARATIVES or after in SOFTENED_PLACES
        if after and said and not V.canonical(after):
            i += n
            continue
        out.append(tok[i])
        i += 1
    return out


def side_of_group(tok: list[str]) -> list[str]:
    """ "the monitor on the right of the two", "the chair on the left of the three chairs": a side
    of the target's own group, not of a landmark ("of the table"): read as "on the right out of
    the two" (with the group's noun said, "of the two monitors", the relation reader sees it)."""
    for i in range(len(tok) - 5):
        if tok[i : i + 2] == ["on", "the"] and tok[i + 2] in ("left", "right") and tok[i + 3 : i + 5] == ["of", "the"]:
            named = i + 6 < len(tok) and V.canonical(V.singular(tok[i + 6])) is not None  # "of the two monitors"
            if tok[i + 5] in NUMBERS and tok[i + 5] not in ("both", "pair") and not named:
                return [*tok[: i + 3], "out", *tok[i + 3 :]]
    return tok
