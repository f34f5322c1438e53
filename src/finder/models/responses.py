"""The model-facing response schemas of the four model-backed stages.

A model answers one of these (its JSON Schema is sent with the request); the stage
then validates the answer with the same class and converts it into the typed state
(``finder.state``), adding what code knows for certain. They hold only what the model
decides: roles, explored regions, locked phrases and hard constraints are code's. All
forbid unknown fields; strings are clipped and unit values clamped (``schemas``) because
grammar-constrained decoders enforce neither.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import Field

from finder.models.schemas import ResponseModel, Short, Unit01
from finder.state import (
    Completeness, ExecutionMode, HintPreference, ImageContext, JudgeAction, MatchLevel, RelationType, ScopeKind,
    SemanticType, TargetUsage, WallContact, YesNoUnclear,
)

Phrases = Annotated[list[Short(40, 1)], Field(min_length=2, max_length=2)]
Keys = Annotated[list[Short(60)], Field(max_length=8)]


# ---------------------------------------------------------------- request planner ("planner"/"llm")
class AttributesOut(ResponseModel):
    color: Short(30) | None = None
    size: Short(30) | None = None
    material: Short(30) | None = None
    other: Annotated[list[Short(30)], Field(max_length=3)] = []


class RelationOut(ResponseModel):
    type: RelationType
    reference: Short(60) | None = None


class PrimaryOut(ResponseModel):
    name: Short(60, 1)
    phrases: Phrases
    attributes: AttributesOut = Field(default_factory=AttributesOut)
    relation: RelationOut | None = None


class PolicyOut(ResponseModel):
    semantic_type: SemanticType
    execution_mode: ExecutionMode
    expected_value: Unit01


class SupportOut(ResponseModel):
    name: Short(60, 1)
    phrases: Phrases
    usage: TargetUsage = "detect"
    relation: RelationOut | None = None
    support_policy: PolicyOut


class ScopeOut(ResponseModel):
    kind: ScopeKind
    name: Short(60, 1)
    weight: Unit01 = 1.0
    reason: Short(80) = ""


class BudgetOut(ResponseModel):
    scope: Short(70, 1)
    frames: Annotated[int, Field(ge=0)]


class ScopePlanOut(ResponseModel):
    hard_scopes: Annotated[list[ScopeOut], Field(max_length=3)] = []
    soft_scopes: Annotated[list[ScopeOut], Field(max_length=3)] = []
    frame_budgets: Annotated[list[BudgetOut], Field(max_length=6)] = []
    global_reserve: Annotated[int, Field(ge=0)] = 0


class PlannerResponse(ResponseModel):
    primary: PrimaryOut
    supports: Annotated[list[SupportOut], Field(max_length=3)] = []
    evidence_goals: Annotated[list[Short(80)], Field(max_length=4)] = []
    scope_plan: ScopePlanOut | None = None
    notes: Short(200) = ""


# ---------------------------------------------------------------- visual verifier ("selector"/"vlm")
class VerificationOut(ResponseModel):
    candidate_key: Short(60, 1)
    object_type_match: MatchLevel = "unclear"
    color_match: MatchLevel = "unclear"
    appears_against_wall: YesNoUnclear = "unclear"
    wall_contact_visibility: WallContact = "not_visible"
    image_context: ImageContext = "unclear"
    object_completeness: Completeness = "unclear"
    cited_images: Annotated[list[int], Field(max_length=24)] = []
    rationale: Short(300) = ""
    notes: Short(200) = ""


class VerifierResponse(ResponseModel):
    verifications: Annotated[list[VerificationOut], Field(max_length=8)]
    selected: Short(60) | None = None


# ---------------------------------------------------------------- loop judge ("judge"/"llm")
class HintsOut(ResponseModel):
    follow_up_candidates: Keys = []
    deprioritized_candidates: Keys = []
    explored_candidates: Keys = []
    lock_phrases: bool = False
    preference: HintPreference = "none"
    suggested_rooms: Annotated[list[Short(60)], Field(max_length=3)] = []
    notes: Annotated[list[Short(120)], Field(max_length=3)] = []


class JudgeResponse(ResponseModel):
    action: JudgeAction
    reason: Short(300, 1)
    selected: Short(60) | None = None
    confidence: Unit01 = 0.5
    hints: HintsOut | None = None


# ---------------------------------------------------------------- LLM selection planner ("selection_planner"/"llm")
class ViewsOut(ResponseModel):
    candidate: Short(60, 1)
    frames: Annotated[list[int], Field(max_length=8)] = []


class SelectionPlanResponse(ResponseModel):
    shortlist: Annotated[list[Short(60)], Field(max_length=8)]
    views: Annotated[list[ViewsOut], Field(max_length=8)] = []
    rationale: Short(300) = ""
