"""The model-facing response schemas of the four model-backed stages.

A model answers one of these (its JSON Schema is sent with the request); the stage
then validates the answer with the same class and converts it into the typed state
(``finder.state``), adding what code knows for certain. They hold only what the model
decides: roles, explored regions, locked phrases and hard constraints are code's. All
forbid unknown fields; strings are clipped and unit values clamped (``schemas``) because
grammar-constrained decoders enforce neither.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import ConfigDict, Field

from finder.models.schemas import Clip, ResponseModel, Unit01
from finder.state import (
    ExecutionMode,
    HintPreference,
    JudgeAction,
    RankForm,
    RankQuantity,
    RelationType,
    ScopeKind,
    SemanticType,
    TargetUsage,
    Verification,
)

Phrases = Annotated[list[Annotated[str, Clip(40, 1)]], Field(min_length=2, max_length=2)]
Keys = Annotated[list[Annotated[str, Clip(60)]], Field(max_length=8)]


# ---------------------------------------------------------------- request planner ("planner"/"llm")
class AttributesOut(ResponseModel):
    color: Annotated[str, Clip(30)] | None = None
    not_color: Annotated[str, Clip(30)] | None = None  # "the mug that isn't white"
    size: Annotated[str, Clip(30)] | None = None
    material: Annotated[str, Clip(30)] | None = None
    other: Annotated[list[Annotated[str, Clip(30)]], Field(max_length=3)] = []


class RelationOut(ResponseModel):
    type: RelationType
    reference: Annotated[str, Clip(60)] | None = None
    negated: bool = False
    count: Annotated[int, Field(ge=1, le=20)] | None = None
    of: Annotated[str, Clip(60)] | None = None  # a relative clause on this landmark (RelationSpec.of)
    either: Annotated[str, Clip(60)] | None = None  # the landmark this one is an alternative to (RelationSpec.either)


class RankingOut(ResponseModel):
    form: RankForm
    quantity: RankQuantity
    order: Literal["max", "min"]
    reference: Annotated[str, Clip(60)] | None = None
    index: Annotated[int, Field(ge=1, le=10)] = 1
    group: Annotated[int, Field(ge=2, le=10)] | None = None
    word: Annotated[str, Clip(40)] = ""


class GroupOut(ResponseModel):
    """``finder.state.GroupSpec``: "one of the twin lamps" -> {"kind": "pair", "size": 2}."""

    kind: Literal["pair", "group", "only"]
    size: Annotated[int, Field(ge=2, le=20)] | None = None
    strict: bool = True
    word: Annotated[str, Clip(40)] = ""


class PrimaryOut(ResponseModel):
    name: Annotated[str, Clip(60, 1)]
    phrases: Phrases
    attributes: AttributesOut = Field(default_factory=AttributesOut)
    relation: RelationOut | None = None
    any_of: Annotated[list[Annotated[str, Clip(60, 1)]], Field(max_length=3)] = []  # a choice's other objects


class PolicyOut(ResponseModel):
    semantic_type: SemanticType
    execution_mode: ExecutionMode
    expected_value: Unit01


class SupportOut(ResponseModel):
    name: Annotated[str, Clip(60, 1)]
    phrases: Phrases
    usage: TargetUsage = "detect"
    relation: RelationOut | None = None
    support_policy: PolicyOut


class ScopeOut(ResponseModel):
    kind: ScopeKind
    name: Annotated[str, Clip(60, 1)]
    weight: Unit01 = 1.0
    reason: Annotated[str, Clip(80)] = ""


class BudgetOut(ResponseModel):
    scope: Annotated[str, Clip(70, 1)]
    frames: Annotated[int, Field(ge=0)]


class ScopePlanOut(ResponseModel):
    hard_scopes: Annotated[list[ScopeOut], Field(max_length=3)] = []
    soft_scopes: Annotated[list[ScopeOut], Field(max_length=3)] = []
    frame_budgets: Annotated[list[BudgetOut], Field(max_length=6)] = []
    global_reserve: Annotated[int, Field(ge=0)] = 0


class PlannerResponse(ResponseModel):
    primary: PrimaryOut
    supports: Annotated[list[SupportOut], Field(max_length=3)] = []
    evidence_goals: Annotated[list[Annotated[str, Clip(80)]], Field(max_length=4)] = []
    scope_plan: ScopePlanOut | None = None
    ranking: RankingOut | None = None
    group: GroupOut | None = None
    notes: Annotated[str, Clip(200)] = ""


# ---------------------------------------------------------------- visual verifier ("selector"/"vlm")
class VerificationOut(ResponseModel, Verification):
    # The state's Verification (its ten fields, their order, the verdict literals and their
    # defaults) with bounds on what a model writes: key and texts clipped, cited images capped.
    # No docstring: it would become the schema's description. Configuration as every response
    # model (unknown fields forbidden, no assignment validation).
    model_config = ConfigDict(extra="forbid", validate_assignment=False)

    candidate_key: Annotated[str, Clip(60, 1)]
    cited_images: Annotated[list[int], Field(max_length=24)] = []
    rationale: Annotated[str, Clip(300)] = ""
    notes: Annotated[str, Clip(200)] = ""


class VerifierResponse(ResponseModel):
    verifications: Annotated[list[VerificationOut], Field(max_length=8)]
    selected: Annotated[str, Clip(60)] | None = None


# ---------------------------------------------------------------- loop judge ("judge"/"llm")
class HintsOut(ResponseModel):
    follow_up_candidates: Keys = []
    deprioritized_candidates: Keys = []
    explored_candidates: Keys = []
    lock_phrases: bool = False
    preference: HintPreference = "none"
    suggested_rooms: Annotated[list[Annotated[str, Clip(60)]], Field(max_length=3)] = []
    notes: Annotated[list[Annotated[str, Clip(120)]], Field(max_length=3)] = []


class JudgeResponse(ResponseModel):
    action: JudgeAction
    reason: Annotated[str, Clip(300, 1)]
    selected: Annotated[str, Clip(60)] | None = None
    confidence: Unit01 = 0.5
    hints: HintsOut | None = None


# ---------------------------------------------------------------- LLM selection planner ("selection_planner"/"llm")
class ViewsOut(ResponseModel):
    candidate: Annotated[str, Clip(60, 1)]
    frames: Annotated[list[int], Field(max_length=8)] = []


class SelectionPlanResponse(ResponseModel):
    shortlist: Annotated[list[Annotated[str, Clip(60)]], Field(max_length=8)]
    views: Annotated[list[ViewsOut], Field(max_length=8)] = []
    rationale: Annotated[str, Clip(300)] = ""
