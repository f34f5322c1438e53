"""Scene-independent parsing of a referring expression into target, landmarks, relations,
ranking, attributes, rooms and floors (the grammar is documented in ``finder.plan.grammar``).

"the blue mug on the desk next to the laptop in the office" becomes::

    primary  mug (color blue)
    supports desk (on), laptop (next_to)
    hard rooms ["office"]

and "This is a white cabinet. It is under the window, not next to the sink." a white cabinet
under the window and NOT next_to the sink. Per sentence: wrapper words are dropped, room and
floor mentions cut out (so "on the second floor" and "in the kitchen" are not object
relations; each is kept as a ``ScopeMention`` with its "or" alternatives and its negation, "not
in the bathroom", for the planner to intersect and to refuse a conflict), the ranking phrase ("the tallest", "closest to the door", "second from the left")
cut out, and the rest cut at relation phrases (longest first); the first piece is the subject
noun phrase, every later piece a landmark noun phrase (split at "and"/"or"/","), and every
relation attaches to the target. A "not" right before a relation negates it ("that isn't next
to"); "far from", "away from" and "without" are negated proximity; a number in a landmark
phrase is a count ("with two chairs"). Sentences are merged as the grammar describes. An
unknown head noun is read as a known category through ``lexicon.resolve_noun`` (WordNet).
The target always names an object (``plan.objecthood``, ``_choose_target``): a subject that is a
room ("check the cellar for a bucket"), a verb phrase or a filler ("take a look for my candle")
gives way to the phrase that names one, the words not read listed in the notes; with none, the
sentence has no target. A "with" / "has" landmark that is a part of the target ("with drawers")
is a detail of the target (``_parts_as_details``), not an object beside it.
The rule planner turns the result into a SearchPlan against a concrete scene.
"""

from __future__ import annotations

import re
from contextvars import ContextVar
from dataclasses import dataclass, field, replace
from typing import Literal

from finder.language import chat as C
from finder.language import floors as F
from finder.language import lexicon as L
from finder.language import relations as R
from finder.language import spelling as S
from finder.language import vocab as V
from finder.language.kinds import kind_of
from finder.language.normalize import normalize
from finder.language.purpose import find_purpose, named_categories, read_purpose
from finder.language.wordnet import get_wordnet
from finder.plan import grammar as G
from finder.plan import objecthood as O
from finder.plan import room_places
from finder.plan.rooms import room_kind
from finder.state import RankForm, RankQuantity, RelationSpec, RelationType, TargetAttributes

DETERMINERS = L.DETERMINERS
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
    "still",  # adverbs of time and focus: "do we still have the vase", "is the laptop still on the desk"
    "always",
    "ever",
    "often",
    "already",
    "really",
    "normally",
    "now",
    "again",
    "also",
    "too",
    "back",
    "pushed",
    "leaning",
    "tucked",
    "sat",
    "does",
    "do",
    "did",
    "lie",
    "lay",
    "stand",
    "hang",
    "rest",
    "belong",
    "belongs",
    "should",  # "It should be in the cabinet."
    "must",
    "might",
    "may",
    "probably",
    "maybe",
    "pulled",  # "the chair pulled out from the table"
    "out",
    "up",  # "up against the wall"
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
CLAUSE_SUBJECTS = L.SUBJECT_PRONOUNS  # one after a noun starts a relative clause without "that"
DEMONSTRATIVES = frozenset({"that", "this", "these", "those"})
LIGHT_NOUNS = O.LIGHT_NOUNS  # nouns that name no kind of object
SAME = {"same"}
OTHER = {"another", "other", "different", "second"}
QUANTITY = {"pair", "set", "stack", "pile", "bunch", "couple", "piece"}
ROOM_PREPS = {"in", "inside", "within", "of", "from", "at", "into"}

LEAD |= {"did", "put", "leave", "place", "placed", "kept", "keep", "wonder", "know", "kindly", "try", "trying", "able"}
LEAD |= {"misplaced", "lost", "seen", "has", "have", "anyone", "someone", "somebody", "m", "d", "describe", "this"}
LEAD |= {"check", "whether", "if", "verify"}  # "can you check whether my keys are on the table"
LEAD |= {"choose", "select"}  # "there are two doors. choose the one next to the fridge"
NEGATORS = {"not", "never", "no"}
_AUXILIARIES = frozenset({"is", "are", "was", "were", "s", "do", "does", "did", "has", "have", "had"})
NOUN_TERMINATORS = {"for", "to", "because", "since", "so", "if", "when", "while", "than", "as", "but", "though"}
PART_NOUNS = {"end", "side", "edge", "middle", "center", "centre", "foot", "head", "part", "top", "bottom", "front"}
NUMBER_WORDS = {k: v for k, v in G.NUMBERS.items() if k not in {"both", "pair"}}

_REL_KEYS = sorted(((tuple(k.split()), v) for k, v in L.RELATIONS.items()), key=lambda kv: -len(kv[0]))
_REL_FIRST = {k[0] for k, _ in _REL_KEYS}
BOUNDARY = _REL_FIRST | {"and", "or", ",", "that", "which", "where", "upstairs", "downstairs", "please", "who", "but"}
BOUNDARY |= {"not", "is", "are", "was", "while", "whereas"}


@dataclass
class ParsedTarget:
    """One noun phrase: its head category (or head words when unknown) and modifiers.

    ``relation``/``negated``/``count`` are set on landmark phrases: how the target relates to it,
    whether that relation must not hold, and how many instances are meant ("two chairs").
    ``resolution`` says how an unknown head noun was read as a known category (WordNet).
    """

    name: str  # canonical category, or the head words when the lexicon does not know it
    known: bool
    attributes: TargetAttributes = field(default_factory=TargetAttributes)
    relation: RelationType | None = None
    rooms: list[str] = field(default_factory=list)  # room words used as modifiers ("kitchen counter")
    same: bool = False  # "the same mug"
    other: bool = False  # "another mug", "the other mug"
    text: str = ""
    negated: bool = False
    count: int | None = None
    resolution: L.Resolution | None = None
    clause: str = ""  # a landmark's words as the query says them ("under the table", "not near the sofa")
    of: str | None = None  # the landmark a relative clause on it relates this one to (RelationSpec.of)
    unmarked: bool = False  # ``of`` from a phrase right after the landmark, no relative pronoun
    either: str | None = None  # the landmark this one is said as an alternative to (RelationSpec.either)


@dataclass
class ScopeMention:
    """One room or floor mention of a query, with its alternatives: "in the bathroom or the
    kitchen" (values ["bathroom", "kitchen"]), "on the first or second floor" ([0, 1]).
    Mentions are conjoined: a target is in every positive mention (one of its values each) and
    in none of the values of a ``negated`` one ("not in the bathroom", "outside the kitchen").
    ``text`` is the mention's words, for the notes and for naming conflicting clauses."""

    kind: Literal["room", "floor"]
    values: list  # room words (str), or storeys (int, or "upper" / "top")
    text: str
    negated: bool = False


@dataclass
class ParsedRanking:
    """A ranking over the target's candidates (fields as ``finder.state.RankingSpec``);
    ``reference`` is the landmark's parsed noun phrase for a distance ranking."""

    form: RankForm
    quantity: RankQuantity
    order: str
    word: str
    index: int = 1
    group: int | None = None
    reference: ParsedTarget | None = None


@dataclass
class ParsedQuery:
    primary: ParsedTarget | None
    supports: list[ParsedTarget] = field(default_factory=list)
    hard_rooms: list[str] = field(default_factory=list)  # room mentions after "in/inside/of ..."
    floors: list[int | str] = field(default_factory=list)  # 0-based storeys, or "upper"/"top"
    primary_relation: RelationSpec | None = None  # against_wall / in_corner, possibly negated
    primary_clause: str = ""  # the words of primary_relation ("not against the wall")
    structure_notes: list[str] = field(default_factory=list)  # "on floor", "under ceiling"
    ranking: ParsedRanking | None = None
    group: G.GroupMatch | None = None  # group words: "one of the twin lamps", "the lone stool" (``G.cut_group``)
    notes: list[str] = field(default_factory=list)  # sentences skipped, resolutions, ...
    pronoun_relations: list[tuple[RelationType, bool]] = field(default_factory=list)  # "... is on it"
    mentions: list[ScopeMention] = field(default_factory=list)  # every room / floor mention, as said
    conflicts: list[tuple[str, str]] = field(default_factory=list)  # clauses that cannot both hold
    strays: list[list[str]] = field(default_factory=list)  # after a clause word: "(check the cellar) for a bucket"
    lead: str = ""  # the last wrapper word before the sentence's words ("find the mug": "the")
    light_subject: bool = False  # the subject is a light noun alone ("the thing on the left of the tv")
    corrections: list[tuple[str, str]] = field(default_factory=list)  # the reader's rewrites: ("lapm", "lamp")
    dropped: list[str] = field(default_factory=list)  # openers, hesitations, sign-offs (``language.normalize``)
    # the landmark read as the target when the subject named none ("what's on top of the fridge?"),
    # with its relation: a later sentence naming the object ("the bowl") makes it a landmark again
    promoted: ParsedTarget | None = None

    # other objects offered as the answer beside the target: "which is closer to the sofa, the lamp
    # or the chair?" (target lamp, choices [chair]); each a category other than the target's
    choices: list[ParsedTarget] = field(default_factory=list)

    def add_scope(self, mention: ScopeMention) -> None:
        """Record a room or floor mention (``hard_rooms`` / ``floors`` list the positive values)."""
        self.mentions.append(mention)
        if mention.negated:
            return
        flat: list = self.hard_rooms if mention.kind == "room" else self.floors
        flat += [v for v in mention.values if v not in flat]

    @property
    def against_wall(self) -> bool:
        return self.primary_relation is not None and self.primary_relation.type == "against_wall"

    @property
    def in_corner(self) -> bool:
        return self.primary_relation is not None and self.primary_relation.type == "in_corner"

    @property
    def resolutions(self) -> list[L.Resolution]:
        """How unknown head nouns were read (target, landmarks, ranking reference)."""
        nps = [self.primary, *self.supports, self.ranking.reference if self.ranking else None]
        return [n.resolution for n in nps if n is not None and n.resolution is not None]


def tokenize(text: str) -> list[str]:
    """Lower-case word tokens; "," kept, and . ? ! ; as "." (a sentence mark); a slash between
    words is "or" ("the mug/cup", "and/or")."""
    text = G.expand_contractions(text)
    text = re.sub(r"\bw/o\b", " without ", text)  # text-speak: "w/o", "w/"
    text = re.sub(r"\bw/(?=[\s,.]|$)", " with ", text)
    text = re.sub(r"\band\s*/\s*or\b", "or", text)
    text = re.sub(r"(?<=[a-z])\s*/\s*(?=[a-z])", " or ", text)
    text = re.sub(r"[_\-/]+", " ", text)
    text = re.sub(r"(?<!\d)\.|\.(?!\d)|[?!;:]", " . ", text)
    return re.findall(r"[a-z0-9]+(?:\.[0-9]+)?|,|\.", text)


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


Segment = tuple[RelationType | None, tuple[str, ...], list[str], bool]  # relation, phrase, tokens, negated


def _negation_before(tokens: list[str]) -> bool:
    """Remove a "not" that ends ``tokens`` (fillers after it allowed: "not sitting"; "neither ...
    nor" denies both relations) and say so."""
    k = len(tokens)
    while k and tokens[k - 1] in FILLERS | DETERMINERS | PRONOUNS - {"it"}:
        k -= 1
    if k and tokens[k - 1] in {"not", "never", "neither", "nor"}:
        del tokens[k - 1 :]
        return True
    return False


def _segments(tok: list[str]) -> list[Segment]:
    """Cut tokens at relation phrases: [(None, (), subject tokens, False), (relation, phrase, tokens,
    negated), ...]. The longest relation phrase wins at each position, so "on the left of" beats
    "on"; the "and" of "between X and Y" stays inside its segment and splits it into two supports.
    A "not" before a relation phrase, or a negative phrase ("far from", "without"), negates it."""
    segs: list[Segment] = [(None, (), [], False)]
    i = 0
    while i < len(tok):
        hit = None
        if tok[i] in _REL_FIRST and not _particle(tok, i):
            hit = next(((k, r) for k, r in _REL_KEYS if tuple(tok[i : i + len(k)]) == k), None)
        if hit:
            key, rel = hit
            negated = _negation_before(segs[-1][2]) != (" ".join(key) in L.NEGATIVE_RELATIONS)
            segs.append((rel, key, [], negated))
            i += len(key)
            continue
        segs[-1][2].append(tok[i])
        i += 1
    return segs


def _particle(tok: list[str], i: int) -> bool:
    """Whether ``tok[i]`` is no relation word here: "made from oak", "made out of metal" (a material), "switched off"
    ("off" after a word WordNet knows only as a verb: a state, not a place), "off-white" (a shade)."""
    if tok[i] == "off" and tok[i + 1 : i + 2] and tok[i + 1] in L.COLORS:  # "the off-white vase": a shade
        return True
    if not i:
        return False
    if tok[i] in ("from", "out"):  # "made out of metal"
        return tok[i - 1] == "made"
    if tok[i] == "off":
        wn = get_wordnet()
        return wn is not None and not wn.is_noun(tok[i - 1]) and bool(wn.verb_bases(tok[i - 1]))
    return False


def _split_np(tokens: list[str]) -> list[list[str]]:
    parts: list[list[str]] = []
    cur: list[str] = []
    for t in tokens:
        if t in {"and", "or", ",", "but", "nor"}:
            if cur:
                parts.append(cur)
            cur = []
        else:
            cur.append(t)
    if cur:
        parts.append(cur)
    return parts


_ATTRIBUTE_WORDS = set(L.COLORS) | set(L.SIZES) | set(L.MATERIALS)
_DEGREE = frozenset({"very", "quite", "really", "fairly", "pretty", "rather", "too", "so"})  # "that is very big"
_MODIFIERS = set(L.COLORS) | set(L.SIZES) | set(L.MATERIALS) | PRONOUNS | L.STATES | NEGATORS


def _split_of(tok: list[str]) -> tuple[list[str], list[str]]:
    """ "cup of coffee" -> head side ["cup"], rest ["of coffee"]; "pair of shoes" -> ["shoes"];
    "end of the table" -> ["table"] (a part noun names where, not what); "box of tissues" ->
    ["tissue", "box"] where that compound is a category; "bar of soap" -> ["soap"] where the
    first noun is no known object and the second is (a measure word before a known object).

    An alias that contains "of" ("chest of drawers") stays whole.
    """
    if "of" not in tok:
        return tok, []
    k = tok.index("of")
    if 0 < k < len(tok) - 1 and V.canonical(" ".join(tok[k - 1 : k + 2])):
        return tok, []
    left, right = tok[:k], tok[k + 1 :]
    if not left or all(t in QUANTITY | PART_NOUNS | PRONOUNS for t in left):
        return right, []
    if right:
        compound = f"{V.singular_phrase(' '.join(right))} {left[-1]}"
        if V.canonical(compound):  # "a box of tissues" is a tissue box
            return [*left[:-1], *compound.split()], []
        if V.canonical(left[-1]) is None and V.canonical(" ".join(right)):
            return [*left[:-1], *right], []  # "a bar of soap": an unknown measure word, a known object
    return left, (["of " + " ".join(right)] if right else [])


def _made_of(tok: list[str], attrs: TargetAttributes) -> list[str]:
    """Read "made of wood" / "made out of metal" / "made from glass" as the material ("made of oak", no material
    the lexicon knows, as a detail); return the other tokens."""
    for k in range(len(tok) - 1):
        if tok[k] in ("of", "from") and k and tok[k - 1] in {"made", "out"}:
            start = k - 1 - (k >= 2 and tok[k - 1] == "out" and tok[k - 2] == "made")
            if tok[k + 1] in L.MATERIALS:
                attrs.material = L.MATERIALS[tok[k + 1]]
            else:  # "made of oak": a detail no stage checks (noted as unverifiable)
                attrs.other.append(f"made of {tok[k + 1]}")
            return tok[:start] + tok[k + 2 :]
    return tok


def _until_terminator(tokens: list[str]) -> list[str]:
    """The noun phrase ends at a word that opens a clause of another kind ("the cup for me")."""
    for k, t in enumerate(tokens):
        if t in NOUN_TERMINATORS and k:
            return tokens[:k]
    return tokens


def _head_span(tok: list[str]) -> tuple[int, int, str] | None:
    """(start, length, category) of the category span ending last (English noun phrases are
    head-final), longest on ties."""
    best = None
    for i in range(len(tok)):
        for n in range(min(L.MAX_ALIAS_WORDS, len(tok) - i), 0, -1):
            c = V.canonical(" ".join(tok[i : i + n]))
            if c and (best is None or (i + n, n) > (best[0] + best[1], best[1])):
                best = (i, n, c)
    while best and best[1] > 1 and tok[best[0]] in _ATTRIBUTE_WORDS:  # "wooden chair": wood + chair
        start, n, c = best
        if V.canonical(" ".join(tok[start + 1 : start + n])) != c:
            break
        best = (start + 1, n - 1, c)
    return best


def _is_head_noun(word: str) -> bool:
    """Whether an unknown word after a category can be the phrase's head ("towel rack"):
    not a modifier, and a noun where WordNet can tell."""
    if word in _MODIFIERS or word in G.SUPERLATIVES or word in G.COMPARATIVES:
        return False
    wn = get_wordnet()
    return wn is None or wn.is_noun(word)


def _compound_lemma(words: list[str]) -> bool:
    """Whether WordNet knows ``words`` as one noun ("toilet paper", "tissue paper")."""
    wn = get_wordnet()
    return wn is not None and len(words) > 1 and wn.is_noun(" ".join(words))


def _object_compound(words: list[str]) -> bool:
    """Whether ``words`` are a compound WordNet knows as one noun that reads as a category, not
    tentatively ("wax light": candle, "back pack": backpack), so its words are no modifiers or fillers."""
    if not _compound_lemma(words):
        return False
    res = L.resolve_noun(" ".join(words))
    return res is not None and not res.tentative and not res.head


def _compound_fillers(tokens: list[str]) -> set[int]:
    """Indices of filler words that open such a compound with the next word ("two back packs")."""
    return {
        k
        for k in range(len(tokens) - 1)
        if tokens[k] in FILLERS and tokens[k + 1] not in FILLERS and _object_compound(tokens[k : k + 2])
    }


def _read_attributes(tok: list[str], used: list[bool], attrs: TargetAttributes) -> list[int]:
    """Fill colour, size, material and state from unused tokens; return the indices left over.
    A negator before a colour makes it the colour the target is not ("not white", "non-white":
    ``not_color``); before a size or a material, a detail ("not big")."""
    rest: list[int] = []
    for k, t in enumerate(tok):
        if used[k]:
            continue
        nxt = tok[k + 1] if k + 1 < len(tok) else ""
        prev = tok[k - 1] if k else ""
        if prev in NEGATORS | {"non"} and t in _ATTRIBUTE_WORDS:  # "the mug that is not white"
            if t in L.COLORS and not attrs.not_color:
                attrs.not_color = "gray" if t == "grey" else t
            else:
                attrs.other.append(f"not {t}")
        elif t in L.COLOR_MODIFIERS and nxt in L.COLORS and not used[k + 1]:
            attrs.color = f"{t} {nxt}"
            used[k + 1] = True
        elif t in L.COLORS and k + 2 == len(tok) and not used[k + 1] and O.colour_compound(t, nxt):
            rest.append(k)  # "light switch", "white board": a name WordNet knows, no colour
        elif t in L.COLORS and not attrs.color:
            attrs.color = "gray" if t == "grey" else t
        elif t in L.SIZES and not attrs.size:
            attrs.size = t
        elif t in L.MATERIALS and not attrs.material:
            attrs.material = L.MATERIALS[t]
        elif t in L.STATES:
            attrs.other.append(t)
        elif t not in PRONOUNS | NEGATORS and not (t == "non" and nxt in _ATTRIBUTE_WORDS):
            rest.append(k)
        used[k] = True
    return rest


# words that open a reduced relative clause right after a noun ("the towel my mum hung", "the
# pillow the cat sleeps on", "the bottle someone left", "the mug I use")
RELATIVES = frozenset({"that", "which", "who", "whom", "whose"})
CLAUSE_OPENERS = CLAUSE_SUBJECTS | {"the", "a", "an", "my", "your", "his", "her", "our", "their"}
CLAUSE_OPENERS |= {"someone", "somebody", "everyone", "everybody", "nobody", "anyone", "anybody"}


def _relative_clause(tokens: list[str]) -> int | None:
    """Where a reduced relative clause opens: a word of ``CLAUSE_OPENERS`` or a bare person noun
    (``_person``) right after a category
    (not after a comma: "the mug, the blue one" is an apposition), with a word WordNet knows as a
    verb among the next three that is no category and no attribute ("hung", "sleeps", "left");
    None when there is none. The clause describes the object; it never names its head."""
    wn = get_wordnet()
    if wn is None:
        return None
    for i in range(1, len(tokens) - 1):
        opener = tokens[i] in CLAUSE_OPENERS or _person(wn, tokens[i])  # "the mug mum hung"
        if not opener or tokens[i - 1] == ",":
            continue
        if not _after_category(tokens, i) and not (tokens[i] in CLAUSE_SUBJECTS and _a_thing(tokens[i - 1])):
            continue  # "the keys I left behind": a thing WordNet knows, then a subject pronoun
        if any(t not in _MODIFIERS and not V.canonical(t) and wn.verb_bases(t) for t in tokens[i + 1 : i + 4]):
            return i
    return None


def _person(wn, word: str) -> bool:
    """A bare noun naming a person or an animal first ("mum", "dad", "cat"), no category: the
    subject of a reduced relative clause ("the picture dad painted")."""
    if V.canonical(word) or not word.isalpha():
        return False
    files = O.lexfiles(wn, word)
    # "mum": a flower first, a person second; "computer": a machine first, never a subject here
    return bool(files) and files[0] != 6 and (O.PERSON in files[:2] or files[0] == 5)


def _a_thing(word: str) -> bool:
    """A noun WordNet reads as a concrete thing ("keys", "charger"), no closed-class word."""
    return word.isalpha() and word not in C.FUNCTION_WORDS and bool(O.concrete(V.singular_phrase(word)))


def _after_category(tokens: list[str], i: int) -> bool:
    """Whether the words right before ``tokens[i]`` end with a category's name."""
    return any(V.canonical(" ".join(tokens[j:i])) for j in range(max(0, i - L.MAX_ALIAS_WORDS), i))


def _cut_relative_clause(tokens: list[str]) -> tuple[list[str], list[str]]:
    """(the noun phrase without its reduced relative clause, [the clause's words] or []); a
    clause a relative pronoun opens after a category is cut too ("the book that fell": "fell" is
    no head, WordNet's animal skin aside), its words kept but for auxiliaries, fillers and other
    closed-class words ("the mug that is", "... that is the highest of them all": nothing to note)."""
    at = _relative_clause(tokens)
    if at is not None:
        return tokens[:at], [" ".join(tokens[at:])]
    for i in range(1, len(tokens)):
        if tokens[i] in RELATIVES and _after_category(tokens, i):
            clause = [t for t in tokens[i + 1 :] if t not in _AUXILIARIES | FILLERS | _DEGREE]
            if clause and set(clause) <= _ATTRIBUTE_WORDS | NEGATORS and set(clause) & _ATTRIBUTE_WORDS:
                return tokens[:i] + clause, []  # "the mug that is (not) white": the target's colour
            said = [t for t in tokens[i + 1 :] if t not in _AUXILIARIES | FILLERS | RELATIVES | DETERMINERS]
            said = [t for t in said if t != "," and t not in PRONOUNS and t not in C.FUNCTION_WORDS]
            return tokens[:i], [" ".join(said)] if said else []
    return tokens, []


def parse_np(tokens: list[str]) -> ParsedTarget | None:
    """Head category, attributes, count and modifier rooms of one noun phrase; None for a bare pronoun."""
    same, other = any(t in SAME for t in tokens), any(t in OTHER for t in tokens)
    tokens = _until_terminator(tokens)
    tokens, detail = _cut_relative_clause(tokens)  # "my mum hung": noted, not searched
    at = next((k for k, t in enumerate(tokens) if _count(tokens, k) is not None), None)
    count = _count(tokens, at) if at is not None else None
    negated = "no" in tokens or count == 0  # "with 0 books" is "with no books"
    count = count or None
    attrs = TargetAttributes()
    keep = {_noun_filler(tokens), *_compound_fillers(tokens)}
    tok = [
        t
        for k, t in enumerate(tokens)
        if k in keep or (t not in DETERMINERS | FILLERS | SAME | OTHER and t != "," and k != at)
    ]
    tok, of_rest = _split_of(_made_of(tok, attrs))
    if not tok or all(t in PRONOUNS | NEGATORS for t in tok):
        has_any = same or other or tok or attrs.material
        return ParsedTarget(name="", known=False, attributes=attrs, same=same, other=other) if has_any else None
    used = [False] * len(tok)
    best = _head_span(tok)
    rooms = _modifier_rooms(tok, best, used)
    after = [t for k, t in enumerate(tok) if k >= best[0] + best[1] and not used[k]] if best else []
    # a personal pronoun opens a reduced relative clause ("the chair I sat on", "the mug you gave me"):
    # nothing from it on is part of the noun phrase's head
    after = after[: next((i for i, t in enumerate(after) if t in CLAUSE_SUBJECTS), len(after))]
    if any(_is_head_noun(t) and O.concrete(t) and not O.abstract(t) for t in after):  # not "kettle real quick"
        best = None  # "towel rack": a noun of a thing follows the category, so it is the head
    best, lemma = _lemma_span(tok, best, used)
    if best:
        used[best[0] : best[0] + best[1]] = [True] * best[1]
    rest = _read_attributes(tok, used, attrs)
    resolution = None
    if best:
        name, known = best[2], True
        compound = _known_head_compound(tok, best, rest)
        if compound is not None:  # "wing chair": an armchair; "night table": a nightstand
            name, resolution = compound.category, compound
            if not compound.head:  # the compound is one name: its modifier is no attribute
                rest = [k for k in rest if k != best[0] - 1]
        said = [tok[k] for k in rest if tok[k] not in QUANTITY and not _same_name(tok[k], name)]
        attrs.other = attrs.other + said + of_rest + detail
    else:
        words = [tok[k] for k in rest] + lemma
        # "a red thing", "the small item": the light noun names nothing, "red" or "small" neither
        pronoun = any(t in PRONOUNS | LIGHT_NOUNS for t in tokens)
        if not words and not pronoun:  # "the light": the only noun was read as a modifier
            words = [tok[-1]]
            for f in ("color", "size", "material"):
                if getattr(attrs, f) in (tok[-1], L.MATERIALS.get(tok[-1])):
                    setattr(attrs, f, None)
            attrs.other = [o for o in attrs.other if o != tok[-1]]
        if not words:  # a pronoun or a light noun with its description ("the red one", "a small item")
            text = " ".join(tokens)
            return ParsedTarget(name="", known=False, attributes=attrs, same=same, other=other, rooms=rooms, text=text)
        words = _head_words(words, attrs)
        while len(words) > 1 and O.verb_only(words[-1]) and O.concrete(V.singular_phrase(words[-2])):
            detail = [words.pop(), *detail]  # "the guitar propped against the wall": a participle
        name, known, resolution = _unknown_head(words[-2:])
        # words before the head stay attributes ("cooking" range), unless the compound is one name
        kept = words[:-1] if resolution is not None and resolution.head else words[:-2]
        if resolution is not None and resolution.word == words[-1]:  # only the last word was read
            kept = words[:-1]
        kept = [w for w in kept if w not in QUANTITY and not _same_name(w, name)]  # "fridge-freezer"
        attrs.other = attrs.other + kept + of_rest + detail
    return ParsedTarget(
        name=name,
        known=known,
        attributes=attrs,
        rooms=rooms,
        same=same,
        other=other,
        text=" ".join(tokens),
        negated=negated,
        count=count,
        resolution=resolution,
    )


def _lemma_span(
    tok: list[str], best: tuple[int, int, str] | None, used: list[bool]
) -> tuple[tuple[int, int, str] | None, list[str]]:
    """(the head span left, the compound said as one lemma): "toilet paper" (a material word ending
    a compound WordNet knows: no head category), "wax light" (a colour word ending a compound that
    names an object: a candle); its tokens are marked in ``used``."""
    if best and best[0] + best[1] == len(tok) - 1 and _compound_lemma(tok[best[0] :]):
        used[best[0] :] = [True] * (len(tok) - best[0])
        return None, tok[best[0] :]
    if not best and len(tok) > 1 and tok[-1] in _MODIFIERS and _object_compound(tok[-2:]):
        used[-2:] = [True, True]
        return best, tok[-2:]
    return best, []


def _modifier_rooms(tok: list[str], best: tuple[int, int, str] | None, used: list[bool]) -> list[str]:
    """Room words of ``tok`` read as modifiers ("the kitchen sink" names the kitchen), unless they
    are the head span ``best`` itself; marks their tokens in ``used``."""
    rooms: list[str] = []
    i = 0
    while i < len(tok):
        n = _match_room(tok, i)
        if n and not (best and best[0] <= i < best[0] + best[1]):
            rooms.append(" ".join(tok[i : i + n]))
            used[i : i + n] = [True] * n
            i += n
        else:
            i += 1
    return rooms


def _count(tokens: list[str], k: int) -> int | None:
    """The count ``tokens[k]`` says ("two", "3", "100000"; "zero" / "0" is 0), None for another
    word or for the number of a room ("bedroom 2"). Any number is read: a count no scene can
    hold is refused by the planner (``finder.limits.MAX_COUNT``), never dropped."""
    t = tokens[k]
    if t in NUMBER_WORDS:
        return NUMBER_WORDS[t]
    if t in {"zero", "0"} or (t.isdigit() and t != "1" and not (k and V.room_type(tokens[k - 1]))):
        return int(t)
    return None


# filler verbs that are also the head noun of a compound ("tv stand", "hat stand", "chess set")
NOUN_FILLERS = {"stand", "stands", "set", "sets", "rest", "rests"}


def _noun_filler(tokens: list[str]) -> int | None:
    """Index of a last word that reads as a filler verb but is the compound's head noun ("the tv
    stand", "the hat stand", "the bedside stand pushed": the compound names a category, and filler
    words may follow it), else None ("where does it stand")."""
    end = len(tokens)
    while end > 2 and tokens[end - 1] in FILLERS - NOUN_FILLERS:
        end -= 1
    tokens = tokens[:end]
    if len(tokens) < 2 or tokens[-1] not in NOUN_FILLERS:
        return None
    prev = tokens[-2]
    if prev in DETERMINERS | FILLERS | PRONOUNS | NEGATORS or prev in L.RELATIONS:
        return None
    compound = f"{prev} {tokens[-1]}"
    if V.canonical(compound):
        return len(tokens) - 1
    res, prev_cat = L.resolve_noun(compound), V.canonical(prev)
    if res is None or (prev_cat and prev_cat not in res.category):  # "where does the lamp stand"
        return None
    return len(tokens) - 1


def _known_head_compound(tok: list[str], best: tuple[int, int, str], rest: list[int]) -> L.Resolution | None:
    """The reading of a known category with the unknown noun right before it, where that
    compound names another category ("wing chair" -> armchair, "night table" -> nightstand,
    "swivel chair" -> office chair); None when it is just the head's category."""
    k = best[0] - 1
    if k < 0 or k not in rest or tok[k] in QUANTITY or not _is_head_noun(tok[k]):
        return None
    res = L.resolve_noun(" ".join(tok[k : best[0] + best[1]]))
    return res if res is not None and res.category != best[2] else None


def _head_words(words: list[str], attrs: TargetAttributes) -> list[str]:
    """The words an unknown head is read from: no quantity word first ("pair of slippers"), no
    adjective said after a known object (``_describes_after``: "the book (lying) flat" keeps
    "flat" as an attribute)."""
    if words[0] in QUANTITY and len(words) > 1:
        words = words[1:]
    if _describes_after(words):
        attrs.other.append(words[-1])
        words = words[:-1]
    return words


def _describes_after(words: list[str]) -> bool:
    """Whether the last of a noun phrase's words is an adjective said after a known object ("the
    book flat on the table", "the door ajar"), not the head of a compound: WordNet knows it as an
    adjective, it names no category itself, and neither the vocabulary nor WordNet knows the two
    words as one name ("tv remote", "book light" stay whole)."""
    if len(words) < 2 or not V.canonical(words[-2]) or V.canonical(words[-1]):
        return False
    wn, pair = get_wordnet(), " ".join(words[-2:])
    return wn is not None and wn.is_adjective(words[-1]) and not wn.is_noun(pair) and not V.canonical(pair)


def _unknown_head(words: list[str]) -> tuple[str, bool, L.Resolution | None]:
    """Name of a head the alias table does not know: a WordNet/similarity reading of the compound
    ("tea towel") or of its last word ("settee") unless the other words chose one of its senses
    (``lexicon.modifiers_choose_sense``), else the words themselves. A tentative reading (a
    coordinate term: "sideboard" may be a cabinet) keeps the words as the name."""
    phrase = V.singular_phrase(" ".join(words))
    if all(w in C.FUNCTION_WORDS for w in words):  # "to me" names nothing (WordNet's "tome" aside)
        return phrase, False, None
    if O.PERSONAL & set(words):  # "can you find the one": a clause's words, no noun to look up
        return phrase, False, None
    alone = [] if L.modifiers_choose_sense(words) else words[-1:]  # "display screen": not any screen
    wn = get_wordnet()
    if len(words) > 1 and wn is not None and wn.is_noun(" ".join(words)):
        alone = []  # "vacuum cleaner": a thing WordNet knows by the whole name, not any cleaner
    for cand in [" ".join(words), *alone] if len(words) > 1 else [words[0]]:
        res = L.resolve_noun(cand)
        if res is not None and res.tentative:  # the word first, the coordinate term in a later loop
            return V.singular_phrase(res.word), False, res
        if res is not None:
            return res.category, True, res
    if len(words) > 1 and wn is not None and wn.is_noun(" ".join(words)):
        return phrase, False, None  # "toilet roll": a thing WordNet knows by the whole name, no typo
    typo = _typo_reading(words[-1])
    if typo is not None and typo.tentative:  # "cpus": a thing, looked for as itself first
        return V.singular_phrase(words[-1]), False, typo
    if typo is not None:  # "bali", "boo": a word, but no object
        return typo.category, True, typo
    return phrase, False, None


# the words the query said as names (``normalize.Normalized.names``), while it is parsed
_NAMES: ContextVar[frozenset[str]] = ContextVar("finder_said_names", default=frozenset())


def _typo_reading(word: str) -> L.Resolution | None:
    """A head noun that names no object the reader can read, as the object words one edit away
    (``spelling.nearest_objects``: "bali" -> ball, "plat" -> plant or plate, most common first):
    a likely typo that is itself a word, or one the pre-pass could not choose for. Never the
    reader's own words (``spelling.vocabulary_words``: closed-class, colour, relation, room and
    category words), a place, or a word of fewer than ``spelling.MIN_TYPO_LETTERS`` letters. Where
    WordNet's first sense of the word is a thing ("cpus", "bow"), the reading is tentative: the
    word itself is looked for first (an object outside the vocabulary may be meant); so it is where
    any sense is a thing ("roll": a bread roll)."""
    if word in S.vocabulary_words() or word in READER_WORDS or word in L.GENERAL_WORDS or S.common_noun(word):
        return None  # the reader's own words, "stuff", and nouns people say as themselves ("time", "shirt")
    if word in _NAMES.get():  # "the Xbox", "my iPad": a name, looked for as said
        return None
    if O.place_word(word) or O.dwelling(word):
        return None
    near = S.nearest_objects(word)
    if not near:
        return None
    wn = get_wordnet()
    files = O.lexfiles(wn, word) if wn is not None else []
    thing = any(f in O.THINGS for f in files)  # "roll": a bread roll, a roll of paper too
    why = "a word, but no object" if S.is_known(word) else "no word the reader knows"
    cats = [c for _, c in near]
    return L.Resolution(word, cats[0], f"{L.TYPO_SOURCE}: {why}", others=tuple(cats[1:]), tentative=thing)


def strip_lead(tok: list[str]) -> list[str]:
    """Drop the polite or indirect wrapper ("could you find", "where did I leave", "this is")."""
    while tok and (tok[0] in LEAD or (tok[0] == "left" and len(tok) > 1 and tok[1] in DETERMINERS | {"it", "them"})):
        tok = tok[1:]
    return tok


def _attach(out: ParsedQuery, rel: RelationType, key: tuple[str, ...], part: list[str], negated: bool) -> None:
    """One landmark noun phrase of a relation segment: a support, a structure relation or a feature."""
    part, *strays = _clause_pieces(part)
    out.strays += strays  # "around the bedroom for my laptop": a phrase that may name the target
    if not part and strays:
        return
    if _denied(out, rel, key, part, negated):
        return
    np_ = parse_np(part)
    said_not = negated != (" ".join(key) in L.NEGATIVE_RELATIONS)  # "not near", not "far from"
    clause = " ".join([*(["not"] if said_not else []), *key, *part])
    room_head = np_ is not None and bool(np_.rooms) and not np_.known and room_kind(np_.name) is not None
    if np_ is None or not np_.name or room_head:  # a pronoun, or a room named as the landmark
        if np_ is not None and np_.rooms and rel == "inside":  # "in the bathroom with the blue tiles"
            out.add_scope(ScopeMention("room", list(np_.rooms), clause, negated))
        elif np_ is None or not np_.rooms:
            out.pronoun_relations.append((rel, negated))
        elif rel in R.PROXIMITY and not negated and out.primary is not None:
            out.primary.rooms += [r for r in np_.rooms if r not in out.primary.rooms]  # a likely room
            out.notes.append(f"{clause!r}: a room, read as a likely room (no relation to a room is measured)")
        else:  # "left of the kitchen": no relation to a room is measured, and a room is no object
            out.notes.append(f"{clause!r} not applied: a relation to a room is not measured")
        return
    head = np_.name.split()[-1]
    if head in L.STRUCTURES:
        _structure(out, rel, head, negated, clause)
        return
    said = [t for t in part if t not in DETERMINERS]
    if said and not V.canonical(said[-1]) and O.dwelling(said[-1]):  # "anywhere in the house": the whole recording
        out.notes.append(f"{clause!r}: the whole recording, no landmark")
        return
    weak = np_.resolution is not None and (np_.resolution.tentative or np_.resolution.source == "wordnet gloss")
    if key == ("with",) and (not np_.known or weak):  # "the mug with a red handle", "with the chip": a feature
        out.structure_notes.append("feature: " + " ".join(t for t in part if t not in DETERMINERS))
        return
    bare = not any(t in DETERMINERS for t in part)
    why = None if np_.known or np_.resolution is not None else O.no_landmark(np_.name, said[-1:], bare)
    if why is not None:  # "in this morning", "by any chance": a landmark names an object too
        out.notes.append(f"not read: {clause!r} ({why}: no landmark)")
        return
    np_.relation = "near" if rel == "in_middle" else rel  # "in the middle of the table": near it
    np_.negated = np_.negated or negated
    np_.clause = clause
    out.supports.append(np_)


def _denial_at(part: list[str]) -> int | None:
    """Where a "not" opens another object in a landmark's words ("the sink not the glass", and
    "not the glass" after a comma or an "and"), or None."""
    for k, t in enumerate(part[:-1]):
        if t == "not" and part[k + 1] in DETERMINERS:
            named = parse_np(part[k + 1 :])
            if named is not None and named.name:  # not "not the one on the counter": a denial of its own
                return k
    return None


def _set_against(target: ParsedTarget | None, other: ParsedTarget) -> bool:
    """Whether ``other`` is an object the target could be taken for (the same category, one the
    lexicon lists as confusable with it, or another small object): "the bottle on the table, not
    the glass" sets the glass against the bottle, where "near the sink, not the fridge" denies
    the relation to the fridge. Unknown categories count as set against (nothing is measured)."""
    have, said = V.canonical(target.name) if target else None, V.canonical(other.name)
    if have is None or said is None:
        return True
    a, b = V.CATEGORIES[have], V.CATEGORIES[said]
    return have == said or said in a.confusable or have in b.confusable or a.size == b.size == "small"


def _denied(out: ParsedQuery, rel: RelationType, key: tuple[str, ...], part: list[str], negated: bool) -> bool:
    """A landmark's words holding "not" and another object (``_denial_at``), read: the words
    before it are a landmark as said; the object after it, when it could be taken for the target
    (``_set_against``), is noted and not measured (a relation to it was never said, and denied it
    could rule out the meant object standing by it); else the relation is denied of it ("near the
    sink, not the fridge": not near the fridge). False when there is no such "not"."""
    k = _denial_at(part)
    if k is None:
        return False
    if any(t != "," for t in part[:k]):
        _attach(out, rel, key, [t for t in part[:k] if t != ","], negated)
    rest = part[k + 1 :]
    if _set_against(out.primary, parse_np(rest) or ParsedTarget(name="", known=False)):
        out.notes.append(f"not read: {'not ' + ' '.join(rest)!r} (an object set against the target: no landmark)")
    else:
        _attach(out, rel, key, rest, True)
    return True


def _structure(out: ParsedQuery, rel: RelationType, head: str, negated: bool, clause: str = "") -> None:
    """A relation to a wall or corner is a relation of the primary; others are notes. The same
    relation said and denied ("against the wall ... not against the wall") is a conflict."""
    kind = R.structure_relation(head) or (rel if R.family(rel) == "structural" else None)  # in_middle
    if kind is None:
        out.structure_notes.append(f"{'not ' if negated else ''}{rel} {head}")
        return
    spec = RelationSpec(type=kind, reference=head.rstrip("s"), negated=negated)
    _primary_relation(out, spec, clause or f"{'not ' if negated else ''}{kind.replace('_', ' ')}")


def _primary_relation(out: ParsedQuery, spec: RelationSpec, clause: str) -> None:
    """Set the target's relation to the room's structure, or add a second one as a goal note; a
    relation and its own negation are recorded in ``out.conflicts``."""
    first = out.primary_relation
    if first is None:
        out.primary_relation, out.primary_clause = spec, clause
    elif first.type == spec.type and first.negated != spec.negated:
        out.conflicts.append((out.primary_clause or first.type.replace("_", " "), clause))
    elif first.type != spec.type or first.negated != spec.negated:
        out.structure_notes.append(f"{'not ' if spec.negated else ''}{spec.type}")


def _ranking(match: G.RankMatch | None, out: ParsedQuery) -> ParsedRanking | None:
    if match is None:
        return None
    ref = parse_np(match.reference) if match.reference else None
    quantity, order = match.quantity, match.order
    if quantity == "distance" and (ref is None or not ref.name):
        if ref is None or not match.reference or match.reference[-1] not in {"me", "camera", "viewer"}:
            out.notes.append(f"'{match.word}': no landmark named; ranked by distance from the viewer")
        quantity, ref = "depth", None
    return ParsedRanking(match.form, quantity, order, match.word, match.index, match.group, ref)


def _read_segments(out: ParsedQuery, tok: list[str]) -> None:
    """The subject noun phrase (the segment without a relation) and every landmark of ``tok``."""
    host: ParsedTarget | None = None  # the landmark a relative clause describes ("the table that ...")
    bare: ParsedTarget | None = None  # a holder named last, with nothing after it ("on the table")
    segments = _segments(tok)
    if _object_relative(out, segments):
        return
    or_before = False  # the segment before ended with "or": "on the table or on the counter"
    for rel, key, seg, negated in segments:
        parts = _split_np(seg)
        if rel is not None and seg is segments[-1][2]:
            parts = _fronted_target(out, seg, parts)
        if rel is None:
            out.primary = _subject(out, parts[0]) if parts else None
            _choices(out, seg, [p for p in parts[1:] if not _appositive(out, p)])
            continue
        parts = [p for p in parts if not _appositive(out, p)]
        before = len(out.supports)
        for part in parts:
            _attach(out, rel, key, part, negated)
        added = out.supports[before:]
        _alternatives(out, added, seg, negated, out.supports[before - 1] if or_before and before else None)
        or_before = _ends_with_or(seg)
        unmarked = host is None and bare is not None and rel in R.PROXIMITY and not negated
        for np_ in added if host is not None or unmarked else []:
            np_.of, np_.unmarked = (host or bare).name, unmarked  # type: ignore[union-attr]
            out.notes.append(f"{np_.clause!r} may describe the {np_.of}: both readings are measured")
        host = added[-1] if added and parts and _opens_relative(parts[-1]) else None
        # "the book on the coffee table beside the pillow": a proximity phrase right after a
        # holder may describe the holder too (the prepositional phrase's attachment is open)
        alone = len(added) == 1 and len(parts) == 1 and not set(seg) & {"and", "or", ",", "but", "nor"}
        bare = added[-1] if alone and rel in HOLDERS and not negated else None


def _object_relative(out: ParsedQuery, segments: list[Segment]) -> bool:
    """ "the table the lamp is on", "the shelf the books are sitting on": a relative clause with no
    pronoun, a known object and a copula or a verb of position, its preposition stranded at the
    end, says where that object is, so the first one bears the inverse relation to it (the table
    holds the lamp; ``relations.inverse``). Sets ``out.primary`` and the landmark; False when the
    sentence is not of that shape ("the lamp the kids knocked over")."""
    if len(segments) != 2 or segments[1][2]:
        return False
    rel, subject = segments[1][0], segments[0][2]
    k = next((i for i in range(1, len(subject)) if subject[i] in DETERMINERS), None)
    inverse = R.inverse(rel) if rel is not None and not segments[1][3] else None
    if k is None or inverse is None:
        return False
    end = len(subject)
    while end > k + 1 and subject[end - 1] in FILLERS | _AUXILIARIES:  # "the books are (sitting) on"
        end -= 1
    first, second = parse_np(subject[:k]), parse_np(subject[k:end])
    if first is None or second is None or not first.name or not second.known or end == len(subject):
        return False  # "the lamp the kids knocked over": no known object, and a verb of its own
    if _not_an_object(first) is not None:
        return False
    second.relation, second.clause = inverse, " ".join([*subject[k:], *segments[1][1]])
    out.primary = first
    out.supports.append(second)
    out.notes.append(f"{second.clause!r} is said of the {second.name}: measured as the {first.name} '{inverse}' it")
    return True


_MAYBE = frozenset({"maybe", "perhaps", "possibly", "probably"})
_MIGHT = frozenset({"might", "may", "could"})


def _ends_with_or(seg: list[str]) -> bool:
    """Whether a segment's words end with "or" (a hedge after it allowed: "or maybe"), or with a
    "but" and a modal ("usually on the desk but might be on the shelf"): the next place is an
    alternative."""
    words = [t for t in seg if (t not in FILLERS or t in _MIGHT) and t not in _MAYBE and t not in PRONOUNS]
    return words[-1:] == ["or"] or (len(words) >= 2 and words[-2] == "but" and words[-1] in _MIGHT)


def _alternatives(
    out: ParsedQuery, added: list[ParsedTarget], seg: list[str], negated: bool, before: ParsedTarget | None
) -> None:
    """Landmarks said as alternatives, "or" between them ("on the desk or the nightstand", "on the
    table or on the counter"): each later one is ``either`` to the first (the target needs meet
    one). Not of denied ones ("not on the desk or the shelf" denies both), nor where "and" joins
    them too."""
    first = before or (added[0] if "or" in seg and "and" not in seg else None)
    if first is None or negated or first.negated or first.relation == "between":
        return
    later = [np_ for np_ in added if np_ is not first and not np_.negated and np_.relation != "between"]
    for np_ in later:
        np_.either = first.name
        out.notes.append(f"{first.clause!r} or {np_.clause!r}: either place answers")


RELATIVE_PRONOUNS = {"that", "which", "who", "whose"}
# the relations of a landmark that holds the target, after which a proximity phrase may describe
# the landmark instead of the target ("on the bed beside the rug")
HOLDERS: frozenset[str] = frozenset({"on", "inside"})


def _opens_relative(part: list[str]) -> bool:
    """Whether a landmark phrase ends by opening a relative clause on it ("the table that stands",
    "the shelf which is"): a relative pronoun after its first word, and nothing after it but
    fillers (the clause's relation phrase is the next segment)."""
    at = max((i for i, t in enumerate(part) if t in RELATIVE_PRONOUNS), default=0)
    return at > 0 and all(t in FILLERS or t in NEGATORS for t in part[at + 1 :])


CHOICE_WORDS = {"or", "either", "whether", "nor"}


def _fronted_target(out: ParsedQuery, seg: list[str], parts: list[list[str]]) -> list[list[str]]:
    """ "on the counter, the kettle", "in the kitchen, by the sink, the mug": places said first,
    then after a comma the object, ending the sentence. When the subject names nothing, that last
    noun phrase is the target (set in ``out.primary``); the parts left are the landmarks."""
    named = out.primary is not None and out.primary.name and out.primary.name not in O.INDEFINITES
    if named or "," not in seg or len(parts) < 2:  # "whatever is on the nightstand, the lamp": named
        return parts
    last = seg[len(seg) - 1 - seg[::-1].index(",") + 1 :]
    np_ = parse_np(last) if last == parts[-1] else None
    if np_ is None or not np_.name or _not_an_object(np_) is not None:
        return parts
    out.primary = np_
    out.notes.append(f"read {np_.name!r} as the object: named after the places it is in")
    return parts[:-1]


def _appositive(out: ParsedQuery, part: list[str]) -> bool:
    """ "the lamp, the tall one", "the pot on the stove, the big one": a noun phrase after a comma
    that is "the" / "a", attribute words and "one", said of the target: its attributes are the
    target's (merged into ``out.primary``). False for any other part, or with no target yet."""
    words = [t for t in part if t not in FILLERS]
    negated = words[:1] == ["not"]  # "the mug, not the white one": the colour it is not
    words = words[1:] if negated else words
    said = words[1:-1]
    if out.primary is None or not out.primary.name or len(words) < 3 or words[0] not in {"the", "a"}:
        return False
    if words[-1] != "one" or not all(t in _ATTRIBUTE_WORDS for t in said):
        return False
    np_ = parse_np(words)
    if np_ is None or np_.name:
        return False
    _merge_attributes(out.primary.attributes, _negated(np_.attributes) if negated else np_.attributes)
    return True


def _negated(attrs: TargetAttributes) -> TargetAttributes:
    """Attributes said after "not" ("not the white one", "not the big mug"): the colour becomes
    the one the target is not; a size or material a detail ("not big")."""
    other = [*attrs.other, *(f"not {v}" for v in (attrs.size, attrs.material) if v)]
    return TargetAttributes(not_color=attrs.color or attrs.not_color, other=other)


def _choices(out: ParsedQuery, seg: list[str], rest: list[list[str]]) -> None:
    """The other objects a subject offers as the answer ("the lamp or the chair", "which is
    bigger, the mug or the bowl", "which of the lamp and the chair is closer to the sofa"): kept
    in ``out.choices`` when they are joined by "or", or compared by a ranking, and each names an
    object of a category other than the target's. A subject that is only a question word or a
    pronoun ("which one is closer ..., the plant or the lamp") gives way to the first choice."""
    if not rest or not (CHOICE_WORDS & set(seg) or out.ranking is not None):
        return
    said = out.primary
    for part in rest:
        np_ = parse_np(part)
        if np_ is None or not np_.name or _not_an_object(np_) is not None:
            continue
        p = out.primary
        if p is None or not p.name or (p is said and _not_an_object(p) is not None):
            out.primary = np_
        elif V.canonical(np_.name) != V.canonical(p.name) and np_.name != p.name:
            if all(np_.name != c.name for c in out.choices):
                out.choices.append(np_)
    if not out.choices:
        return
    names = ", ".join(n.name for n in [out.primary, *out.choices] if n is not None)
    out.notes.append(f"a choice between {names}: candidates of each are searched and compared")
    if said is not None and said is not out.primary and said.text:  # "which is softer, the pillow or ..."
        graded = [w for w in said.text.split() if S.graded(w)]
        what = f"{', '.join(graded)}: a comparison no stage measures, any of them may answer" if graded else ""
        out.notes.append(f"not read: {said.text!r}" + (f" ({what})" if what else ""))


def _clause_pieces(tokens: list[str]) -> list[list[str]]:
    """``tokens`` cut at the words that open another clause (``NOUN_TERMINATORS``): "the cellar
    for a bucket" -> [the cellar], [a bucket]; the first piece always (maybe empty), then every
    later piece that has words."""
    pieces: list[list[str]] = [[]]
    for t in tokens:
        if t in NOUN_TERMINATORS:
            pieces.append([])
        else:
            pieces[-1].append(t)
    return [pieces[0], *(p for p in pieces[1:] if p)]


def _lead_words(tok: list[str], wrapper: str = "") -> int:
    """How many words before the noun phrase's last determiner are no part of it: a verb phrase
    the wrapper left ("wanna grab my phone", "take a look", "mind fetching the box"). None are
    where those words hold a category, a room or a pronoun ("the mug the kid uses"), or "of" ends
    them ("a cup of the tea")."""
    k = max((i for i, t in enumerate(tok) if t in DETERMINERS), default=0)
    lead, rest = tok[:k], [t for t in tok[k + 1 :] if t not in FILLERS | DETERMINERS | PRONOUNS]
    verb_said = len(lead) >= 3 or bool(wrapper and wrapper not in DETERMINERS and wrapper not in LEAD_NOUNS)
    if rest and len(lead) >= 2 and lead[-1] == "of" and verb_said and not any(t in DETERMINERS for t in lead):
        return k  # "i lost track of a white bowl", "took care of the plant": a verb, a bare noun, "of"
    if not lead or not rest or lead[-1] == "of" or any(t in PRONOUNS for t in lead) or _head_span(lead):
        return 0  # "which flora is the (tallest)": no noun after the determiner
    return 0 if any(_match_room(lead, i) for i in range(len(lead))) else k


LEAD_NOUNS = {"which", "what", "whichever", "me", "us", "please"}  # a wrapper word that is no verb
NOUN_POSITION = DETERMINERS | {"which", "what", "whichever"}  # a noun follows: "which flora is the tallest"


def _subject(out: ParsedQuery, tokens: list[str]) -> ParsedTarget | None:
    """The subject noun phrase of a sentence's first segment. Words before it that are no part
    of it (``_lead_words``) are noted as not read; the phrases after a clause word ("check the
    cellar for a bucket") are kept in ``out.strays`` for ``_choose_target``. A subject that
    names no object gives way to its "of" phrase where that names one ("thinking of a mug")."""
    first, *strays = _clause_pieces(tokens)
    out.strays += strays
    k = _lead_words(first, out.lead)
    np_ = parse_np(first[k:]) if first[k:] else None
    if k and first[k - 1] == "not" and np_ is not None and np_.attributes.color:  # "not the white mug"
        np_.attributes = _negated(np_.attributes)
        k -= 1
    if k:
        out.notes.append(f"not read: {' '.join(first[:k])!r} (no object named there)")
    light_head = np_ is not None and np_.name.split()[-1:] and np_.name.split()[-1] in LIGHT_NOUNS  # "that stuff"
    out.light_subject = bool(LIGHT_NOUNS & set(first[k:])) and (
        bool(light_head)
        or (np_ is None and set(first[k:]) <= LIGHT_NOUNS | DETERMINERS | DEMONSTRATIVES)  # "that thing on the desk"
    )
    if np_ is not None and not k and out.lead in NOUN_POSITION and np_.text:  # "find the phne", "which flora"
        np_.text = f"{out.lead} {np_.text}"
    if np_ is not None and _not_an_object(np_) is not None and "of" in first[k:]:  # "i thinking of a mug"
        j = len(first) - first[::-1].index("of")
        after = parse_np(first[j:]) if first[j:] else None
        if after is not None and after.name and _not_an_object(after) is None:
            out.notes.append(f"not read: {' '.join(first[k : j - 1])!r} (no object named there)")
            return after
    return np_


def _same_name(word: str, name: str) -> bool:
    """Whether a modifier names the target's own category ("the fridge-freezer", "the
    wardrobe/closet"): said twice, no detail of it."""
    return V.canonical(word) is not None and V.canonical(word) == V.canonical(name)


def _not_an_object(np_: ParsedTarget) -> str | None:
    """Why the phrase ``np_`` names no object (``objecthood.not_an_object``), None when it does
    or when it is a pronoun (the context resolves it)."""
    if not np_.name:
        return None
    after = _after_determiner(np_)
    return O.not_an_object(np_.name, known=np_.known, resolved=np_.resolution is not None, after_determiner=after)


def _after_determiner(np_: ParsedTarget) -> bool:
    """Whether the phrase was said in noun position: a determiner (or "which") at most three
    words before its head ("the big blue phne"; not "show me the one": no determiner before "me")."""
    words, head = np_.text.split(), np_.name.split()[-1:]
    at = max((i for i, w in enumerate(words) if [V.singular_phrase(w)] == head or [w] == head), default=None)
    return at is not None and any(t in NOUN_POSITION for t in words[max(0, at - 3) : at])


def _choose_target(out: ParsedQuery) -> None:
    """Keep the sentence's subject as its target only where it names an object (``objecthood``):
    otherwise the first phrase after a clause word that does ("could you check the cellar for a
    bucket" -> bucket), the subject a room then the room to search (hard, as "in the cellar").
    A subject that is no object and no room, and every phrase not used, is listed in the notes;
    with no object named at all the sentence has no target (``primary`` None)."""
    subject, strays, out.strays = out.primary, out.strays, []
    why = _not_an_object(subject) if subject is not None else "no noun phrase"
    found: ParsedTarget | None = None
    if why is not None:
        for k, stray in enumerate(strays):
            np_ = parse_np(stray)
            if np_ is not None and np_.name and _not_an_object(np_) is None:
                found, strays = np_, strays[:k] + strays[k + 1 :]
                break
    for stray in strays:
        out.notes.append(f"not read: {' '.join(stray)!r}")
    if why is None:
        return
    rooms = [r for r in (subject.rooms or [subject.name]) if room_kind(r)] if subject is not None else []
    if subject is not None and found is None and _described_as_object(out, subject, why, bool(rooms)):
        return  # "the red lounge pushed against the wall", "the lowest lam": said as a thing
    indefinite = subject is not None and subject.name in O.INDEFINITES  # "something left of the sofa"
    if found is None:  # "between the lamp and the plant, show me the taller one": a choice
        found = _between_as_choice(out)
    # "in the kitchen, have you seen the mug?": said as a landmark (not "the thing left of the tv":
    # a light noun says the object is not named, and its landmark is no guess at it)
    if found is None and not indefinite and not out.light_subject:
        found = _landmark_as_target(out)
    if subject is not None and rooms and not subject.known:  # "check the cellar", "the living room"
        out.add_scope(ScopeMention("room", rooms, subject.text or " ".join(rooms)))
    elif subject is not None:
        out.notes.append(f"not read as the object: {subject.text or subject.name!r} ({why})")
    out.primary = found


def _between_as_choice(out: ParsedQuery) -> ParsedTarget | None:
    """ "between the shoe rack and the plant, show me the taller one": a ranking whose target
    names no object, over the two objects of a "between": they are the choice (the first the
    target, the second in ``out.choices``), not the landmarks of a third object; so is a
    "between" said beside another place of the target ("between the mug and the cup, which one
    is on the desk": the other place says which; "what's between the lamp and the plant" asks
    for a third object)."""
    framed = [s for s in out.supports if s.relation == "between"]
    pair = [s for s in framed if s.name and _not_an_object(s) is None]
    last = max((k for k, s in enumerate(out.supports) if s.relation == "between"), default=len(out.supports))
    placed = any(s.relation not in (None, "between") for s in out.supports[last + 1 :])  # said after it
    if (out.ranking is None and not placed) or len(pair) != 2:
        return None
    first, second = (replace(s, relation=None, clause="") for s in pair)
    out.supports = [s for s in out.supports if s.relation != "between"]
    out.notes += [f"not read: {s.text or s.name!r}" for s in framed if s not in pair]
    if V.canonical(first.name) != V.canonical(second.name):
        out.choices.append(second)
    how = "the ranking compares them" if out.ranking is not None else "the places say which"
    out.notes.append(f"a choice between {first.name}, {second.name}: {how}")
    return first


def _landmark_as_target(out: ParsedQuery) -> ParsedTarget | None:
    """The first landmark that names an object, taken out of ``out.supports`` to be the target,
    when the subject names none: its relation to a subject that is no object ("in the kitchen,
    have you seen the mug": kitchen near mug) means nothing; None when no landmark names one."""
    for k, np_ in enumerate(out.supports):
        if np_.name and _not_an_object(np_) is None:
            out.supports.pop(k)
            out.promoted = np_
            out.notes.append(f"read {np_.name!r} as the object: said as a landmark of a subject that names none")
            for s in out.supports:  # "have you seen the backpack that's under the desk": its own clause
                s.either = None if s.either == np_.name else s.either
                if s.of == np_.name:
                    s.of = None
                    out.notes = [
                        n
                        for n in out.notes
                        if n != f"{s.clause!r} may describe the {np_.name}: both readings are measured"
                    ]
            np_.attributes.other = [w for w in np_.attributes.other if w not in CLAUSE_SUBJECTS]  # "you (seen)"
            return replace(np_, relation=None, clause="")
    return None


def _described_as_object(out: ParsedQuery, subject: ParsedTarget, why: str, room: bool) -> bool:
    """Whether the sentence describes its subject as a thing, against the objection ``why``: a
    colour, size or material, or a relation to the room's structure ("the red lounge against the
    wall": no room has those); for a noun WordNet reads as an abstraction or does not know
    (``objecthood.WEAK``) in noun position, also a relation to a landmark, a ranking or a count
    ("the phon on the bed", "the lowest lam", "there are two lams"; not "show me the lower one")."""
    a = subject.attributes
    if a.color is not None or a.size is not None or a.material is not None or out.primary_relation is not None:
        return room or why in O.WEAK
    said = bool(out.supports or out.ranking is not None or subject.count)
    return not room and why in O.WEAK and said and _after_determiner(subject)


def _parts_as_details(out: ParsedQuery) -> None:
    """A landmark "with" / "has" / "without" names that is a part of the target ("the nightstand
    with drawers", "it has two doors", "the mug without a handle": ``objecthood.part_of``) is a detail of the target, not an object beside
    it: kept with its attributes (``TargetAttributes.other``) and noted as unverifiable, never
    searched for (a drawer of another nightstand could only contradict the right one)."""
    p = out.primary
    if p is None or not p.name:
        return
    for s in list(out.supports):
        head = s.text.split()[-1:] if s.text else []
        clause = s.clause.removeprefix("not ")
        without = clause.startswith("without ")  # "the table without drawers": no drawers, a detail too
        if s.relation != "near" or not (clause.startswith("with ") or without) or not head:
            continue
        if O.part_of(head[0], p.name):
            out.supports.remove(s)
            said = " ".join(t for t in s.text.split() if t not in DETERMINERS) or s.name
            p.attributes.other.append(f"without {said}" if without else said)


def _group_target(out: ParsedQuery, group: list[str]) -> None:
    """The target named by a partitive group, which may carry its own landmarks: "of the counters
    near the stove, the one that's closest" -> counter, near stove; a distance superlative
    without a landmark of its own ("closest") is then measured to the group's landmark, not to
    the viewer."""
    before = len(out.supports)
    out.lead = "the"  # the group was said after "of (the)": a noun phrase ("of the two toyss")
    _read_segments(out, group)
    near = [s for s in out.supports[before:] if s.relation in R.PROXIMITY and s.name]
    r = out.ranking
    if r is not None and r.quantity == "depth" and r.reference is None and len(near) == 1 and r.word:
        if any(w in r.word for w in ("close", "near", "far", "further")):
            r.quantity, r.reference = "distance", near[0]
            out.notes = [n for n in out.notes if not n.startswith(f"'{r.word}': no landmark named")]


# "the monitor on the right of the two monitors": a side relation to the target's own category,
# in the plural, is a superlative over that group, not a relation to another monitor
_SIDE_RANKINGS: dict[str, tuple[RankQuantity, str, str]] = {
    "left_of": ("lateral", "min", "leftmost"),
    "right_of": ("lateral", "max", "rightmost"),
    "in_front_of": ("depth", "min", "frontmost"),
    "behind": ("depth", "max", "backmost"),
}


def _side_of_group(out: ParsedQuery) -> None:
    if out.ranking is not None or out.primary is None or not out.primary.name:
        return
    for s in list(out.supports):
        plural = (s.count or 0) >= 2 or (s.text.split()[-1:] != [s.name] and V.singular_phrase(s.text) != s.text)
        if s.relation in _SIDE_RANKINGS and not s.negated and _same_object(s, out.primary) and plural:
            quantity, order, word = _SIDE_RANKINGS[s.relation]
            # the extreme of all: one of the two ("on the right of the two") or right of both
            out.ranking = ParsedRanking("superlative", quantity, order, word)
            out.supports.remove(s)
            return


def parse_sentence(tok: list[str]) -> ParsedQuery:
    """One sentence: subject noun phrase, landmarks with relations, ranking, rooms and floors."""
    out = ParsedQuery(primary=None)
    # "something to sit on", "where the dirty plates go": read as the categories that serve it,
    # before "where'd the lamp go" loses the question's final verb (a past question is no use)
    purpose = read_purpose(tok)
    if purpose is None and find_purpose(tok) is None:
        tok = G.drop_question_tail(tok)
        purpose = read_purpose(tok)
    tok = G.far_side(G.within_distance(purpose[0] if purpose is not None else _unserved_purpose(out, tok)))
    tok, before = G.errand(tok)
    errand_rooms = _room_mentions(before)
    if errand_rooms:  # "go to the kitchen and find ...": where to go
        out.add_scope(ScopeMention("room", errand_rooms, " ".join(before)))
    tok, stance = G.viewpoint(tok)
    if stance:
        out.notes.append(f"viewpoint {' '.join(stance)!r} not modelled: left / right are the recording's view")
    tok, away = G.facing_away(tok, BOUNDARY)
    if away:
        out.notes.append(f"{' '.join(away)!r} not measured: which way an object faces is unknown (axis boxes)")
    tok = G.not_but_other(G.either_side(G.drop_introducer(tok)), _REL_FIRST)
    bare = strip_lead(tok)
    out.lead = tok[len(tok) - len(bare) - 1] if len(bare) < len(tok) else ""  # "find the": "the"
    bare, room_notes = room_places.read(bare, _match_room, BOUNDARY)  # "mid-room", "in any room", "the back wall"
    out.notes += room_notes
    tok = G.possession(_cut_scopes(bare, out), BOUNDARY)
    said, (tok, group) = tok, G.cut_partitive(tok, DETERMINERS | {"all"})
    tok, out.group = G.cut_group(tok, BOUNDARY, DETERMINERS)  # before the rankings: "whichever of the four"
    tok, match = G.cut_ranking(tok, BOUNDARY, DETERMINERS)
    if match is None and group:  # "which of the two is nearer the window, the desk or the bookshelf"
        match = G.cut_ranking(said, BOUNDARY, DETERMINERS)[1]  # the ranking said inside the partitive
    out.ranking = _ranking(match or (out.group.rank if out.group is not None else None), out)
    _read_segments(out, tok)
    _choose_target(out)
    _contents_compound(out)
    if group and (out.primary is None or not out.primary.name):  # "of all the chairs, the one ..."
        _group_target(out, group)
        _choose_target(out)
    _side_of_group(out)
    if purpose is not None and out.primary is not None and out.primary.name == purpose[1].category:
        out.primary.resolution = purpose[1]
    features = [n.removeprefix("feature: ") for n in out.structure_notes if n.startswith("feature: ")]
    out.structure_notes = [n for n in out.structure_notes if not n.startswith("feature: ")]
    if out.primary is not None:
        out.primary.attributes.other.extend(features)
    return out


def _contents_compound(out: ParsedQuery) -> None:
    """ "the box full of tissues" is a tissue box, as "a box of tissues" is: a container whose
    contents name a category with it (contents + container) is that category, no landmark."""
    p = out.primary
    if p is None or not p.name:
        return
    for s in out.supports:
        words = [t for t in s.text.split() if t not in DETERMINERS]
        known = V.canonical(f"{V.singular_phrase(' '.join(words))} {p.name}") if words else None
        full = s.clause.startswith(R.CONTENTS_WORDS)  # not "the shelf with books on it"
        if s.relation == "holds" and full and not s.negated and s.count is None and known:
            p.name, p.known = known, True
            out.supports.remove(s)
            return


def _unserved_purpose(out: ParsedQuery, tok: list[str]) -> list[str]:
    """A purpose phrase no category serves ("somewhere to work at" with no desk reading) is cut
    and noted: its words ("work") are no object to look for. One that names an object itself
    ("where the dirty plates go" with no serving category) is read as an ordinary phrase instead,
    noted: the object it names is what a plain lookup would find, and the reading falls no lower
    than that."""
    span = find_purpose(tok)
    if span is None:
        return tok
    if named_categories(span.text):
        out.notes.append(f"{span.text!r}: a use no category serves, read by the object it names")
        return tok
    out.notes.append(f"not read: {span.text!r} (a use no category serves)")
    return tok[: span.start] + tok[span.end :]


def _same_object(subject: ParsedTarget, target: ParsedTarget) -> bool:
    """Whether a later sentence's subject names the target again: the same head ("the chair"
    again, "the couch" for a sofa) or a more general word for it ("This is an office chair. The
    chair is ...": the target's head noun alone, or a category the target is a kind of,
    ``plan.kinds``)."""
    cs, ct = V.canonical(subject.name) or subject.name, V.canonical(target.name) or target.name
    return subject.name == target.name or cs == ct or ct.split()[-1] == cs or kind_of(ct, cs)


def _merge_attributes(into: TargetAttributes, extra: TargetAttributes) -> None:
    for f in ("color", "not_color", "size", "material"):
        if getattr(into, f) is None and getattr(extra, f) is not None:
            setattr(into, f, getattr(extra, f))
    into.other.extend(o for o in extra.other if o not in into.other)


def _merge_clause(out: ParsedQuery, clause: ParsedQuery) -> None:
    """Add a later sentence's relations, ranking and scopes to the target (see the grammar)."""
    out.supports += clause.supports
    for m in clause.mentions:
        if m not in out.mentions:
            out.add_scope(m)
    out.structure_notes += clause.structure_notes
    out.notes += clause.notes
    out.conflicts += clause.conflicts
    if clause.primary_relation is not None:
        _primary_relation(out, clause.primary_relation, clause.primary_clause)
    if out.ranking is not None and clause.ranking is not None and clause.ranking != out.ranking:
        out.notes.append(
            f"ranking {clause.ranking.word!r} of a later sentence not applied: ranked {out.ranking.word!r}"
        )
    out.ranking = out.ranking or clause.ranking
    out.group = out.group or clause.group
    out.choices += [c for c in clause.choices if all(c.name != o.name for o in out.choices)]
    if out.primary is not None and clause.primary is not None:
        _merge_attributes(out.primary.attributes, clause.primary.attributes)
        out.primary.rooms += [r for r in clause.primary.rooms if r not in out.primary.rooms]


def _give_back(clause: ParsedQuery) -> None:
    """A later sentence whose subject named nothing ("Should be near the coffee maker.") had its
    landmark read as its object (``ParsedQuery.promoted``); said after the target, it says where
    the target is: the landmark is a landmark again, and the sentence has no subject."""
    _restore_landmark(clause)
    clause.primary = None


def _restore_landmark(q: ParsedQuery) -> ParsedTarget:
    """The landmark read as ``q``'s object (``ParsedQuery.promoted``) made a landmark again: first
    of ``q.supports``, its note gone; returned."""
    landmark, q.promoted = q.promoted, None
    assert landmark is not None
    q.notes = [n for n in q.notes if not n.startswith(f"read {landmark.name!r} as the object")]
    q.supports.insert(0, landmark)
    return landmark


def _named_later(out: ParsedQuery, clause: ParsedQuery) -> None:
    """ "what's on top of the fridge? the bowl": the first sentence named no object, so its
    landmark stood in as the target (``ParsedQuery.promoted``); a later sentence that names one
    and says nothing of where gives the object, and the landmark its relation back."""
    assert clause.primary is not None
    landmark = _restore_landmark(out)
    out.notes.append(f"{clause.primary.name!r} named after: {landmark.clause!r} is where it is")
    out.primary = clause.primary
    _merge_clause(out, clause)


def _bare_description(sentence: list[str], subject: ParsedTarget | None) -> bool:
    """A later sentence opening with attribute words and naming no object ("white, ceramic,
    chipped, on the counter", "tall and white, by the sofa"): its subject, if any, is one of
    them (a colour or size word read as a name)."""
    if not sentence or sentence[0] not in _ATTRIBUTE_WORDS:
        return False
    return subject is None or not subject.name or subject.name in _ATTRIBUTE_WORDS


def _described(sentence: list[str]) -> TargetAttributes:
    """The attributes said before a bare description's first place ("white, ceramic, chipped"):
    colour, size and material, and the other words as details."""
    end = next((k for k, t in enumerate(sentence) if t in PLACE_STARTS), len(sentence))
    words = [t for t in sentence[:end] if t not in {",", "and", "."}]
    attrs = TargetAttributes()
    rest = _read_attributes(words, [False] * len(words), attrs)
    attrs.other += [words[k] for k in rest if words[k] not in FILLERS]
    return attrs


def _about_other_object(out: ParsedQuery, clause: ParsedQuery, text: str) -> None:
    """A sentence whose subject is another object: "A lamp is on it" -> the target is under a lamp."""
    subject = clause.primary
    assert subject is not None
    added = False
    for rel, negated in clause.pronoun_relations:
        inverse = R.inverse(rel)  # seen from the target: "a lamp is on it" -> it holds the lamp
        if inverse is not None:
            subject.relation, subject.negated = inverse, negated
            out.supports.append(subject)
            added = True
            break
    if not added and _bare_place(out, clause):  # "mug?? kitchen counter i think": where it is
        subject.relation, subject.clause = "near", text
        out.supports.append(subject)
        out.notes.append(f"{text!r}: a large object named alone after the target, read as where it is (near it)")
    elif not added:
        out.notes.append(f"sentence about another object ({subject.name}) not applied: {text!r}")


_SIZE_RANK = {"small": 0, "medium": 1, "large": 2}


def _bare_place(out: ParsedQuery, clause: ParsedQuery) -> bool:
    """Whether a later sentence is only a noun phrase, with no colour, size or material, naming a
    large category (the vocabulary's size class: furniture, fixtures) when the target is smaller
    (an unknown target counts as small): "keys? kitchen table probably", "the remote. sofa."
    name where the target is, not another object to find."""
    subject = clause.primary
    said = V.canonical(subject.name) if subject is not None else None
    have = V.canonical(out.primary.name) if out.primary is not None else None
    if said is None or subject is None or clause.supports or clause.ranking is not None or clause.pronoun_relations:
        return False
    a = subject.attributes
    if a.color or a.size or a.material or V.CATEGORIES[said].size != "large":
        return False  # "The sofa is red.": a description of another object; "the lamp": no place
    return _SIZE_RANK[V.CATEGORIES[have].size] < _SIZE_RANK["large"] if have else True


# the parser's own words: never "corrected" by the reader's pre-pass, and words it may correct to
READER_WORDS = G.GRAMMAR_WORDS | LEAD | FILLERS | PRONOUNS | OTHER | QUANTITY | ROOM_PREPS | NOUN_TERMINATORS | BOUNDARY
CONTENT_WORDS = G.RANK_STARTS | G.SIDE_WORDS | set(G.SIDES) | set(G.NUMBERS) | NEGATORS | PART_NOUNS | OTHER | SAME


def parse_query(query: str) -> ParsedQuery:
    """Parse a find-query (see module docstring). Never raises; an unusable query has primary None.
    The reader's pre-pass (``language.normalize``) first drops chat and corrects spelling."""
    read = normalize(query, READER_WORDS, CONTENT_WORDS)
    said_names = _NAMES.set(read.names)
    try:
        out = _parse_sentences(read.text)
    finally:
        _NAMES.reset(said_names)
    out.corrections, out.dropped = read.corrections, read.dropped
    remnant = (
        O.clause_remnant(out.primary.name, out.primary.text)
        if out.primary is not None and not out.primary.known
        else None
    )
    if remnant is not None and out.primary is not None and out.primary.resolution is None:
        out.notes.append(f"not read as the object: {out.primary.text or out.primary.name!r} ({remnant})")
        out.primary = None  # "the thing you bought": no object named, never "you bought"
    return out


def _repair_at(tok: list[str], i: int) -> int:
    """The length of the correction marker at ``tok[i]`` (``chat.REPAIR_PHRASES``; a
    ``REPAIR_WORDS`` word after a comma, "no" between commas), 0 for none."""
    for phrase in C.REPAIR_PHRASES:
        if tuple(tok[i : i + len(phrase)]) == phrase:
            # "the one I mean is ...": a relative clause on a pronoun, no correction
            return 0 if phrase[0] == "i" and tok[i - 1] in PRONOUNS | DETERMINERS | LIGHT_NOUNS else len(phrase)
    if tok[i] in C.REPAIR_WORDS and tok[i - 1] == "," and (tok[i] != "no" or tok[i + 1 : i + 2] == [","]):
        return 1
    return 0


def _self_repair(tok: list[str]) -> tuple[list[str], str | None]:
    """A sentence corrected by its speaker, and the note saying so; ``tok`` and None when there is
    no correction. After the last marker (``_repair_at``), words that name an object replace
    what was said before ("the lamp, no wait, the vase on the shelf" -> "the vase on the shelf");
    words that open with a relation replace the earlier place ("the mug on the table, no, on the
    counter" -> "the mug on the counter"); anything else leaves the sentence as it was. "not the
    mug, the cup" sets the first object aside the same way."""
    cuts = [(i, n) for i in range(1, len(tok)) if (n := _repair_at(tok, i))]
    if cuts:
        i, n = cuts[-1]
    elif tok[:1] == ["not"] and "," in tok:
        i, n = tok.index(","), 1
    else:
        return tok, None
    before = [t for t in tok[:i] if t != ","]
    after = tok[i + n :]
    while after and after[0] == ",":
        after = after[1:]
    if not before or not after or after[0] in _AUXILIARIES:  # "..., I mean is it on the desk"
        return tok, None
    if after[0] in _REL_FIRST:
        head = before[: next((k for k, t in enumerate(before) if k and t in _REL_FIRST), len(before))]
        return head + after, f"corrected by the speaker: {' '.join(before)!r} -> {' '.join(head + after)!r}"
    said = parse_sentence(after).primary
    if said is not None and said.name and _not_an_object(said) is None:
        return after, f"corrected by the speaker: {' '.join(before)!r} set aside for {' '.join(after)!r}"
    return tok, None


def _unhedged(tok: list[str], later: bool) -> list[str]:
    """A sentence without its opening hedges (``chat.HEDGES``: "I think it was on the dresser" ->
    "it was on the dresser", repeatedly: "I'm sure, I think"); a later sentence that is only a
    place ("probably by the front door") is said of the object: "it by the front door"."""
    while True:
        n = next((len(h) for h in C.HEDGES if tuple(tok[: len(h)]) == h and len(tok) > len(h)), 0)
        if not n:
            break
        tok = tok[n:]
        while tok and tok[0] in {",", "that"}:
            tok = tok[1:]
    if later and tok and tok[0] in _REL_FIRST and not _segments(tok)[0][2]:
        return ["it", *tok]
    return tok


def _named_after(tok: list[str]) -> list[str]:
    """A sentence opened by a pronoun and closed by the object it means, after a comma ("that one
    over there, the chair", "it's in the kitchen, the kettle") -> the object first ("the chair
    over there"); other sentences as they are."""
    if "," not in tok:
        return tok
    k = len(tok) - 1 - tok[::-1].index(",")
    head, tail = tok[:k], tok[k + 1 :]
    n = 2 if head[:2] in (["that", "one"], ["this", "one"], ["the", "one"]) else int(head[:1] in (["it"], ["that"]))
    if not n or not tail or tail[0] == "of" or any(t in _REL_FIRST or t == "," for t in tail):
        return tok  # "the one nearer the ottoman, of the two balls": a partitive, read as one
    named = parse_np(tail)
    if named is None or not named.name or _not_an_object(named) is not None:
        return tok
    return tail + head[n:]


PLACE_STARTS = frozenset(w.split()[0] for w in L.RELATIONS)  # "or the one by the bed": a place


def _parse_sentences(query: str) -> ParsedQuery:
    out: ParsedQuery | None = None
    tokens = G.side_one(G.named_for(C.denials(C.fallbacks(tokenize(query), PLACE_STARTS), PLACE_STARTS)))
    for sentence in G.split_sentences(tokens):
        sentence, repaired = _self_repair(_unhedged(sentence, later=out is not None))
        sentence = _named_after(sentence)  # after the correction: "it's the vase, no wait, the jar"
        clause = parse_sentence(sentence)
        if repaired is not None:
            clause.notes.insert(0, repaired)
        subject = clause.primary
        if out is None:
            out = clause
        elif out.primary is None or not out.primary.name:
            earlier = out.primary.attributes if out.primary is not None else None
            if subject is not None and subject.name:
                out.primary = subject
            _merge_clause(out, clause)
            if earlier is not None and out.primary is not None:
                _merge_attributes(out.primary.attributes, earlier)
        elif _bare_description(sentence, None if clause.promoted is not None else subject):  # "the mug: white, ..."
            _merge_attributes(out.primary.attributes, _described(sentence))
            if clause.promoted is not None:  # "tall and white, by the sofa": the sofa is where it is
                _give_back(clause)
            _merge_clause(out, clause)
            out.notes = [n for n in out.notes if not n.startswith(f"not read as the object: {sentence[0]!r}")]
        elif clause.promoted is not None:  # "Should be near the coffee maker.": no subject, the target's place
            _give_back(clause)
            _merge_clause(out, clause)
        elif subject is None or not subject.name or _same_object(subject, out.primary):
            _merge_clause(out, clause)
        elif out.promoted is not None and not clause.supports:
            _named_later(out, clause)
        else:
            _about_other_object(out, clause, " ".join(sentence))
    if out is not None:
        _parts_as_details(out)
    return out if out is not None else ParsedQuery(primary=None)
