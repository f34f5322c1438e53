"""The spatial relations: one ``RelationDef`` per ``RelationType``, the one table every reader uses.

Each entry says how the relation is read and measured:

- ``words``: the phrases the parser maps to it (``finder.plan.parse`` cuts a query at them,
  longest first; ``lexicon.RELATIONS`` is the word -> type map built from them), and
  ``negated_words``: phrases that state it as NOT holding ("far from" is negated ``near``);
- ``structure``: for the relations of the primary to the room's structure (against_wall,
  in_corner), the landmark noun that makes any relation phrase that relation ("next to the
  wall" is against_wall); such relations have no phrase of their own (in_middle has: "in the
  middle of" the room or its floor; ``plan.room_places`` reads the room's other forms);
- ``inverse``: the relation seen from the landmark ("a lamp is on it": the target holds the
  lamp); None where there is no single one (holds: on or inside; between: two landmarks; the
  structural ones: the room is their landmark);
- ``family``: contact (on, above, under, inside, holds), proximity (near, beside, next_to),
  lateral (left_of, right_of) and depth (in_front_of, behind) in the viewer's frame,
  opposition (facing: across open floor), structural (walls, corners and the middle of the
  room's geometry: the primary's own relation, the room its landmark, so no inverse; against_wall
  may name an object landmark, "on the same wall as the window") and group (between: two
  landmarks);
- ``measure``: the name of the function in ``finder.evidence.relations.MEASURES`` that measures
  it (this base unit must not import evidence; ``tests/language/test_language_relations.py`` checks the
  names), or ``measured=False`` when nothing measures it;
- ``viewer_frame``: measured in the camera of the primary's best view (the measure takes the
  relation and that pose);
- ``having_locatives``: the locatives that, after a verb of having and aimed back at the target
  ("the shelf with three books on it"), name this relation from the landmark's side
  (``finder.plan.grammar.possession``);
- ``marks``: single words that make an object phrase a spatial description (the LLM planner's
  short-phrase check); only unambiguous words ("in", "by", "with" also appear in object names);
- ``benchmarked``: whether the synthetic world words it (``finder.world.queries`` keeps its own
  wording templates, keyed by RelationType).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, get_args

from finder.state import RelationType

RelationFamily = Literal["contact", "proximity", "lateral", "depth", "opposition", "structural", "group", "room"]
# families measured between the primary and one landmark candidate (``evidence.relations.PAIRWISE``)
PAIRWISE_FAMILIES: frozenset[RelationFamily] = frozenset({"contact", "proximity", "lateral", "depth", "opposition"})


@dataclass(frozen=True)
class RelationDef:
    """One spatial relation: its words, inverse, family and measure (module docstring)."""

    type: RelationType
    family: RelationFamily
    words: tuple[str, ...] = ()
    negated_words: tuple[str, ...] = ()
    inverse: RelationType | None = None
    measure: str | None = None
    measured: bool = True
    benchmarked: bool = False
    viewer_frame: bool = False
    structure: str | None = None
    having_locatives: tuple[str, ...] = ()
    marks: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.measured != (self.measure is not None):
            raise ValueError(f"{self.type}: a measured relation names its measure, an unmeasured one none")

    @property
    def pairwise(self) -> bool:
        """Measured between the primary and one landmark candidate."""
        return self.family in PAIRWISE_FAMILIES


# left/right/in front of/behind are in the viewer's frame (the camera of the frames; see grammar).
# Superlative and comparative proximity ("closest to", "nearer to") is a ranking, read by
# ``finder.plan.grammar``, not a relation.
# "full of books", "filled with toys": what is on or in the target ("the box full of tissues"
# names a tissue box, ``finder.plan.parse``)
CONTENTS_WORDS = ("full of", "filled with", "packed with")
# the verbs of holding, said in a relative clause ("the rack that holds the towels")
CONTENTS_VERBS = ("holds", "contains", "carries", "supports")
TABLE: tuple[RelationDef, ...] = (
    RelationDef(
        "on",
        "contact",
        ("on top of", "on the top of", "on", "onto", "upon", "atop", "on the edge of"),
        inverse="holds",
        measure="on",
        benchmarked=True,
        having_locatives=("on top of", "on top", "on", "upon", "atop"),
        marks=("on", "atop"),
    ),
    RelationDef("above", "contact", ("above", "over"), inverse="under", measure="above", marks=("above",)),
    RelationDef(
        "under",
        "contact",
        ("under", "underneath", "beneath", "below"),
        inverse="above",  # "the desk the chair is tucked under" is above it (on it only when touching)
        measure="under",
        benchmarked=True,
        marks=("under", "below", "underneath", "beneath"),
    ),
    RelationDef(
        "inside",
        "contact",
        ("in", "inside", "inside of", "within", "into"),
        inverse="holds",
        measure="inside",
        benchmarked=True,
        having_locatives=("in", "inside"),
        marks=("inside",),
    ),
    # the target holds the landmark (it is on or in the target); "with N Ys on it" is rewritten
    # to "holding N Ys" by ``grammar.possession``; the world words it so ("the counter with two mugs on it")
    RelationDef(
        "holds",
        "contact",
        ("holding", "carrying", "containing", "supporting", "bearing", *CONTENTS_WORDS, *CONTENTS_VERBS),
        measure="holds",
        benchmarked=True,
    ),
    RelationDef(
        "near",
        "proximity",
        (
            "by",  # "by the window": near it, at any height (a mirror by the sink hangs above it)
            "at",
            "at the end of",
            "at the foot of",
            "at the head of",
            "at the edge of",
            "near",
            "nearby",
            "close to",
            "close by",
            "near to",
            "around",
            "among",
            "amongst",
            "surrounded by",
            "with",
            "out from",  # "the chair pulled out from the table"
            "from",  # "grab the cup from the table", "the book from the shelf": where it is now (on, in or at)
            "off",  # "pick up the toy off the floor", "the glass that fell off the table"
            "off of",
            "out of",  # "get the bowl out of the cupboard"
            "outside",  # "the bin outside the back door": by it, on its other side ("outside the kitchen": a room's negation)
            "outside of",
        ),
        negated_words=("far from", "far away from", "away from", "without"),
        inverse="near",
        measure="near",
        benchmarked=True,
        having_locatives=("close to", "by", "near", "around"),
        marks=("near",),
    ),
    RelationDef(
        "beside",
        "proximity",
        (
            "beside",
            "besides",
            "alongside",
            "along",
            "at the side of",
            "on the side of",
            "to the side of",
            "by the side of",
            "on either side of",  # "one of the two lamps on either side of the bed": each beside it
            "on each side of",
            "on both sides of",
            "either side of",
        ),
        inverse="beside",
        measure="beside",
        benchmarked=True,
        having_locatives=("beside", "alongside"),
        marks=("beside",),
    ),
    RelationDef(
        "next_to",
        "proximity",
        ("next to", "adjacent to", "right next to", "against"),
        inverse="next_to",
        measure="beside",
        benchmarked=True,
        having_locatives=("next to",),
        marks=("next", "against"),
    ),
    RelationDef(
        "left_of",
        "lateral",
        (
            "left of",
            "to the left of",
            "on the left of",
            "on the left side of",
            "to the left side of",
            "on the left hand side of",
        ),
        inverse="right_of",
        measure="lateral",
        viewer_frame=True,
    ),
    RelationDef(
        "right_of",
        "lateral",
        (
            "right of",
            "to the right of",
            "on the right of",
            "on the right side of",
            "to the right side of",
            "on the right hand side of",
        ),
        inverse="left_of",
        measure="lateral",
        viewer_frame=True,
    ),
    RelationDef(
        "in_front_of",
        "depth",
        ("in front of", "at the front of"),
        inverse="behind",
        measure="depth_order",
        viewer_frame=True,
    ),
    RelationDef(
        "behind",
        "depth",
        ("behind", "in back of", "at the back of"),
        inverse="in_front_of",
        measure="depth_order",
        viewer_frame=True,
        marks=("behind",),
    ),
    # "the chair facing the desk", "the sofa across from the tv"; an opening "facing the bed, ..."
    # is the speaker's stance (``grammar.viewpoint``), cut before relations are read
    RelationDef(
        "facing",
        "opposition",
        (
            "facing",
            "faces",
            "facing towards",
            "facing toward",
            "turned towards",
            "turned toward",
            "looking at",
            "looking towards",
            "pointing at",
            "pointing towards",
            "opposite",
            "opposite to",
            "opposite of",
            "across from",
            # across the room: the line between the two runs across the room's floor
            "across the room from",
            "on the other side of the room from",
            "on the opposite side of the room from",
            "on the far side of the room from",
            "at the other end of the room from",
            "at the opposite end of the room from",
        ),
        inverse="facing",
        measure="facing",
    ),
    # with an object landmark ("on the same wall as the window", from "along the wall with the
    # window": ``plan.room_places``): against the wall that landmark is on (``evidence.relations.same_wall``)
    RelationDef(
        "against_wall",
        "structural",
        ("on the same wall as", "along the same wall as", "against the same wall as", "by the same wall as"),
        measure="against_wall",
        benchmarked=True,
        structure="wall",
    ),
    RelationDef("in_corner", "structural", measure="corner", structure="corner"),
    # "in the middle of the room / floor": measured from the primary's room footprint
    # (``evidence.relations.middle``); said of an object ("in the middle of the table") it is near
    # that object (``plan.parse._attach``); the room's own forms ("mid-room", "the room's centre",
    # "in the middle of the kitchen") are brought to these words by ``plan.room_places``. No
    # inverse: the landmark is the room, no object
    RelationDef(
        "in_middle",
        "structural",
        ("in the middle of", "in the centre of", "in the center of", "at the centre of", "at the center of"),
        negated_words=("off centre of", "off center of", "away from the middle of", "away from the centre of"),
        measure="middle",
    ),
    RelationDef("between", "group", ("between", "in between"), measure="between", benchmarked=True, marks=("between",)),
    # "the lamp in the same room as the piano", from "in the room with the piano", "in whichever
    # room has the bathtub", "in the room where the tv is" (``plan.room_places``): the room the
    # candidate lies in holds one of the landmark's candidates (``evidence.relations.same_room``)
    RelationDef(
        "same_room",
        "room",
        ("in the same room as", "in the same room with", "in the same room that"),
        inverse="same_room",
        measure="same_room",
    ),
)

_BY_TYPE: dict[RelationType, RelationDef] = {d.type: d for d in TABLE}


def relation(kind: RelationType) -> RelationDef:
    """The table's entry for ``kind``."""
    return _BY_TYPE[kind]


def by_family(*families: RelationFamily) -> tuple[RelationType, ...]:
    """The relation types of ``families``, in the table's order."""
    return tuple(d.type for d in TABLE if d.family in families)


def family(kind: RelationType) -> RelationFamily:
    return _BY_TYPE[kind].family


def inverse(kind: RelationType) -> RelationType | None:
    """The relation seen from the landmark ("a lamp is on it": the target holds it); None: none."""
    return _BY_TYPE[kind].inverse


def structure_relation(head: str) -> RelationType | None:
    """The primary's relation a structure landmark (``lexicon.STRUCTURES``) makes of any relation
    phrase: "wall" / "walls" -> against_wall, "corner" -> in_corner; None for the others."""
    return next((d.type for d in TABLE if d.structure and head.startswith(d.structure)), None)


# near / beside / next_to: the relations that put the target close to its landmark at its side
PROXIMITY: frozenset[RelationType] = frozenset(by_family("proximity"))
# relation phrase -> type (negated phrases included), and the phrases stated as not holding
WORDS: dict[str, RelationType] = {w: d.type for d in TABLE for w in (*d.words, *d.negated_words)}
NEGATED_WORDS: frozenset[str] = frozenset(w for d in TABLE for w in d.negated_words)
# single words that make a phrase a spatial description (``RelationDef.marks``)
MARKS: frozenset[str] = frozenset(w for d in TABLE for w in d.marks)

assert set(_BY_TYPE) == set(get_args(RelationType)), "one RelationDef per RelationType"
assert len(WORDS) == sum(len(d.words) + len(d.negated_words) for d in TABLE), "a phrase reads as one relation"
