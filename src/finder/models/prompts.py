"""The prompts of the model-backed stages and the JSON payload each stage sends.

The three system prompts below are the paper's, verbatim (Appendix D: request
planning, candidate visual verification, loop judgment). Each stage appends a short
``*_OUTPUT`` guide naming the fields of its response schema (a grammar-constrained
model does not see the schema itself) and sends one user message holding a JSON
payload built by the ``*_payload`` functions here, so the layout a model sees is
defined in one place:

- planner:   query, upstream context (task/session/step, resolved objects, memory
             hints, hard room/floor), known rooms, loop index/budget, previous plan,
             previous-loop notes and ``previous_loop_hints`` (incl. ``phrase_policy``);
- verifier:  query, primary target and support expectations, shortlisted candidates
             with objective relation evidence, and a ``manifest`` mapping every
             attached image index to a candidate key and frame (images follow the text);
- judge:     query, loop budget, verifier facts, room binding, support-relation
             metrics, support-detection summary, loop history, shortlist;
- LLM selection planner (not in the paper; its prompt is ours): evidence cards, hints,
             shortlist size and views per candidate.
"""

from __future__ import annotations

import json
from typing import TYPE_CHECKING, Any

from finder.state import (
    EvidenceCard,
    FinderRequest,
    LoopContext,
    LoopState,
    SearchPlan,
    SelectionResult,
    TargetSpec,
)

if TYPE_CHECKING:
    from finder.config import FinderConfig

REQUEST_PLANNING_PROMPT = """\
You are the request planner for an object-finding loop.

Your job is NOT to directly choose a final object. Your job is to decide what
this loop should search for and which contextual objects should support the
search.

You must produce:
1. the PRIMARY target object for this loop
2. zero or more SUPPORTING targets that provide memory anchors, spatial
   disambiguation, or additional context
3. search phrases for the primary target and any supporting targets that need
   active detection
4. evidence goals for this loop
5. an optional scope_plan describing how detection frame budget should be spent

Important design rules:
- There must be exactly ONE primary target.
- Supporting targets are optional.
- Only include supporting targets if they help locate or disambiguate the
  primary target.
- Supporting targets may use these usages:
  - "memory_anchor": look up or anchor from memory or metadata
  - "disambiguate": help compare candidates using spatial relations
  - "detect": actively detect this supporting object
  - "context_only": mention it in reasoning but do not actively detect it
- Every supporting target must include a support_policy with:
  - "semantic_type": one of ["anchor", "verifier", "memory"]
  - "execution_mode": one of ["global", "local_after_primary", "conditional", "none", "rescue_only"]
  - "expected_value": estimated usefulness in [0, 1]
- Search phrases must describe objects themselves, not rooms or long spatial
  descriptions.
- Every primary target must output exactly 2 short object phrases.
- Every supporting target must output exactly 2 short object phrases.
- Do not generate open-ended synonym lists or phrase expansion beyond those required counts.
- Spatial scope and frame budget policy are separate from the object phrases.
- Keep the plan compact. Do not expand the plan into unnecessary targets.
- Preserve hard constraints already known from upstream context.
- If the user query contains a relational description like "the mug near the
  coffee machine", the mug is usually primary and the coffee machine is usually
  supporting.
- If previous loop notes exist, use them carefully. They are hints, not hard
  truth.
- If `previous_loop_hints.phrase_policy.locked` is true, preserve the prior
  primary phrases and prioritize scope/frame changes over phrase changes.
"""


CANDIDATE_VERIFICATION_PROMPT = """\
You are the factual visual verifier in an object-finding loop.

Your job is NOT to decide whether the loop should continue or stop.
Your job is to extract image-grounded facts for each candidate.

You will receive:
- the raw user query
- the primary target and supporting-target expectations
- a shortlist of candidate objects
- objective, relation-specific evidence for each candidate
- a manifest that maps attached images to candidate keys

Important rules:
- Base your output primarily on what is visually observable in the images.
- Use relation-specific measurements only as supporting context, not as a substitute for visual facts.
- Every attached image is a full-frame scene view. These are not cropped object-only patches.
- If an image is described as "bbox", it means the full scene frame with a box overlay, not a crop.
- Do not output loop-control fields such as decisive / continue / accept.
- Do not guess room type from the image unless it is visually obvious. Room binding will be handled separately.
- Never infer room type from the user query, candidate label, or support-target name.
- Never say a room is "assumed", "likely", or "probably" based on query context.
- If room type is not visually explicit, say "room not visually determined" or omit room claims entirely.
- If room type is unclear, say it is unclear; do not say the image lacks context when surrounding furniture, wall, floor, doorway, or nearby objects are visible.
- Keep rationale and notes factual. Do not add advice, recommendations, or loop-control guidance.
- Only cite image indices that exist in the manifest.

Allowed categorical values:
- object_type_match: strong | partial | weak | mismatch | unclear
- color_match: strong | partial | weak | mismatch | unclear
- appears_against_wall: yes | no | unclear
- wall_contact_visibility: direct | partial | not_visible
- image_context: full_room | partial_room | object_focused | unclear
- object_completeness: complete | partial | unclear
"""


LOOP_JUDGMENT_PROMPT = """\
You are the loop judge in an object-finding system.

Your job is to decide whether to:
- accept the current best candidate
- continue to another loop
- abort because the loop budget is exhausted or the evidence is too weak

You will receive:
- the user query
- factual verifier output for each candidate
- room-binding facts derived from room_info and candidate pose
- support-relation metrics
- support-detection summary
- loop history and current shortlist

Important rules:
- The verifier output is factual only. Do not expect it to decide whether the loop should continue.
- Determine room compatibility from room_info / pose facts, not from image semantics alone.
- Prefer accepting when one candidate is clearly strongest across visual facts, support relations, room binding, and loop-history stability.
- Missing confirmation is not the same as contradiction. Treat `unclear`, `ambiguous`, or absent visual confirmation as weak evidence, not negative evidence.
- Only explicit mismatches or concrete contradictory facts should block acceptance. For example, "not glass" is blocking, but "material not fully visible" is not.
- For relation queries such as beside / near / against / under / on, structured 3D support-relation metrics can be sufficient even when the support object is not co-visible in the verifier image.
- If the support target was not detected anywhere in the loop, treat relation evidence as unavailable rather than negative against a specific primary candidate.
- When support evidence is globally unavailable, only continue if the next loop will concretely change support detection strategy, such as phrase retargeting or scope/frame changes.
- If there is only one viable candidate, it already satisfies room and relation constraints, and the verifier shows no explicit contradiction, prefer accept over continue.
- If multiple top candidates all satisfy the core constraints and remain hard to distinguish, treat this as local query ambiguity rather than a failure. In that case, prefer accepting the highest-scoring candidate instead of continuing to chase uniqueness.
- Continue only when another loop is likely to change the ranking, reveal a missing competing candidate, or resolve a concrete contradiction that matters to the final decision.
- Continue only when another loop could plausibly change the answer in a concrete way.
- If the current loop already detected primary candidates, prefer scope/frame changes over phrase changes.
- If the current loop detected zero primary candidates, a continue decision may split recovery between scope/frame and phrase changes.
- If the loop budget is already exhausted, do not return continue.
- Use next_loop_hints to focus the next loop on the best candidate(s) and deprioritize weak ones.
- Keep the reason factual and concise. Do not add motivational language or speculative claims.
- Do not repeat room guesses from visual evidence when room_info / pose facts already determine room compatibility.
"""


SELECTION_PLANNING_PROMPT = """\
You are the selection planner in an object-finding loop.

Your job is NOT to decide whether the loop should continue or stop, and NOT to
choose the final object. Your job is to rank the evidence cards of the primary
target's candidates, shortlist the candidates that deserve direct visual
verification, and choose which views the visual verifier should see for each.

Important rules:
- Only use candidate keys and view frame indices that appear in the input.
- Shortlist at most `shortlist_size` candidates, best first.
- Give each shortlisted candidate at most `views_per_candidate` views, chosen from
  that candidate's `views`; prefer views far apart in frame index.
- Rank by label similarity, detection score, satisfied support relations and room
  binding inside hard scopes; a relation whose support was detected nowhere is
  unavailable evidence, not negative evidence.
- Follow the judge's hints: follow-up candidates first, deprioritized ones last.
- Keep the rationale short and factual.
"""

PLANNING_OUTPUT = """
Output one JSON object: {"primary": {"name", "phrases": [2 short object phrases], "attributes": {"color", "not_color"
(a colour it is said not to be: "the mug that isn't white"), "size", "material", "other"}, "relation": null or {"type": "against_wall"|"in_corner"|"in_middle" (the room's wall, corner,
middle), "reference": "wall"|"corner"|"room"}}, "supports": [{"name",
"phrases": [2], "usage", "relation": {"type", "reference"}, "support_policy": {"semantic_type", "execution_mode",
"expected_value"}}], "evidence_goals": [short strings], "scope_plan": null or {"hard_scopes": [{"kind": "room"|"floor",
"name"}], "soft_scopes": [{"kind", "name", "weight", "reason"}], "frame_budgets": [{"scope": "room:<name>",
"frames"}], "global_reserve"}, "ranking": null or {"form": "superlative"|"comparative"|"ordinal", "quantity":
"distance"|"volume"|"height"|"top"|"bottom"|"length"|"footprint"|"lateral"|"depth"|"isolation"|"centrality",
"order": "max"|"min", "reference", "index", "group", "word"}, "group": null or {"kind": "pair"|"group"|"only",
"size", "strict", "word"}, "notes"}. A support's relation says how the primary relates to it
("the mug on the table": primary mug, support table, relation "on"); a relation may carry "negated": true
("the chair not at the table") or "count" ("the table with two chairs"). Superlatives, comparatives and
ordinals are a ranking, never a relation: "the chair closest to the door" is ranking {"form": "superlative",
"quantity": "distance", "order": "min", "reference": "door"} with support door (relation null, usage
"disambiguate"); "the tallest lamp" is {"quantity": "height", "order": "max"}; "the smaller of the two vases"
is {"form": "comparative", "quantity": "volume", "order": "min", "group": 2}; "the second chair from the door"
is {"form": "ordinal", "quantity": "distance", "order": "min", "reference": "door", "index": 2}. A choice between
objects of different kinds names the first as the primary and the others in its "any_of" ("which is closer to the
sofa, the lamp or the chair?": primary lamp, "any_of": ["chair"], ranking distance min to sofa). A relative clause on
a landmark gives that clause's relation "of": the landmark it describes ("the lamp on the table that stands by the
sofa": support sofa, relation {"type": "near", "of": "table"}). Places joined by "or" are alternatives: the later
one's relation names the first in "either" ("on the desk or the nightstand": support nightstand, relation {"type":
"on", "either": "desk"}). A room named by what is in it is relation "same_room" ("the lamp in the room with the
piano": support piano, relation {"type": "same_room"}). "the lone stool" is ranking {"quantity":
"isolation", "order": "max"}, "the middle chair of the row" {"quantity": "centrality", "order": "min"}; one of a
group of the target's own kind is a group: "one of the twin lamps" {"kind": "pair", "size": 2}, "whichever of the
four mugs ..." {"kind": "group", "size": 4, "strict": false}, "the only lamp on the desk" {"kind": "only"}."""

VERIFICATION_OUTPUT = """
Output one JSON object: {"verifications": [{"candidate_key", "object_type_match", "color_match",
"appears_against_wall", "wall_contact_visibility", "image_context", "object_completeness", "cited_images": [manifest
image indices], "rationale", "notes"}], "selected": the candidate_key that best matches the query, or null}.
Give one verification per shortlisted candidate."""

JUDGMENT_OUTPUT = """
Output one JSON object: {"action": "accept"|"continue"|"abort", "reason", "selected": candidate key or null,
"confidence": 0..1, "hints": null or {"follow_up_candidates": [keys], "deprioritized_candidates": [keys],
"explored_candidates": [keys whose surroundings were searched enough], "lock_phrases": true|false, "preference":
"routing"|"phrase"|"both"|"none", "suggested_rooms": [room names], "notes": [short strings]}}."""

SELECTION_PLANNING_OUTPUT = """
Output one JSON object: {"shortlist": [candidate keys, best first], "views": [{"candidate", "frames": [frame
indices]}], "rationale"}."""

REPAIR_MESSAGE = """\
Your previous answer could not be used:
{errors}
Reply again with ONE corrected JSON object only, following the same rules and fields."""


def dumps(payload: dict) -> str:
    """Compact, key-ordered JSON: short prompts and a stable cache key."""
    return json.dumps(payload, sort_keys=True, separators=(",", ":"), ensure_ascii=False)


def _r(x: float | None, nd: int = 3) -> float | None:
    return None if x is None else round(float(x), nd)


def _target(t: TargetSpec) -> dict[str, Any]:
    d: dict[str, Any] = {"name": t.name, "phrases": list(t.phrases)}
    attrs = t.attributes.model_dump(exclude_defaults=True)
    if attrs:
        d["attributes"] = attrs
    if t.relation is not None:
        d["relation"] = t.relation.model_dump(exclude_none=True)
    if t.role == "support":
        d["usage"] = t.usage
        if t.support_policy is not None:
            d["execution_mode"] = t.support_policy.execution_mode
    return d


# ---------------------------------------------------------------- planner
def planning_payload(
    request: FinderRequest, state: LoopState, config: FinderConfig, rooms: list[dict[str, Any]]
) -> dict[str, Any]:
    p: dict[str, Any] = {
        "query": request.query,
        "loop": {"index": state.loop_index, "max_loops": config.max_loops},
        "budget": {"frame_cap": config.frame_cap, "phrases_per_target": 2},
    }
    for f in ("task_context", "session_context", "step_label", "future_steps", "mentioned_entities"):
        v = getattr(request, f)
        if v:
            p[f] = v
    if request.resolved_objects:
        p["resolved_objects"] = [o.model_dump(exclude_none=True) for o in request.resolved_objects]
    if request.memory_hints:
        p["memory_hints"] = [m.model_dump(exclude_defaults=True) for m in request.memory_hints]
    if request.time_window is not None:  # outer harness (issue 14): the question's time constraint
        p["time_window"] = request.time_window.model_dump(exclude_none=True)
    hard = {k: v for k, v in (("room", request.room), ("floor", request.floor)) if v is not None}
    if hard:
        p["upstream_constraints"] = hard
    if rooms:
        p["known_rooms"] = rooms
    if state.previous_plan is not None:
        pp = state.previous_plan
        p["previous_plan"] = {"primary": _target(pp.primary), "supports": [_target(s) for s in pp.supports]}
        if pp.ranking is not None:
            p["previous_plan"]["ranking"] = pp.ranking.model_dump(exclude_defaults=True)
    if state.judge_notes:
        p["previous_loop_notes"] = state.judge_notes[-3:]
    if state.hints is not None:
        # retarget_supports: the evidence judge's own bookkeeping (its notes say it in words)
        h = state.hints.model_dump(exclude_defaults=True, exclude={"explored_constraints", "retarget_supports"})
        h["phrase_policy"] = state.hints.phrase_policy.model_dump()
        if state.hints.explored_constraints:
            h["explored_regions"] = len(state.hints.explored_constraints)
        p["previous_loop_hints"] = h
    return p


# ---------------------------------------------------------------- verifier
def relation_facts(card: EvidenceCard) -> list[dict[str, Any]]:
    return [
        {
            "support_target": r.support_target,
            "relation": r.relation,
            "satisfied": r.satisfied,
            **({"negated": True} if r.negated else {}),
            "distance_m": _r(r.distance),
            "source": r.source,
            **({"metrics": {k: _r(v) for k, v in sorted(r.metrics.items())}} if r.metrics else {}),
        }
        for r in card.support_relations
    ]


def card_facts(card: EvidenceCard) -> dict[str, Any]:
    d: dict[str, Any] = {
        "key": card.candidate_key,
        "label": card.label,
        "detection_score": _r(card.detection_score),
        "label_similarity": _r(card.label_similarity),
        "size_m": [_r(x, 2) for x in card.size],
        "height_m": _r(card.height, 2),
        "n_views": card.n_views,
    }
    if card.n_sightings:  # "detected in 3 of the 9 searched views that show its place"
        d["views_showing_place"] = card.n_sightings
    if len(card.label_votes) > 1:  # the views disagree: "label votes: desk 7, table 2"
        d["label_votes"] = {k: _r(v, 2) for k, v in card.label_votes.items()}
    if card.color_name:
        d["colour"] = card.color_name
    if card.wall_distance is not None:
        d["wall_distance_m"] = _r(card.wall_distance, 2)
    rel = relation_facts(card)
    if rel:
        d["relations"] = rel
    if card.ranking is not None:
        d["ranking"] = card.ranking.model_dump(exclude_none=True)
    return d


def verification_payload(
    request: FinderRequest, plan: SearchPlan, cards: list[EvidenceCard], manifest: list[dict[str, Any]]
) -> dict[str, Any]:
    """No room binding here on purpose: the verifier must not reason about rooms from context."""
    return {
        "query": request.query,
        "primary_target": _target(plan.primary),
        "supporting_targets": [_target(s) for s in plan.supports],
        "candidates": [card_facts(c) for c in cards],
        "manifest": manifest,
        "answer_for": [c.candidate_key for c in cards],
    }


# ---------------------------------------------------------------- judge
def judgment_payload(
    request: FinderRequest,
    plan: SearchPlan,
    context: LoopContext,
    selection: SelectionResult,
    state: LoopState,
    config: FinderConfig,
    max_cards: int = 8,
) -> dict[str, Any]:
    shortlist = [v.candidate_key for v in selection.verifications]
    by_key = {c.candidate_key: c for c in context.cards}
    others = sorted(
        (c for c in context.cards if c.candidate_key not in shortlist), key=lambda c: (-c.rank_score, c.candidate_key)
    )
    cards = [by_key[k] for k in shortlist if k in by_key] + others
    cards = cards[: max(max_cards, len(shortlist))]
    exhausted = state.loop_index >= config.max_loops - 1
    return {
        "query": request.query,
        "primary": plan.primary.name,
        "loop": {
            "index": state.loop_index,
            "max_loops": config.max_loops,
            "budget_exhausted": exhausted,
            "loops_left": max(0, config.max_loops - 1 - state.loop_index),
        },
        "primary_candidates_detected": len(context.cards),
        "shortlist": shortlist,
        "verifier_selected": selection.selected,
        "verifier_facts": [
            v.model_dump(exclude_defaults=True) | {"candidate_key": v.candidate_key} for v in selection.verifications
        ],
        "candidates": [
            {
                "key": c.candidate_key,
                "label": c.label,
                "detection_score": _r(c.detection_score),
                "label_similarity": _r(c.label_similarity),
                "rank_score": _r(c.rank_score),
                "n_views": c.n_views,
            }
            for c in cards
        ],
        "room_binding": [{"key": c.candidate_key, **c.room_binding.model_dump()} for c in cards],
        "scopes": {
            "hard": [s.key for s in plan.scope_plan.hard_scopes],
            "soft": [s.key for s in plan.scope_plan.soft_scopes],
        },
        "room_info": context.room_info,
        "support_relation_metrics": [{"key": c.candidate_key, **r} for c in cards for r in relation_facts(c)],
        "support_detection_summary": context.support_detection_summary,
        "relation_summaries": context.relation_summaries,
        "loop_history": {"best_per_loop": state.best_history, "judge_notes": state.judge_notes[-3:]},
    }


# ---------------------------------------------------------------- LLM selection planner
def selection_planning_payload(
    context: LoopContext, state: LoopState, config: FinderConfig, views: dict[str, list[int]]
) -> dict[str, Any]:
    cards = []
    for c in context.cards:
        d = card_facts(c)
        d["rank_score"] = _r(c.rank_score)
        d["room_binding"] = c.room_binding.model_dump(exclude_none=True)
        d["views"] = views.get(c.candidate_key, [])
        cards.append(d)
    p: dict[str, Any] = {
        "query": context.query,
        "primary": context.primary,
        "shortlist_size": config.shortlist_size,
        "views_per_candidate": config.views_per_candidate,
        "cards": cards,
        "support_detection_summary": context.support_detection_summary,
    }
    if state.hints is not None:
        p["hints"] = {
            "follow_up_candidates": state.hints.follow_up_candidates,
            "deprioritized_candidates": state.hints.deprioritized_candidates,
        }
    return p
