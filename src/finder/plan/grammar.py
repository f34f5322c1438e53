"""The referring-expression grammar the rule planner reads queries with, and its ranking rules.

``finder.plan.parse`` implements the grammar below over lower-cased word tokens; this module
holds the sentence and ranking rules (superlatives, comparatives, ordinals, partitives).
Grammar (EBNF-ish; ``[x]`` optional, ``{x}`` repeated, ``|`` alternatives)::

    description = sentence { ("." | "?" | "!" | ";") sentence } ;
    sentence    = [ wrapper ] [ partitive "," ] subject [ copula ] { modifier } ;
    wrapper     = "could you find" | "i'm looking for" | "where did i put" | "can you tell me
                   where" | "this is" | "there is" | "i'm thinking of" | ... (dropped; so is a
                   where-question's final verb: "where'd the X go", "... got to", QUESTION_TAILS) ;
    partitive   = ("of" | "among" | "out of") [ "all" ] np ;   (* names the target of "the one" *)
    subject     = np | pronoun ;                        (* "it", "this", "the one", "that" *)
    np          = { det | number | adjective | ranking-word | noun-modifier } head [ "of" np ] ;
    adjective   = colour | size | material | state | "made of" material ;
    head        = known category (longest alias, head-final) | unknown noun (WordNet-resolved) ;
    modifier    = [ "not" ] relation np { ("and" | "or" | ",") np }     (* binary relation *)
                | [ "not" ] "between" np "and" np                        (* ternary: two supports *)
                | "against the wall" | "in the corner"                    (* primary relations *)
                | scope | ranking-phrase ;
    scope       = [ "not" ] room-prep [ det ] [ floor ] room { "or" [ room-prep ] [ det ] room }
                | "outside" [ "of" ] [ det ] room                      (* a negated room *)
                | [ "not" ] floor-phrase { "or" floor-phrase } ;       (* hard rooms, floors *)
    floor-phrase = [ "on" | "at" | "in" ] [ "the" ] ( ordinal { ("or" | "and" | ",") ordinal }
                  ( "floor" | "level" | "storey" ) | ( "floor" | "level" ) number | "upstairs" | ... ) ;
    ranking-phrase =
          superlative [ "away" ] [ "to" | "from" ] np        (* "nearest (to) the door" *)
        | comparative [ "of" [ "the" ] number ]              (* "smaller of the two" *)
        | ordinal [ superlative ] head "from" ( side | np )  (* "second chair from the door" *)
        | ["all the way"] ("on" | "to" | "at") "the" [ "far" | "very" ] side [ "end" ]
                                                             (* "the cup on the left" *)
        | ("farthest" | "furthest" | "most") [ ("to" | "towards" | "on" | "at") [ "the" ] ] side
                                                             (* left/right/front/back: "leftmost" *)
        | det ( side | "top" | "bottom" ) head ;             (* "the left chair", "top shelf" *)
    side        = "left" | "right" | "top" | "bottom" | "front" | "back" ;

Idioms rewritten first: "with the A on one side and the B on the other" is "between the A and
the B"; "not the X <relation> Y but the other one" is "the X not <relation> Y"; "at the
greatest / least distance from Y" is "farthest / nearest from Y"; in a sentence with an ordinal,
"counting (starting, going) from the Y, the second X" and "the second X, counting from the left"
are "the second X from the Y / the left"; a verb of having with a locative aimed back at the
target ("the shelf with three books on it", "which table has two chairs next to it") is the
relation read the other way round ("the shelf holding three books", "the table next to two
chairs"; ``possession``).

Sentences after the first describe the target when their subject is a pronoun ("it", "this",
"the one") or the target's head noun again ("The chair is at the table"): their attributes,
relations and ranking merge onto the target. A sentence whose subject is another object and
whose relation names the target by pronoun ("A lamp is on it") adds that object as a support
with the inverse relation (holds for on / in it); other sentences about other objects are noted
and skipped.

Reference frame: left/right, in front of/behind, leftmost/rightmost and from the left/right are
the *viewer's*, i.e. the camera of the recording's frames that show the objects (lateral grows
to the viewer's right, depth away from the viewer), as ScanRefer/Nr3D annotators describe what
they see. "in front of X" means between the viewer and X.

Ranking readings (``RankingSpec``): nearest/closest/farthest/furthest [to/from] Y -> distance
min/max with reference Y (without a landmark: ``depth`` min/max, distance from the viewer);
largest/biggest/smallest/tiniest -> volume; tallest/shortest -> height; longest -> length;
highest/topmost/top -> top max, lowest/bottom-most/bottom -> bottom min; leftmost/rightmost ->
lateral min/max; frontmost/backmost -> depth min/max. A comparative ("taller", "closer to")
has form "comparative" and ``group`` when a number is said ("of the two" -> 2). An ordinal
("second ... from the door", "third from the left", "second largest") has form "ordinal" and
``index``; "from the right/top/back" reverses the order of the left/bottom/front reading.

Group readings (``cut_group``, tables under "groups" below; definitions in
``finder.evidence.groups``): lone / solitary / isolated X, "X on its own / by itself / apart from
the others" -> isolation max; the middle / centre X (of the row / of the three), "X in the middle
(of the row)", "X between the other two" -> centrality min; "one of the twin / two Xs", "either
of the two Xs", "one of the pair of Xs" -> a pair (``GroupSpec``); "one / any of the three Xs" ->
a group of three; "whichever of the four Xs" (or a stated size beside a superlative) -> a size
hint; "the only X" -> the one that fits. Beside a comparative a stated size is the comparative's
("the one of the two vases that is nearer the clock").
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import cache

from finder.language import vocab as V
from finder.language.lexicon import NP_DETERMINERS
from finder.language.relations import TABLE as RELATION_TABLE
from finder.language.relations import relation
from finder.language.wordnet import get_wordnet
from finder.state import RankForm, RankQuantity

Order = str  # "min" | "max"

# quantity and order of each superlative / comparative word
SUPERLATIVES: dict[str, tuple[RankQuantity, Order]] = {
    "nearest": ("distance", "min"),
    "closest": ("distance", "min"),
    "farthest": ("distance", "max"),
    "furthest": ("distance", "max"),
    "largest": ("volume", "max"),
    "biggest": ("volume", "max"),
    "smallest": ("volume", "min"),
    "tiniest": ("volume", "min"),
    "littlest": ("volume", "min"),
    "tallest": ("height", "max"),
    "shortest": ("height", "min"),
    "longest": ("length", "max"),
    "widest": ("length", "max"),
    "highest": ("top", "max"),
    "topmost": ("top", "max"),
    "uppermost": ("top", "max"),
    "lowest": ("bottom", "min"),
    "bottommost": ("bottom", "min"),
    "lowermost": ("bottom", "min"),
    "leftmost": ("lateral", "min"),
    "rightmost": ("lateral", "max"),
    "frontmost": ("depth", "min"),
    "foremost": ("depth", "min"),
    "backmost": ("depth", "max"),
    "rearmost": ("depth", "max"),
}
COMPARATIVES: dict[str, tuple[RankQuantity, Order]] = {
    "nearer": ("distance", "min"),
    "closer": ("distance", "min"),
    "farther": ("distance", "max"),
    "further": ("distance", "max"),
    "larger": ("volume", "max"),
    "bigger": ("volume", "max"),
    "smaller": ("volume", "min"),
    "tinier": ("volume", "min"),
    "taller": ("height", "max"),
    "shorter": ("height", "min"),
    "longer": ("length", "max"),
    "wider": ("length", "max"),
    "higher": ("top", "max"),
    "lower": ("bottom", "min"),
}
SIDE_WORDS = {"left", "right", "top", "bottom", "front", "back"}
# "most distant", "bottom most", "left most", "top most": two words for one superlative
TWO_WORD = {
    ("most", "distant"): "farthest",
    ("more", "distant"): "farther",
    ("bottom", "most"): "bottommost",
    ("top", "most"): "topmost",
    ("left", "most"): "leftmost",
    ("right", "most"): "rightmost",
    ("front", "most"): "frontmost",
    ("back", "most"): "backmost",
    ("far", "left"): "leftmost",
    ("far", "right"): "rightmost",
}
# "at the greatest distance from the stove", "the least distance to the door"
for _w in ("greatest", "largest", "biggest", "longest", "furthest", "farthest", "maximum", "most"):
    TWO_WORD[(_w, "distance")] = "farthest"
for _w in ("least", "smallest", "shortest", "minimum", "closest", "nearest"):
    TWO_WORD[(_w, "distance")] = "nearest"
ORDINALS = {
    "first": 1,
    "1st": 1,
    "second": 2,
    "2nd": 2,
    "third": 3,
    "3rd": 3,
    "fourth": 4,
    "4th": 4,
    "fifth": 5,
    "5th": 5,
    "sixth": 6,
    "6th": 6,
}
# words that open a ranking phrase: after a room word they end the room mention ("in the office
# furthest to the right"), where a noun would make the room a modifier ("the kitchen counter")
RANK_STARTS = {*SUPERLATIVES, *COMPARATIVES, *ORDINALS, *(k[0] for k in TWO_WORD if k[0] not in SIDE_WORDS)}
NUMBERS = {"two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7, "eight": 8, "both": 2, "pair": 2}
NUMBERS |= {str(n): n for n in range(2, 21)}
# the side an ordinal counts from / a positional adjective names -> (quantity, order)
SIDES: dict[str, tuple[RankQuantity, Order]] = {
    "left": ("lateral", "min"),
    "right": ("lateral", "max"),
    "top": ("top", "max"),
    "bottom": ("bottom", "min"),
    "front": ("depth", "min"),
    "back": ("depth", "max"),
    "rear": ("depth", "max"),
}
DISTANCE_PREPS = {"to", "from", "of", "by"}
_DETS = NP_DETERMINERS


@dataclass
class RankMatch:
    """A ranking read from a sentence; ``reference`` holds the landmark's tokens (distance only)."""

    form: RankForm
    quantity: RankQuantity
    order: Order
    word: str
    index: int = 1
    group: int | None = None
    reference: list[str] = field(default_factory=list)


# ---------------------------------------------------------------- tokens and sentences
_CONTRACTIONS = [
    (r"\bcan['’]t\b", "can not"),
    (r"\bwon['’]t\b", "will not"),
    (r"n['’]t\b", " not"),
    (r"\b(where|what|who|how)['’]d\b", r"\1 did"),  # "where'd the lamp go": a past question
    (r"['’](s|m|re|ll|ve|d)\b", ""),
]


def expand_contractions(text: str) -> str:
    """ "isn't" -> "is not", "can't" -> "can not", "I'm" -> "I", "it's" -> "it" (lower-cased)."""
    text = text.lower()
    for pattern, repl in _CONTRACTIONS:
        text = re.sub(pattern, repl, text)
    return text


# a comma before a subject pronoun and its verb ends a sentence (a comma splice: "a grey chair
# facing the desk, it is the one furthest from the bed"), so the next clause is not a landmark's words
SPLICE_SUBJECTS = frozenset({"it", "this", "they"})
# ("it's the chair" is tokenized "it the chair": an article after the pronoun is its verb dropped)
SPLICE_VERBS = frozenset({"is", "s", "was", "are", "were", "has", "sits", "stands", "should", "might", "may", "will"})
SPLICE_VERBS |= {"the", "a", "an"}


def split_sentences(tokens: list[str]) -> list[list[str]]:
    """Token lists between sentence marks (the tokenizer turns . ? ! ; into "."), and at a comma
    splice (``SPLICE_SUBJECTS``)."""
    out: list[list[str]] = [[]]
    for k, t in enumerate(tokens):
        splice = t == "," and tokens[k + 1 : k + 2] and tokens[k + 1] in SPLICE_SUBJECTS
        if splice and tokens[k + 2 : k + 3] and tokens[k + 2] in SPLICE_VERBS:
            t = "."
        if t == ".":
            if out[-1]:
                out.append([])
        else:
            out[-1].append(t)
    return [s for s in out if s]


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
    verb (``QUESTION_TAILS``), when "where" is among the first four words."""
    if "where" not in tok[:4]:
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
            return tok[k + 1 :], tok[:k]
    return tok, []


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


def viewpoint(tok: list[str]) -> tuple[list[str], list[str]]:
    """ "facing the bed, the nightstand on the left" -> (the rest, the viewpoint clause): an
    opening clause that says where the speaker stands (Nr3D's "facing ..."), up to its comma, or a
    later one a conjunction and a person open ("... when you sit at the desk", ``STANCE_*``), up to
    a comma or the end. Finder reads left and right in the viewer's frame of the recording, not
    from that stance."""
    for words in VIEWPOINT_OPENERS:
        if tuple(tok[: len(words)]) == words and "," in tok[len(words) : len(words) + 8]:
            comma = tok.index(",", len(words))
            if comma + 1 < len(tok):
                return tok[comma + 1 :], tok[:comma]
    for i in range(2, len(tok) - 2):
        trail = tok[i - 1] == "," and tok[i] in STANCE_PARTICIPLES  # "..., looking at the bed from the foot"
        if trail or (tok[i] in STANCE_CONJUNCTIONS and tok[i + 1] in STANCE_SUBJECTS):
            end = tok.index(",", i) if "," in tok[i:] else len(tok)
            return tok[:i] + tok[end + 1 :], tok[i:end]
    return tok, []


# which way an object faces: axis boxes carry no front, so these are cut and noted, never read as
# a relation ("facing away from the tv" is no "away from": the sofa may stand right by it)
FACING_AWAY: tuple[tuple[str, ...], ...] = (
    ("facing", "away", "from"),
    ("turned", "away", "from"),
    ("pointing", "away", "from"),
    ("with", "its", "back", "to"),
    ("with", "their", "backs", "to"),
    ("its", "back", "to"),
)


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
        if loc[-1] in ("top", "inside") and (k == len(tok) or tok[k] not in ("of", "the", "a")):
            return k, list(rel)  # "with three clocks on top", "with two cups inside"
        return None
    if tok[j] == "nearby":
        return j + 1, ["near"]
    return None


def possession(tok: list[str], boundary: set[str]) -> list[str]:
    """ "the counter with two cups on it" -> "the counter holding two cups"; "the table that has
    two chairs next to it" -> "the table next to two chairs"; "which shelf has three books" ->
    "which shelf with three books" (see ``HAVING``). A participle before the locative ("sitting",
    "stacked", "placed") goes with it; a relative pronoun before the verb is dropped."""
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
    if j < len(tok) and tok[j] in _DETS | {"it"}:  # post-nominal: "the chair nearest (to) the door"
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


def _adjective_ranking(tok: list[str], dets: set[str], boundary: set[str]) -> tuple[list[str], RankMatch] | None:
    """ "the lone stool", "the middle chair (of the row)", "the middle of the three chairs"."""
    for i, t in enumerate(tok):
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


# every word the grammar's rules read (the query reader's pre-pass never "corrects" them)
GRAMMAR_WORDS: frozenset[str] = frozenset(
    w
    for phrase in [
        *SUPERLATIVES,
        *COMPARATIVES,
        *SIDE_WORDS,
        *ORDINALS,
        *NUMBERS,
        *SIDES,
        *DISTANCE_PREPS,
        *COMMAND_VERBS,
        *HAVING,
        *_PARTICIPLES,
        *(" ".join(k) for k in TWO_WORD),
        *(" ".join(k) for k in INTRODUCERS),
        *(" ".join(k) for k in VIEWPOINT_OPENERS),
        *(" ".join(k) for k in QUESTION_TAILS),
        *COUNTING_VERBS,
        # the group words that open a reading (not the nouns and phrases after them: "rank", "lot"
        # would become words a typo is corrected to, "rak" -> "rank" instead of "rack")
        *GROUP_ADJECTIVES,
        *(" ".join(k) for k in MEMBER_LEADS),
        *PAIR_WORDS,
        *ONLY_WORDS,
    ]
    for w in phrase.split()
)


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


MATERIAL_WORDS = frozenset({"glass", "wood", "wooden", "metal", "plastic", "paper", "leather", "stone", "marble"})


def keyword_places(tok: list[str]) -> list[str]:
    """ "mug desk blue", "remote sofa": two category words side by side with no article before
    them, that are no name together (no category, no WordNet compound), a smaller thing then large
    furniture or a fixture (the vocabulary's size class), are a terse query's object and where it
    is: "mug by desk blue"."""
    wn = get_wordnet()
    for i in range(len(tok) - 1):
        a, b = V.canonical(tok[i]), V.canonical(tok[i + 1])
        if a is None or b is None or V.canonical(f"{tok[i]} {tok[i + 1]}") is not None:
            continue
        if (i and tok[i - 1] in _DETS | {"my", "your", "our"}) or tok[i] in MATERIAL_WORDS:
            continue  # "the lamp table", "glass table": a noun phrase, its last noun the head
        if wn is not None and wn.is_noun(f"{tok[i]} {tok[i + 1]}"):
            continue
        if V.CATEGORIES[b].size == "large" != V.CATEGORIES[a].size and not V.room_type(tok[i]):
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
        if (
            tok[i] != "to"
            or verb in NOT_GOALS
            or tok[i + 1] not in _DETS | {"my", "your", "our", "his", "her", "their"}
        ):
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
        j = i + 1 + (out[i + 1] in _DETS | {"my", "your", "our", "his", "her", "their"})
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
