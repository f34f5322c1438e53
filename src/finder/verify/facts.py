"""Shared, model-free evidence arithmetic of the selection-plan, select and judge stages.

The offline selector stands in for the paper's VLM verifier and the offline judge for
its LLM loop judge; both need the same reading of an ``EvidenceCard``: how strongly a
candidate matches (a score), and which facts *explicitly contradict* the query (the
only facts allowed to block acceptance, Appendix D "Loop-Judgment Prompt"). Keeping
that reading in one place makes the selector's choice and the judge's decision agree.
Colour matching (``colour_level``) is shared with evidence ranking and lives in
``finder.language.vocab``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from finder.evidence.cards import count_progress
from finder.evidence.chains import attachment_weight
from finder.evidence.groups import group_contradiction
from finder.evidence.ranking import wanted
from finder.language import vocab as V
from finder.language.kinds import general_kinds, kind_of
from finder.language.purpose import serves_loosely
from finder.state import (
    ContradictionKind,
    EvidenceCard,
    LoopContext,
    MatchLevel,
    SearchPlan,
    SupportRelationEvidence,
    Verification,
    WallContact,
    YesNoUnclear,
)

# ---------------------------------------------------------------- object type
# Thresholds on the card's label similarity (the detector label vs the primary's name,
# in [0, 1]). A verbatim label or phrase match is "strong" whatever the similarity says.
TYPE_STRONG, TYPE_PARTIAL, TYPE_WEAK = 0.8, 0.55, 0.3


def object_type_level(card: EvidenceCard, plan: SearchPlan) -> MatchLevel:
    names = {plan.primary.name.lower(), *(p.lower() for p in plan.primary.phrases), *plan.primary.any_of}
    label = card.label.strip().lower()
    if label in names:
        return "strong"
    s = card.label_similarity
    if s >= TYPE_STRONG:
        return "strong"
    # label "blue coffee mug" for target "mug": the label names the target word for word,
    # so it is never a mismatch (the reverse, "table" for "table lamp", proves nothing)
    words = set(label.split())
    if s >= TYPE_PARTIAL or any(set(n.split()) <= words for n in names):
        return "partial"
    if s >= TYPE_WEAK:
        return "weak"
    return "mismatch"


# ---------------------------------------------------------------- wall
WALL_DIRECT, WALL_PARTIAL = 0.10, 0.30  # metres from the candidate's box to the nearest wall


def wall_facts(wall_distance: float | None) -> tuple[YesNoUnclear, WallContact]:
    if wall_distance is None or not math.isfinite(wall_distance):
        return "unclear", "not_visible"
    if wall_distance <= WALL_DIRECT:
        return "yes", "direct"
    if wall_distance <= WALL_PARTIAL:
        return "yes", "partial"
    return "no", "not_visible"


def requires_wall(plan: SearchPlan) -> bool:
    rel = plan.primary.relation
    return rel is not None and rel.type == "against_wall" and not rel.negated


# ---------------------------------------------------------------- relations / room
def support_detected(context: LoopContext, target: str) -> bool:
    """False only when the loop's support summary says the target was detected nowhere."""
    return context.support_detection_summary.get(target, 1) > 0


def measured(rel: SupportRelationEvidence, context: LoopContext) -> bool:
    """Whether the relation was measured: against a detected support (or walls), or against the
    box of an object resolved earlier (``recalled``). A remembered point (``memory``) or unavailable
    evidence never counts: it is a hint, not a measurement."""
    if rel.source == "recalled":
        return True
    return rel.source in ("detected", "geometry") and support_detected(context, rel.support_target)


# relations whose landmark shares the target's views (it holds it, lies under it, stands at its side)
LOCAL_RELATIONS: frozenset[str] = frozenset({"on", "under", "beside", "next_to", "inside"})
UNSEEN_VIEWS = 3  # the candidate's own views searched for a landmark detected nowhere


def landmark_unseen(card: EvidenceCard, rel: SupportRelationEvidence, context: LoopContext) -> int:
    """How many of the candidate's own views were searched for the landmark of a local relation
    ("on", "beside", "next to", "under", "inside") that was detected nowhere, when at least
    ``UNSEEN_VIEWS`` were (else 0). Such a landmark is not at its side: the views that show the
    candidate show what holds it or stands beside it, and none of them showed one. A relation stated
    as not holding ("not on the table") is never read so."""
    if rel.satisfied is not None or rel.source != "unavailable" or rel.negated or rel.relation not in LOCAL_RELATIONS:
        return 0
    if context.support_detection_summary.get(rel.support_target) != 0:
        return 0
    n = len(set(card.views) & set(context.searched_views.get(rel.support_target, ())))
    return n if n >= UNSEEN_VIEWS else 0


def relation_violated(rel: SupportRelationEvidence, context: LoopContext, card: EvidenceCard | None = None) -> bool:
    """A *measured* violation: the support was measured and the geometry says no; or, given the
    ``card``, a local relation's landmark detected nowhere in its own searched views (``landmark_unseen``)."""
    if rel.satisfied is False and measured(rel, context):
        return True
    return card is not None and landmark_unseen(card, rel, context) > 0


BETWEEN_PENALTY = 0.2  # per metre a satisfied "between" lies off the line joining its landmarks


def relation_term(card: EvidenceCard, context: LoopContext) -> float:
    """Mean over the card's relations: +1 satisfied, -1 measured violated, 0 unavailable (a count
    not reached yet: 0.8 times the share seen, ``cards.count_progress``)."""
    vals = []
    for rel in card.support_relations:
        if relation_violated(rel, context, card):
            vals.append(-1.0)
        elif rel.satisfied is True and (rel.source == "recalled" or support_detected(context, rel.support_target)):
            between = rel.relation == "between" and not rel.negated  # the most central of several first
            held = attachment_weight(rel)  # an unmarked phrase borne out by its landmark's reading only: less
            vals.append(held - (BETWEEN_PENALTY * min(1.0, rel.distance or 0.0) if between else 0.0))
        else:
            vals.append(0.8 * count_progress(rel))
    return sum(vals) / len(vals) if vals else 0.0


def room_term(card: EvidenceCard) -> float:
    rb = card.room_binding
    if rb.in_hard_scope is False:
        return -1.0
    if rb.in_hard_scope is True:
        return 1.0
    return 0.5 if rb.in_soft_scope else 0.0


def core_constraints_ok(card: EvidenceCard, context: LoopContext) -> bool:
    """Room and relation constraints hold (globally unavailable support evidence is not negative)."""
    if card.room_binding.in_hard_scope is False:
        return False
    for rel in card.support_relations:
        if rel.satisfied is True and (rel.source == "recalled" or support_detected(context, rel.support_target)):
            continue
        if landmark_unseen(card, rel, context):
            return False
        if rel.source != "recalled" and (
            not support_detected(context, rel.support_target) or rel.source == "unavailable"
        ):
            continue
        return False
    return True


# ---------------------------------------------------------------- strength / contradictions
_TYPE_W = {"strong": 1.0, "partial": 0.6, "weak": 0.3, "unclear": 0.3, "mismatch": -1.0}
_COLOUR_W = {"strong": 1.0, "partial": 0.5, "weak": 0.2, "unclear": 0.2, "mismatch": -1.0}
_WALL_W = {"yes": 1.0, "unclear": 0.0, "no": -1.0}
_COMPLETE_W = {"complete": 1.0, "partial": 0.5, "unclear": 0.5}


def strength(card: EvidenceCard, ver: Verification, plan: SearchPlan, context: LoopContext) -> float:
    """The selector's and judge's score of one verified candidate (higher is better).

        0.30 type + 0.20 colour (only when the query names a colour) + 0.25 relations
        + 0.10 room + 0.15 detection score + 0.10 wall (only for "against the wall")
        + 0.05 completeness

    with type/colour strong 1, partial .6/.5, weak and unclear .3/.2, mismatch -1;
    relations as ``relation_term``; room as ``room_term``; wall yes 1 / unclear 0 / no -1.
    "unclear" scores low but positive: missing confirmation is weak, not negative.
    """
    s = 0.30 * _TYPE_W[ver.object_type_match] + 0.15 * card.detection_score
    if plan.primary.attributes.color or plan.primary.attributes.not_color:
        s += 0.20 * _COLOUR_W[ver.color_match]
    s += 0.25 * relation_term(card, context) + 0.10 * room_term(card)
    if requires_wall(plan):
        s += 0.10 * _WALL_W[ver.appears_against_wall]
    s += 0.05 * _COMPLETE_W[ver.object_completeness]
    if plan.ranking is not None:
        s += 0.30 * {True: 1.0, False: -1.0, None: 0.0}[wanted(plan.ranking, card.ranking)]
    return s


def ranking_contradiction(card: EvidenceCard, plan: SearchPlan) -> str | None:
    """A ranked candidate clearly not at the wanted position ("not the tallest: 2nd of 3")."""
    spec, ev = plan.ranking, card.ranking
    if spec is None or ev is None or ev.position is None or ev.position == spec.index or not ev.decisive:
        return None
    word = spec.word or f"{spec.order} {spec.quantity}"
    return f"not the '{word}' one: {ev.reason}"


def too_close_to_call(card: EvidenceCard, plan: SearchPlan) -> bool:
    """The wanted-position candidate's margin to a neighbour is below the ranking threshold."""
    ev = card.ranking
    return plan.ranking is not None and ev is not None and wanted(plan.ranking, ev) is True and ev.decisive is False


def wrong_category(label: str, plan: SearchPlan) -> str | None:
    """Why a candidate labelled ``label`` cannot be the answer: a known category other than the
    target's (a landmark's above all: "the vase closest to the sofa" must never answer the sofa).
    None when the label is the target's category, a more specific kind of it (``plan.kinds``:
    "coffee table" or "desk" for the target "table", "armchair" for "chair"), or either is not a
    known category."""
    have, want = V.canonical(label), V.canonical(plan.primary.name)
    if have is not None and want is None and general_kinds(plan.primary.name):  # "the appliance ..."
        return _not_of_kind(label, have, plan)
    if have is None or want is None or have == want:
        return None
    if kind_of(have, want):  # a coffee table is a table, an armchair a chair: more specific, not other
        return None
    for other in plan.primary.any_of:  # a choice's other object answers as well
        o = V.canonical(other)
        if o is not None and (have == o or kind_of(have, o)):
            return None
    if plan.primary.purpose and serves_loosely(plan.primary.purpose, have):  # a mug to drink tea out of
        return None
    if any(V.canonical(s.name) == have for s in plan.supports):
        return f"label '{label}' is the landmark '{have}', not the target '{want}'"
    return f"label '{label}' is a {have}, not the target '{want}'"


def _not_of_kind(label: str, have: str, plan: SearchPlan) -> str | None:
    """Why a candidate labelled ``label`` (category ``have``) cannot answer a target named by a
    general noun ("the appliance next to the fridge"): a landmark ("the fridge" is where it is,
    not what it is) or a category that is no kind of the noun; None for a kind of it."""
    name = plan.primary.name
    if any(V.canonical(s.name) == have for s in plan.supports):
        return f"label '{label}' is the landmark '{have}', not the target '{name}'"
    if have in general_kinds(name) or any(V.canonical(o) == have for o in plan.primary.any_of):
        return None
    return f"label '{label}' is a {have}, no kind of '{name}'"


class Contradiction(NamedTuple):
    """One explicit mismatch that blocks acceptance: its kind and a short factual phrase."""

    kind: ContradictionKind
    text: str


def find_contradictions(
    card: EvidenceCard, ver: Verification, plan: SearchPlan, context: LoopContext
) -> list[Contradiction]:
    """Explicit mismatches that block acceptance, in a fixed order of kinds."""
    out: list[Contradiction] = []
    wrong = wrong_category(card.label, plan)
    if wrong:
        out.append(Contradiction("category", wrong))
    elif ver.object_type_match == "mismatch":
        out.append(Contradiction("type", f"label '{card.label}' does not match '{plan.primary.name}'"))
    if ver.color_match == "mismatch" and plan.primary.attributes.color:
        out.append(Contradiction("colour", f"colour {card.color_name} is not {plan.primary.attributes.color}"))
    elif ver.color_match == "mismatch" and plan.primary.attributes.not_color:
        out.append(Contradiction("colour", f"colour {card.color_name}, which the query excludes"))
    for rel in card.support_relations:
        unseen = landmark_unseen(card, rel, context)
        if unseen:
            out.append(
                Contradiction("relation", f"no {rel.support_target} in the {unseen} views of it searched for one")
            )
        elif relation_violated(rel, context):
            d = f" ({rel.distance:.2f} m)" if rel.distance is not None else ""
            if rel.negated:
                out.append(
                    Contradiction("relation", f"{rel.relation} {rel.support_target}, which the query excludes{d}")
                )
            else:
                out.append(Contradiction("relation", f"not {rel.relation} {rel.support_target}{d}"))
    ranked = ranking_contradiction(card, plan)
    if ranked:
        out.append(Contradiction("ranking", ranked))
    outside = group_contradiction(plan.group, card.group)  # "one of the twin lamps": a lamp with no twin
    if outside:
        out.append(Contradiction("group", outside))
    if requires_wall(plan) and ver.appears_against_wall == "no":
        d = f"{card.wall_distance:.2f} m" if card.wall_distance is not None else "away"
        out.append(Contradiction("wall", f"not against the wall ({d} from the nearest wall)"))
    if card.room_binding.in_hard_scope is False:
        out.append(Contradiction("room", f"in room {card.room_binding.room or 'unknown'}, outside the requested scope"))
    return out


def contradictions(card: EvidenceCard, ver: Verification, plan: SearchPlan, context: LoopContext) -> list[str]:
    """Explicit mismatches that block acceptance, each a short factual phrase (the texts of
    ``find_contradictions``)."""
    return [c.text for c in find_contradictions(card, ver, plan, context)]
