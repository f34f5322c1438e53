"""What the parser returns: ``ParsedQuery`` with its target and landmark noun phrases
(``ParsedTarget``), ranking and room / floor mentions, and the tokenizer."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Literal

from finder.language import lexicon as L
from finder.plan import grammar as G
from finder.state import RankForm, RankQuantity, RelationSpec, RelationType, TargetAttributes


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
    inverted: bool = False  # the object was said after its place ("in the corner there is a table")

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


# a dash before a determiner or a conjunction opens a clause
DASH = r"\s*[\u2013\u2014]\s*(?=(?:the|a|an|my|which|whichever|or|but|not)\b)|\s-+\s(?=(?:the|a|an|my|which|whichever|or|but|not)\b)"


def tokenize(text: str) -> list[str]:
    """Lower-case word tokens; "," kept (so is a dash before a determiner or a conjunction, ``DASH``:
    "the bathtub - the toilet or the sink"), and . ? ! ; as "." (a sentence mark); a slash between
    words is "or" ("the mug/cup", "and/or"), a spaced "&" or "+" is "and"."""
    text = G.expand_contractions(text)
    text = re.sub(r"\bw/o\b", " without ", text)  # text-speak: "w/o", "w/"
    text = re.sub(r"\bw/(?=[\s,.]|$)", " with ", text)
    text = re.sub(r"\band\s*/\s*or\b", "or", text)
    text = re.sub(r"\s&\s|\s\+\s", " and ", text)  # "the mug & the plate"
    text = re.sub(r"(?<=[a-z])\s*/\s*(?=[a-z])", " or ", text)
    text = re.sub(
        DASH, " , ", text, flags=re.IGNORECASE
    )  # a dash between clauses is a comma: "the bathtub - the toilet or the sink"
    text = text.replace("\u2013", "-").replace("\u2014", "-")  # any other dash joins words ("kitchen - kettle")
    text = re.sub(r"[_\-/]+", " ", text)
    text = re.sub(r"(?<!\d)\.|\.(?!\d)|[?!;:]", " . ", text)
    return re.findall(r"[a-z0-9]+(?:\.[0-9]+)?|,|\.", text)
