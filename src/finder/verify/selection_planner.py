"""The typed selection planner: rank evidence cards, shortlist, allocate views (paper Sec. 3.3).

It is the "structured selection planner" of the paper's default configuration (the
"LLM Sel. Planner" ablation replaces it). Everything here is deterministic: the same
``LoopContext`` and ``LoopState`` give the same ``SelectionPlan``.

Ranking score of one card (documented so a trace can be re-derived by hand)::

    0.20 clip(rank_score, 0, 1)          the evidence builder's own ranking
  + 0.25 detection_score                 detector confidence
  + 0.25 label_similarity                detector label vs primary name
  + 0.20 relation term                   mean of +1 satisfied / -1 measured violated / 0 unavailable
  + 0.10 room term                       +1 in hard scope, -1 outside it, +0.5 soft scope
  + 0.15 if the judge asked to follow the candidate up (hints.follow_up_candidates)
  - 0.30 if the judge deprioritised it (hints.deprioritized_candidates)
  - 0.20 if it lies inside a point/region the judge marked explored (hints.explored_constraints)

Ties break by candidate key, so the order never depends on dict or set iteration.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from finder.config import StageOptions, configure
from finder.registry import register
from finder.stages import SelectionPlanner
from finder.state import EvidenceCard, ExploredConstraint, LoopContext, LoopState, SelectionPlan
from finder.verify.facts import relation_term, room_term

if TYPE_CHECKING:
    from finder.config import FinderConfig

W_RANK, W_DET, W_LABEL, W_REL, W_ROOM = 0.20, 0.25, 0.25, 0.20, 0.10
B_FOLLOW, P_DEPRIO, P_EXPLORED = 0.15, 0.30, 0.20


def _inside(card: EvidenceCard, c: ExploredConstraint) -> bool:
    """The card's centroid lies in an explored point/region (radius around ``center``)."""
    if c.kind not in ("point", "region") or c.center is None:
        return False
    return math.dist(card.centroid, c.center) <= c.radius


@register("selection_planner", "typed")
class TypedSelectionPlanner(SelectionPlanner):
    """Deterministic card ranking + top-k shortlist + diverse best-first view allocation.

    Options: ``min_frame_gap`` - two allocated views of one candidate should be at least
    this many frame indices apart (consecutive frames show nearly the same image, so the
    verifier learns little from the second); the gap is relaxed when too few views exist.
    """

    class Options(StageOptions):
        min_frame_gap: int = 5

    def __init__(self, config: TypedSelectionPlanner.Options | None = None, /, **options: Any):
        self.min_frame_gap = int(configure(TypedSelectionPlanner.Options, config, options).min_frame_gap)

    # ------------------------------------------------------------ scoring
    def score(self, card: EvidenceCard, context: LoopContext, state: LoopState) -> tuple[float, list[str]]:
        """The ranking score of ``card`` and the hint adjustments that applied (for the rationale)."""
        s = (
            W_RANK * min(1.0, max(0.0, card.rank_score))
            + W_DET * card.detection_score
            + W_LABEL * card.label_similarity
            + W_REL * relation_term(card, context)
            + W_ROOM * room_term(card)
        )
        notes: list[str] = []
        hints = state.hints
        if hints is not None:
            if card.candidate_key in hints.follow_up_candidates:
                s += B_FOLLOW
                notes.append("follow-up")
            if card.candidate_key in hints.deprioritized_candidates:
                s -= P_DEPRIO
                notes.append("deprioritised")
            if any(_inside(card, c) for c in hints.explored_constraints):
                s -= P_EXPLORED
                notes.append("in explored region")
        return s, notes

    # ------------------------------------------------------------ views
    def allocate_views(self, card: EvidenceCard, state: LoopState, k: int) -> list[int]:
        """Up to ``k`` frames, best first, spread at least ``min_frame_gap`` apart when possible.

        Source order is the evidence card's views (the builder orders them best first),
        then the candidate's representative views and frames from ``state.seen_candidates``.
        """
        pool: list[int] = list(card.views)
        cand = state.seen_candidates.get(card.candidate_key)
        if cand is not None:
            pool += cand.representative_views + cand.frame_indices
        pool = list(dict.fromkeys(pool))  # de-duplicate, keep best-first order
        chosen: list[int] = []
        for f in pool:
            if len(chosen) == k:
                break
            if all(abs(f - c) >= self.min_frame_gap for c in chosen):
                chosen.append(f)
        for f in pool:  # relax diversity rather than give the verifier fewer images
            if len(chosen) == k:
                break
            if f not in chosen:
                chosen.append(f)
        return chosen

    # ------------------------------------------------------------ stage
    def plan(self, context: LoopContext, state: LoopState, config: FinderConfig) -> SelectionPlan:
        if not context.cards:
            return SelectionPlan(rationale=f"no candidates of '{context.primary}' to rank", planner=self.name)
        scored = []
        for card in context.cards:
            s, notes = self.score(card, context, state)
            scored.append((s, card, notes))
        scored.sort(key=lambda t: (-t[0], t[1].candidate_key))
        top = scored[: config.shortlist_size]
        allocation = {c.candidate_key: self.allocate_views(c, state, config.views_per_candidate) for _, c, _ in top}
        parts = []
        for s, c, notes in top:
            extra = f", {', '.join(notes)}" if notes else ""
            parts.append(f"{c.candidate_key} {s:.2f} ({len(allocation[c.candidate_key])} views{extra})")
        rationale = f"ranked {len(scored)} card(s) of '{context.primary}'; shortlist: " + "; ".join(parts)
        if len(scored) > len(top):
            rationale += f"; {len(scored) - len(top)} below the shortlist"
        return SelectionPlan(
            shortlist=[c.candidate_key for _, c, _ in top],
            view_allocation=allocation,
            rationale=rationale,
            planner=self.name,
        )
