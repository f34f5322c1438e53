"""The typed protocol state of the Finder loop (paper Sec. 3, Appendix A).

Every object that crosses a stage boundary is defined here, as a validated
pydantic model with JSON round trip and JSON Schema export. Stages read and
write these objects only; they never reach into each other's internals.

Conventions: world frame is z-up, metres; camera poses are camera-to-world
4x4 matrices in the OpenCV camera convention (x right, y down, z forward).
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import AfterValidator, BaseModel, ConfigDict, Field, model_validator


class StateModel(BaseModel):
    """Base of all state objects: unknown fields are errors, assignments validated."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True)

    def to_json(self, **kw: Any) -> str:
        return self.model_dump_json(**kw)

    @classmethod
    def from_json(cls, text: str | bytes):
        return cls.model_validate_json(text)


def _finite(v: tuple[float, ...]) -> tuple[float, ...]:
    if not all(math.isfinite(x) for x in v):
        raise ValueError(f"coordinates must be finite, got {v}")
    return v


Vec3 = Annotated[tuple[float, float, float], AfterValidator(_finite)]
Unit = Annotated[float, Field(ge=0.0, le=1.0)]
PhrasePair = Annotated[list[Annotated[str, Field(min_length=1)]], Field(min_length=2, max_length=2)]

# ---------------------------------------------------------------- vocabularies
TargetRole = Literal["primary", "support"]
TargetUsage = Literal["memory_anchor", "disambiguate", "detect", "context_only"]
SemanticType = Literal["anchor", "verifier", "memory"]
ExecutionMode = Literal["global", "local_after_primary", "conditional", "none", "rescue_only"]
RelationType = Literal[
    "on",
    "above",
    "under",
    "near",
    "beside",
    "next_to",
    "against_wall",
    "inside",
    "left_of",
    "right_of",
    "between",
    "facing",
    "in_front_of",
    "behind",
    "in_corner",
    "in_middle",
    "holds",
    "same_room",
]
# What a superlative, comparative or ordinal ranks the target's candidates by (see RankingSpec).
RankQuantity = Literal[
    "distance",
    "volume",
    "height",
    "top",
    "bottom",
    "length",
    "footprint",
    "lateral",
    "depth",
    "isolation",  # groups: box gap to the nearest other candidate of the same category ("the lone stool")
    "centrality",  # groups: distance to the centroid of the candidate's group ("the middle chair of the row")
]
RankForm = Literal["superlative", "comparative", "ordinal"]
MatchLevel = Literal["strong", "partial", "weak", "mismatch", "unclear"]
YesNoUnclear = Literal["yes", "no", "unclear"]
WallContact = Literal["direct", "partial", "not_visible"]
ImageContext = Literal["full_room", "partial_room", "object_focused", "unclear"]
Completeness = Literal["complete", "partial", "unclear"]
JudgeAction = Literal["accept", "continue", "abort"]
# the decisions a judge may end a loop with: the three above, and "clarify" (ask the person which of
# tied candidates they mean; only with ``FinderConfig.ask`` "auto", see ``finder.verify.clarify``)
DecisionAction = Literal["accept", "continue", "abort", "clarify"]
HintPreference = Literal["routing", "phrase", "both", "none"]
# What changed a later loop (``HintEffect.kind``; finder.plan.hints lists the readers of each)
HintKind = Literal[
    "preference",
    "follow_up",
    "deprioritized",
    "explored_point",
    "explored_region",
    "explored_frames",
    "explored_room",
    "support_retarget",
    "suggested_rooms",
    "reading",
    "confusable_check",  # the judge: a confusable category detected under the target's name, so labels vote
    "landmark_check",  # the judge: a landmark's confusable category detected under the landmark's name
    "survey",  # the judge: the answer needs instances not seen yet (a group's census), frames at half the stride
    "rescue",  # the router: no primary seen yet, frames around the support candidates first
]
# Why a fact explicitly contradicts the query (finder.verify.facts.Contradiction): a known other
# category, a type / colour mismatch, a relation measured as violated, a ranked candidate clearly
# not at the wanted position, away from the wall of "against the wall", outside the hard scope, in
# no group of the stated size ("one of the twin lamps": a lamp with no twin)
ContradictionKind = Literal["category", "type", "colour", "relation", "ranking", "wall", "room", "group"]
ScopeKind = Literal["room", "floor"]


# ---------------------------------------------------------------- request
class ResolvedObject(StateModel):
    """An object resolved earlier in the session (sequential grounding, QA)."""

    name: str
    position: Vec3 | None = None
    room: str | None = None
    step: int | None = None
    candidate_key: str | None = None
    # its 3D box when the loop measured one: relations to it ("the book on it") can then be measured
    bbox_min: Vec3 | None = None
    bbox_max: Vec3 | None = None


class MemoryHint(StateModel):
    """Optional session memory: where something was seen before. A hint, not truth."""

    label: str
    position: Vec3 | None = None
    room: str | None = None
    frame_indices: list[int] = Field(default_factory=list)
    source: str = "memory"
    confidence: Unit = 0.5


class TimeWindow(StateModel):
    """A span of recording time (seconds, the frames' ``timestamp`` clock), open at either end.

    ``mode`` "restrict": only frames inside are searched; "prefer": frames inside are routed first.
    """

    start: float | None = None
    end: float | None = None
    mode: Literal["restrict", "prefer"] = "restrict"
    reason: str = ""  # "before I went to the bedroom", "at 10:30"

    @model_validator(mode="after")
    def _ordered(self) -> TimeWindow:
        if self.start is not None and self.end is not None and self.end < self.start:
            raise ValueError(f"end: {self.end} is before start {self.start}")
        return self

    def contains(self, t: float | None) -> bool | None:
        if t is None:
            return None
        return (self.start is None or t >= self.start) and (self.end is None or t <= self.end)


class FinderRequest(StateModel):
    """The query plus context injected by the outer harness (paper Sec. 3.5)."""

    query: Annotated[str, Field(min_length=1)]
    task_context: str = ""
    session_context: list[str] = Field(default_factory=list)
    step_label: str | None = None
    future_steps: list[str] = Field(default_factory=list)
    mentioned_entities: list[str] = Field(default_factory=list)
    resolved_objects: list[ResolvedObject] = Field(default_factory=list)
    room: str | None = None
    floor: int | None = None
    memory_hints: list[MemoryHint] = Field(default_factory=list)
    time_window: TimeWindow | None = None  # injected by the outer harness from the question's time


# ---------------------------------------------------------------- plan
class SupportPolicy(StateModel):
    semantic_type: SemanticType
    execution_mode: ExecutionMode
    expected_value: Unit


class TargetAttributes(StateModel):
    color: str | None = None
    not_color: str | None = None  # a colour the target is said not to be ("the mug that isn't white")
    size: str | None = None
    material: str | None = None
    other: list[str] = Field(default_factory=list)


class RelationSpec(StateModel):
    """How the primary relates to this support target ("primary is <type> support").

    On the primary itself only ``against_wall`` (reference "wall") is meaningful.
    """

    type: RelationType
    reference: str | None = None
    negated: bool = False  # "the chair that is not at the table": the relation must NOT hold
    count: Annotated[int, Field(ge=1)] | None = None  # "the table with two chairs": instances of the support
    # a relative clause on another landmark: "the lamp on the table that stands by the sofa" -> the
    # sofa's relation with of="table" (the table is near the sofa). Both readings are measured - the
    # target's landmark ``of`` in the relation (two hops) or the target itself (one hop) - and
    # either bears it out (finder.evidence.chains)
    of: str | None = None
    # ``of`` read from a phrase right after the landmark with no relative pronoun ("the book on the
    # coffee table beside the pillow"): the target's own reading is the first one, the landmark's
    # counts less (finder.evidence.chains.UNMARKED_HOP)
    unmarked: bool = False
    # a landmark said as an alternative to another ("on the desk or the nightstand": the
    # nightstand's relation has either="desk"): the target need meet one of them
    # (finder.evidence.cards.either_place)
    either: str | None = None


class RankingSpec(StateModel):
    """A superlative, comparative or ordinal over the primary's candidates in scope.

    "the tallest lamp" -> (superlative, height, max); "the chair closest to the door" ->
    (superlative, distance, min, reference "door"); "the smaller of the two vases" ->
    (comparative, volume, min, group 2); "the second chair from the door" -> (ordinal,
    distance, min, reference "door", index 2); "the leftmost cup" -> (superlative, lateral,
    min): lateral and depth are measured in the viewer's frame (the camera of the views that
    show the candidates), lateral growing to the right, depth away from the viewer.
    Quantities: distance (box gap to the reference's nearest candidate), volume, height
    (vertical extent), top / bottom (height of the box's top / bottom above the floor),
    length (longest horizontal extent), footprint (floor area).
    """

    form: RankForm
    quantity: RankQuantity
    order: Literal["max", "min"]
    reference: str | None = None  # landmark category for "distance"
    index: Annotated[int, Field(ge=1)] = 1  # 1 = the extreme; 2 = "the second ..."
    group: Annotated[int, Field(ge=2)] | None = None  # comparatives: "of the two" -> 2
    word: str = ""  # the words as said ("tallest", "closest to")

    @model_validator(mode="after")
    def _distance_needs_reference(self) -> RankingSpec:
        if self.quantity == "distance" and not self.reference:
            raise ValueError("reference: a distance ranking needs the landmark it is measured to")
        return self


class GroupSpec(StateModel):
    """The target is one member of a group of candidates of its own category (see
    ``finder.evidence.groups``): "one of the twin lamps", "either of the two mugs", "one of the
    pair of chairs" -> (pair, size 2); "one of the three stools" -> (group, size 3); "whichever of
    the four mugs ..." -> (group, size 4, strict False: a hint, never a contradiction); "the only
    lamp on the desk" -> (only): the one that fits, a second one that fits is an ambiguity.
    A group is the category's candidates chained within a gap (box gap); any member of a group of
    ``size`` answers, a candidate in no such group is contradicted when ``strict``."""

    kind: Literal["pair", "group", "only"]
    size: Annotated[int, Field(ge=2)] | None = None  # members the group has (None: any number)
    # metres: members chain within this box gap; None: the evidence's gap for the kind
    # (``finder.evidence.groups``: PAIR_GAP 2.5 m for a pair, ROW_GAP 1.2 m otherwise)
    gap: Annotated[float, Field(gt=0.0)] | None = None
    strict: bool = True  # a candidate outside a group of ``size`` contradicts the query
    word: str = ""  # the words as said ("twin", "one of the two")


class TargetSpec(StateModel):
    name: Annotated[str, Field(min_length=1)]
    role: TargetRole
    phrases: PhrasePair
    usage: TargetUsage = "detect"
    attributes: TargetAttributes = Field(default_factory=TargetAttributes)
    relation: RelationSpec | None = None
    support_policy: SupportPolicy | None = None
    # other categories the query's word may mean, tried in turn when this one is not seen
    # ("portable computer": laptop, else notebook; see finder.plan.hints.next_reading)
    alternatives: list[str] = Field(default_factory=list)
    # other categories that answer as well as this one, searched together with it: the two of a
    # choice question ("which is closer to the sofa, the lamp or the chair?") or every category a
    # purpose reading serves ("a place to lie down": bed, sofa); a ranking compares them all
    any_of: list[str] = Field(default_factory=list)
    # confusable categories also detected under this target's name (the judge's ``check_labels``
    # hint): a candidate the detector reported under both votes between them, so an object seen
    # as this target in a few views and as its confusable in most is labelled by the vote
    check_labels: list[str] = Field(default_factory=list)
    # the use the query named the object by ("something to drink tea out of"; the reader's purpose
    # reading): any category serving it nearly as well as the best answers (finder.language.purpose)
    purpose: str = ""
    # the query's own word for the object where the reader read it as another category ("rack"
    # read as shelf, "crate" as box): detected as well, so a detector whose labels hold the word
    # (a ScanNet "rack", an open-vocabulary model) finds what was named; a label equal to it matches
    said: str = ""

    @model_validator(mode="after")
    def _support_needs_policy(self) -> TargetSpec:
        if self.role == "support" and self.support_policy is None:
            raise ValueError(f"support target {self.name!r}: support_policy is required")
        return self


class Scope(StateModel):
    kind: ScopeKind
    name: str
    weight: Unit = 1.0
    reason: str = ""

    @property
    def key(self) -> str:
        return f"{self.kind}:{self.name}"


class ExploredConstraint(StateModel):
    """A region, point or frame set that later loops should deprioritise."""

    kind: Literal["point", "region", "frames", "room"]
    center: Vec3 | None = None
    radius: Annotated[float, Field(ge=0.0)] = 0.0
    frame_indices: list[int] = Field(default_factory=list)
    room: str | None = None
    reason: str = ""


class ScopePlan(StateModel):
    hard_scopes: list[Scope] = Field(default_factory=list)
    soft_scopes: list[Scope] = Field(default_factory=list)
    frame_budgets: dict[str, Annotated[int, Field(ge=0)]] = Field(default_factory=dict)
    global_reserve: Annotated[int, Field(ge=0)] = 0
    explored_constraints: list[ExploredConstraint] = Field(default_factory=list)
    time_window: TimeWindow | None = None  # the router restricts to / prefers these frames

    @property
    def total_budget(self) -> int:
        return sum(self.frame_budgets.values()) + self.global_reserve


class SearchPlan(StateModel):
    primary: TargetSpec
    supports: list[TargetSpec] = Field(default_factory=list)
    evidence_goals: list[str] = Field(default_factory=list)
    scope_plan: ScopePlan = Field(default_factory=ScopePlan)
    ranking: RankingSpec | None = None  # superlative / comparative / ordinal over the primary's candidates
    group: GroupSpec | None = None  # "one of the twin lamps": any member of a group of the primary's category
    planner: str = ""
    notes: str = ""

    @model_validator(mode="after")
    def _exactly_one_primary(self) -> SearchPlan:
        if self.primary.role != "primary":
            raise ValueError("primary: the primary target must have role 'primary'")
        for i, s in enumerate(self.supports):
            if s.role == "primary":
                raise ValueError(f"supports[{i}] ({s.name!r}) has role 'primary': a plan has exactly one primary")
        return self

    @property
    def targets(self) -> list[TargetSpec]:
        return [self.primary, *self.supports]


# ---------------------------------------------------------------- detection / candidates
class MaskRLE(StateModel):
    """Row-major run-length encoding of a boolean mask; runs alternate 0,1,0,..."""

    size: tuple[int, int]  # (height, width)
    counts: list[int]

    @classmethod
    def encode(cls, mask: np.ndarray) -> MaskRLE:
        flat = np.asarray(mask, dtype=bool).ravel()
        change = np.flatnonzero(flat[1:] != flat[:-1]) + 1
        bounds = np.concatenate([[0], change, [flat.size]])
        counts = np.diff(bounds).tolist()
        if flat.size and flat[0]:
            counts = [0, *counts]
        return cls(size=(int(mask.shape[0]), int(mask.shape[1])), counts=[int(c) for c in counts])

    def decode(self) -> np.ndarray:
        h, w = self.size
        values = np.zeros(len(self.counts), dtype=bool)
        values[1::2] = True
        flat = np.repeat(values, self.counts)
        if flat.size != h * w:
            raise ValueError(f"RLE counts sum to {flat.size}, expected {h}*{w}")
        return flat.reshape(h, w)

    @property
    def area(self) -> int:
        return int(sum(self.counts[1::2]))


class Detection(StateModel):
    frame_index: int
    target: str
    role: TargetRole
    phrase: str
    label: str
    score: Unit
    box: tuple[int, int, int, int]  # x0, y0, x1, y1 in color-image pixels, exclusive max
    mask: MaskRLE | None = None
    detector: str = ""
    instance_id: int | None = None  # provenance when the detector is annotation-backed


class DetectionRef(StateModel):
    frame_index: int
    phrase: str
    score: Unit
    instance_id: int | None = None


class Candidate(StateModel):
    key: str
    target: str
    role: TargetRole
    label: str
    centroid: Vec3
    bbox_min: Vec3
    bbox_max: Vec3
    n_points: int
    n_views: int
    score: Unit
    frame_indices: list[int] = Field(default_factory=list)
    representative_views: list[int] = Field(default_factory=list)
    phrases: list[str] = Field(default_factory=list)
    provenance: list[DetectionRef] = Field(default_factory=list)
    loop_index: int = 0
    # label -> summed best score per view that reported it (finder.perceive.votes); label is the top
    label_votes: dict[str, float] = Field(default_factory=dict)
    # the searched views that show the candidate's place, those that detected it included
    # (finder.perceive.sightings); 0: not measured. n_views / n_sightings is the view agreement
    n_sightings: int = 0

    @property
    def extent(self) -> tuple[float, float, float]:
        return tuple(b - a for a, b in zip(self.bbox_min, self.bbox_max))  # type: ignore[return-value]


# ---------------------------------------------------------------- evidence
class SupportRelationEvidence(StateModel):
    support_target: str
    relation: RelationType
    satisfied: bool | None  # the relation as stated (negation applied); None: evidence unavailable
    negated: bool = False
    distance: float | None = None
    support_candidate_key: str | None = None
    # detected: against this episode's support candidates; geometry: walls and rooms; recalled: against
    # the box an earlier episode measured (a resolved object); memory: a remembered point (a hint only)
    source: Literal["detected", "memory", "unavailable", "geometry", "recalled"] = "detected"
    metrics: dict[str, float] = Field(default_factory=dict)


class RankEvidence(StateModel):
    """Where a candidate stands in the plan's ranking among the target's candidates in scope."""

    quantity: RankQuantity
    value: float | None  # the measured quantity (None: not measurable, e.g. no reference seen)
    position: int | None = None  # 1-based, in the ranking's order; None when unranked
    n_ranked: int = 0  # candidates ranked (same category, in scope)
    # at the wanted position: the smallest gap to a neighbour; elsewhere: the gap to the wanted
    # candidate's value (relative for sizes, metres for distances and positions)
    margin: float | None = None
    # wanted position: a clear answer; elsewhere: clearly not the answer; None when nothing to compare
    decisive: bool | None = None
    reason: str = ""


class GroupEvidence(StateModel):
    """The candidate's group among the primary's candidates (``SearchPlan.group``): the same
    category's candidates chained to it within the plan's gap, itself included."""

    members: list[str] = Field(default_factory=list)  # candidate keys of its group, itself included
    size: int = 1
    # its group has the plan's size; None: no group of that size seen, so nothing is decided
    satisfied: bool | None = None
    reason: str = ""


class RoomBinding(StateModel):
    room: str | None = None
    floor: int | None = None
    in_hard_scope: bool | None = None
    in_soft_scope: bool | None = None


class EvidenceCard(StateModel):
    candidate_key: str
    label: str
    centroid: Vec3
    size: tuple[float, float, float]
    height: float  # bottom of the candidate above the floor, metres
    wall_distance: float | None = None
    color_name: str | None = None
    color_rgb: tuple[int, int, int] | None = None
    detection_score: Unit
    label_similarity: Unit = 0.0
    n_views: int = 0
    support_relations: list[SupportRelationEvidence] = Field(default_factory=list)
    room_binding: RoomBinding = Field(default_factory=RoomBinding)
    views: list[int] = Field(default_factory=list)
    rank_score: float = 0.0
    first_seen: float | None = None  # earliest / latest timestamp of a frame that detected the candidate
    last_seen: float | None = None
    # measured quantities: volume, height, top, bottom, length, footprint (metres, m^2, m^3)
    quantities: dict[str, float] = Field(default_factory=dict)
    ranking: RankEvidence | None = None  # set when the plan has a ranking
    group: GroupEvidence | None = None  # set when the plan has a group
    label_votes: dict[str, float] = Field(default_factory=dict)  # the candidate's (Candidate.label_votes)
    n_sightings: int = 0  # searched views that show its place (Candidate.n_sightings; 0: not measured)


class LandmarkEvidence(StateModel):
    """What the judge reads of a landmark candidate (``LoopContext.landmarks``)."""

    label: str
    label_votes: dict[str, float] = Field(default_factory=dict)
    n_views: int = 0


class LoopContext(StateModel):
    loop_index: int
    query: str
    primary: str
    cards: list[EvidenceCard] = Field(default_factory=list)
    support_detection_summary: dict[str, int] = Field(default_factory=dict)
    relation_summaries: list[str] = Field(default_factory=list)
    room_info: list[str] = Field(default_factory=list)
    # support target -> every frame searched for it so far (any phrase; set by the loop): a landmark
    # detected nowhere in a candidate's own searched views is not beside it (verify.facts.landmark_unseen)
    searched_views: dict[str, list[int]] = Field(default_factory=dict)
    # support candidate key -> its label votes and views (set by the loop): a deciding landmark
    # whose votes split may be its confusable category (verify.corroboration.landmark_doubt)
    landmarks: dict[str, LandmarkEvidence] = Field(default_factory=dict)


class SelectionPlan(StateModel):
    shortlist: list[str] = Field(default_factory=list)
    view_allocation: dict[str, list[int]] = Field(default_factory=dict)
    rationale: str = ""
    planner: str = ""


# ``finder.models.responses.VerificationOut`` derives from this: the same fields, bounded for a model.
class Verification(StateModel):
    """Factual verifier output for one candidate (paper's visual-verification prompt)."""

    candidate_key: str
    object_type_match: MatchLevel = "unclear"
    color_match: MatchLevel = "unclear"
    appears_against_wall: YesNoUnclear = "unclear"
    wall_contact_visibility: WallContact = "not_visible"
    image_context: ImageContext = "unclear"
    object_completeness: Completeness = "unclear"
    cited_images: list[int] = Field(default_factory=list)
    rationale: str = ""
    notes: str = ""


class SelectionResult(StateModel):
    selected: str | None = None
    verifications: list[Verification] = Field(default_factory=list)
    selector: str = ""


# ---------------------------------------------------------------- judge
class PhrasePolicy(StateModel):
    locked: bool = False
    primary_phrases: list[str] = Field(default_factory=list)
    support_phrases: dict[str, list[str]] = Field(default_factory=dict)


class NextLoopHints(StateModel):
    follow_up_candidates: list[str] = Field(default_factory=list)
    deprioritized_candidates: list[str] = Field(default_factory=list)
    explored_constraints: list[ExploredConstraint] = Field(default_factory=list)
    phrase_policy: PhrasePolicy = Field(default_factory=PhrasePolicy)
    preference: HintPreference = "none"
    suggested_rooms: list[str] = Field(default_factory=list)
    notes: list[str] = Field(default_factory=list)
    # support targets the judge asks the next loop to retarget (detected nowhere): the next
    # loop's judge reads it to ask for a retarget of each only once
    retarget_supports: list[str] = Field(default_factory=list)
    # confusable categories to detect under the primary's name next loop (TargetSpec.check_labels)
    check_labels: list[str] = Field(default_factory=list)
    # support name -> its confusable categories to detect under the support's name next loop (a
    # landmark that may be its confusable: its candidates' labels vote; verify.corroboration)
    landmark_checks: dict[str, list[str]] = Field(default_factory=dict)
    # the answer depends on instances not seen yet ("the lone toy" with two toys seen, each the
    # other's nearest; "one of the pair" with no pair seen): the next loop routes its scopes at
    # half the frame stride, so twice the fresh frames are looked at (``finder.plan.router``)
    survey: bool = False


class HintEffect(StateModel):
    """What one of the judge's hints changed in a loop (finder.plan.hints): set by the planner
    and the router (``Planner.hint_effects``, ``FrameRouter.hint_effects``)."""

    kind: HintKind
    text: Annotated[str, Field(min_length=1)]  # the trace's line, mostly "<kind>: <what changed>"


class JudgeDecision(StateModel):
    action: DecisionAction
    reason: Annotated[str, Field(min_length=1)]
    selected: str | None = None
    confidence: Unit = 0.0
    hints: NextLoopHints | None = None
    judge: str = ""
    # "clarify": the tied candidates' keys the question offers, in the order it names them
    options: list[str] = Field(default_factory=list)
    # "clarify": the tied candidates beyond those the question names (a free answer may mean one)
    unlisted: list[str] = Field(default_factory=list)

    @model_validator(mode="after")
    def _accept_needs_selection(self) -> JudgeDecision:
        if self.action == "accept" and not self.selected:
            raise ValueError("selected: an accept decision must name the selected candidate")
        if self.action == "clarify" and len(self.options) < 2:
            raise ValueError("options: a clarify decision must offer at least two candidates")
        return self


# ---------------------------------------------------------------- loop bookkeeping
class LoopSnapshot(StateModel):
    """Everything one loop produced, JSON-serialisable, for stage-by-stage inspection."""

    loop_index: int
    plan: SearchPlan
    routed_frames: list[int] = Field(default_factory=list)
    support_frames: dict[str, list[int]] = Field(default_factory=dict)
    detection_counts: dict[str, int] = Field(default_factory=dict)
    candidates: list[Candidate] = Field(default_factory=list)
    context: LoopContext | None = None
    selection_plan: SelectionPlan | None = None
    selection: SelectionResult | None = None
    decision: JudgeDecision | None = None
    timings: dict[str, float] = Field(default_factory=dict)
    fallbacks: list[str] = Field(default_factory=list)
    stages: dict[str, str] = Field(default_factory=dict)
    warnings: list[str] = Field(default_factory=list)  # e.g. "frame 12 skipped: unreadable color file (...)"
    # what the previous loop's hints changed in this loop, "<hint kind>: <change>" (finder.plan.hints)
    hint_effects: list[str] = Field(default_factory=list)
    hint_kinds: list[HintKind] = Field(default_factory=list)  # the kind of each hint_effects line, in order


class LoopState(StateModel):
    """What carries across loops: seen candidates, judge notes, next-loop hints."""

    request: FinderRequest
    loop_index: int = 0
    seen_candidates: dict[str, Candidate] = Field(default_factory=dict)
    judge_notes: list[str] = Field(default_factory=list)
    hints: NextLoopHints | None = None
    explored_frames: list[int] = Field(default_factory=list)
    best_history: list[str | None] = Field(default_factory=list)
    previous_plan: SearchPlan | None = None
    # the last loop's detections per target name (``LoopSnapshot.detection_counts``)
    previous_detections: dict[str, int] = Field(default_factory=dict)


class ClarifyOption(StateModel):
    """One answer a "needs_clarification" result offers (``finder.evidence.describe`` words it)."""

    number: Annotated[int, Field(ge=1)]  # what the person answers with ("1")
    description: Annotated[str, Field(min_length=1)]  # "the white chair by the desk"
    candidate_key: str
    label: str
    position: Vec3
    views: list[int] = Field(default_factory=list)
    # the description, read back alone by Finder's reader over the options' candidates, selects
    # this candidate and no other; False: nothing measured tells it apart (the position does)
    distinct: bool = True


class SeenUntil(StateModel):
    """What a query on a live scene (``finder.scene.live``) saw: the frames arrived when it started."""

    frame: int  # the last frame's index
    timestamp: float | None = None  # and its time (s), when the frames have times
    frames: int  # how many frames it searched among


class FinderResult(StateModel):
    status: Literal["found", "not_found", "error", "needs_clarification"]
    query: str
    reason: str
    centroid: Vec3 | None = None
    bbox_min: Vec3 | None = None
    bbox_max: Vec3 | None = None
    label: str | None = None
    candidate_key: str | None = None
    confidence: Unit = 0.0
    loops_used: int = 0
    views: list[int] = Field(default_factory=list)
    evidence: EvidenceCard | None = None
    first_seen: float | None = None  # timestamps (s) of the first / last frame that showed the answer
    last_seen: float | None = None
    seen_until: SeenUntil | None = None  # a live scene: the last frame the query saw (None: not live)
    trace: list[LoopSnapshot] = Field(default_factory=list)
    timings: dict[str, float] = Field(default_factory=dict)
    errors: list[str] = Field(default_factory=list)
    warnings: list[str] = Field(default_factory=list)  # every loop's warnings, in order
    # for status "error": "input" when the request does not fit the scene, "stage" when a stage failed
    error_kind: Literal["input", "stage"] | None = None
    fix: str | None = None  # how to fix it, when the error (or a not_found for "no object named") says
    # status "needs_clarification": one question and the candidates it offers (``finder.clarify``)
    question: str | None = None
    options: list[ClarifyOption] = Field(default_factory=list)


ALL_MODELS: tuple[type[StateModel], ...] = (
    FinderRequest,
    TargetSpec,
    SupportPolicy,
    SearchPlan,
    ScopePlan,
    Detection,
    Candidate,
    EvidenceCard,
    LoopContext,
    SelectionPlan,
    Verification,
    SelectionResult,
    JudgeDecision,
    NextLoopHints,
    LoopState,
    LoopSnapshot,
    ClarifyOption,
    FinderResult,
)


def json_schemas() -> dict[str, dict]:
    """JSON Schema of every state model, keyed by class name (for constrained LLM output)."""
    return {m.__name__: m.model_json_schema() for m in ALL_MODELS}
