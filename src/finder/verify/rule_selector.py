"""Model-free selectors: factual verification of shortlisted candidates (paper Sec. 3.3).

A selector fills the paper's ``Verification`` fields (Appendix D, "Candidate
Visual-Verification Prompt") and names the best candidate; it never decides loop
control - that is the judge's job.

- ``evidence`` (default offline selector) stands in for the VLM verifier: each field is
  derived from a measured fact on the evidence card or from projecting the candidate's
  3D box into its allocated views (poses and intrinsics only; no image is decoded).
- ``heuristic`` is the paper's "Rule Selector" ablation: highest detection score wins,
  only the object type is filled, everything else stays "unclear".
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from finder.config import StageOptions
from finder.errors import SceneError
from finder.language.vocab import colour_fit
from finder.registry import register
from finder.stages import Selector
from finder.state import (
    Candidate,
    EvidenceCard,
    FinderRequest,
    ImageContext,
    LoopContext,
    SearchPlan,
    SelectionPlan,
    SelectionResult,
    Verification,
)
from finder.verify.facts import object_type_level, strength, wall_facts

if TYPE_CHECKING:
    from finder.scene import Scene

# Fraction of the image covered by the candidate's projected box -> image_context.
# A small object in a wide shot means the frame shows much of the room around it.
FOCUSED_FRACTION, PARTIAL_ROOM_FRACTION = 0.30, 0.03


class ViewFacts(NamedTuple):
    position: int  # index into the candidate's allocated views (what ``cited_images`` holds)
    frame: int
    area_fraction: float  # clipped projected-box area / image area
    complete: bool  # projected box strictly inside the image and in front of the camera


def _box(card: EvidenceCard, cand: Candidate | None) -> tuple[np.ndarray, np.ndarray]:
    if cand is not None:
        return np.asarray(cand.bbox_min, float), np.asarray(cand.bbox_max, float)
    c, h = np.asarray(card.centroid, float), np.asarray(card.size, float) / 2
    return c - h, c + h


def project_box(scene: Scene, frame: int, bmin: np.ndarray, bmax: np.ndarray) -> tuple[float, bool] | None:
    """(area fraction, complete) of an axis-aligned world box seen from ``frame``; None if unseen.

    The 8 corners go through the camera-to-world pose (OpenCV axes) and the colour
    intrinsics. Corners behind the camera or a box touching the border make the view
    "partial". The projected box over-covers the silhouette a little, so "complete" errs
    towards "partial" - the cautious side for a completeness fact.
    """
    K = scene.color_intrinsics
    pose = np.asarray(scene.frame(frame).pose, dtype=float)
    corners = np.array([[x, y, z] for x in (bmin[0], bmax[0]) for y in (bmin[1], bmax[1]) for z in (bmin[2], bmax[2])])
    cam = (corners - pose[:3, 3]) @ pose[:3, :3]  # R^T (p - t), row-wise
    front = cam[:, 2] > 1e-6
    if not front.any():
        return None
    c = cam[front]
    u = K.fx * c[:, 0] / c[:, 2] + K.cx
    v = K.fy * c[:, 1] / c[:, 2] + K.cy
    u0, u1, v0, v1 = u.min(), u.max(), v.min(), v.max()
    cu0, cu1 = max(u0, -0.5), min(u1, K.width - 0.5)
    cv0, cv1 = max(v0, -0.5), min(v1, K.height - 0.5)
    if cu1 <= cu0 or cv1 <= cv0:
        return None
    area = (cu1 - cu0) * (cv1 - cv0) / float(K.width * K.height)
    complete = bool(front.all() and u0 > 0 and v0 > 0 and u1 < K.width - 1 and v1 < K.height - 1)
    return float(area), complete


def view_facts(scene: Scene | None, views: list[int], bmin: np.ndarray, bmax: np.ndarray) -> list[ViewFacts] | None:
    """Facts of the views in which the box is seen; None when the scene cannot tell."""
    if scene is None:
        return None
    out = []
    try:
        for pos, f in enumerate(views):
            r = project_box(scene, f, bmin, bmax)
            if r is not None:
                out.append(ViewFacts(pos, f, r[0], r[1]))
    except (SceneError, AttributeError, ValueError):  # no such frame / no poses: stay "unclear"
        return None
    return out


def _context(area: float) -> ImageContext:
    if area >= FOCUSED_FRACTION:
        return "object_focused"
    return "partial_room" if area >= PARTIAL_ROOM_FRACTION else "full_room"


def _relation_text(card: EvidenceCard) -> list[str]:
    out = []
    for r in card.support_relations:
        state = {True: "satisfied", False: "violated", None: "unavailable"}[r.satisfied]
        d = f", {r.distance:.2f} m" if r.distance is not None else ""
        out.append(f"{r.relation} {r.support_target}: {state} ({r.source}{d})")
    return out


@register("selector", "evidence")
class EvidenceSelector(Selector):
    """Fact-derived verification; selects the shortlisted candidate of highest ``facts.strength``."""

    class Options(StageOptions):
        """No options."""

    def verify(
        self, scene: Scene | None, plan: SearchPlan, card: EvidenceCard, views: list[int], cand: Candidate | None
    ) -> Verification:
        otm = object_type_level(card, plan)
        a = plan.primary.attributes
        want = a.color or (f"not {a.not_color}" if a.not_color else None)
        cm = colour_fit(card.color_name, a.color, a.not_color)
        wall, contact = wall_facts(card.wall_distance)
        bmin, bmax = _box(card, cand)
        vf = view_facts(scene, views, bmin, bmax)
        if vf is None:  # projection impossible: cite every allocated view, facts unclear
            cited, ctx, comp = list(range(len(views))), "unclear", "unclear"
            seen = "views not projectable"
        elif not vf:
            cited, ctx, comp = [], "unclear", "unclear"
            seen = "candidate box outside every allocated view"
        else:
            # best view: a complete one if any, then the largest projected box
            best = max(vf, key=lambda x: (x.complete, x.area_fraction, -x.position))
            cited = [x.position for x in vf]
            ctx, comp = _context(best.area_fraction), ("complete" if best.complete else "partial")
            seen = (
                f"seen in {len(vf)}/{len(views)} view(s); best frame {best.frame} covers "
                f"{100 * best.area_fraction:.1f}% of the image"
            )
        facts = [f"label '{card.label}' (similarity {card.label_similarity:.2f} to '{plan.primary.name}')"]
        if want:
            facts.append(f"colour {card.color_name or 'unknown'} vs requested {want}")
        if card.wall_distance is not None:
            facts.append(f"wall distance {card.wall_distance:.2f} m")
        rb = card.room_binding
        notes = _relation_text(card)
        if rb.room is not None:
            notes.append(f"room {rb.room}" + (f", floor {rb.floor}" if rb.floor is not None else ""))
        return Verification(
            candidate_key=card.candidate_key,
            object_type_match=otm,
            color_match=cm,
            appears_against_wall=wall,
            wall_contact_visibility=contact,
            image_context=ctx,
            object_completeness=comp,
            cited_images=cited,
            rationale="; ".join(facts + [seen]),
            notes="; ".join(notes),
        )

    def select(
        self,
        scene: Scene,
        request: FinderRequest,
        plan: SearchPlan,
        context: LoopContext,
        selection_plan: SelectionPlan,
        candidates: dict[str, Candidate],
    ) -> SelectionResult:
        cards = {c.candidate_key: c for c in context.cards}
        vers, best, best_s = [], None, -float("inf")
        for key in selection_plan.shortlist:
            card = cards.get(key)
            if card is None:
                continue
            ver = self.verify(scene, plan, card, selection_plan.view_allocation.get(key, []), candidates.get(key))
            vers.append(ver)
            s = strength(card, ver, plan, context)
            if s > best_s or (s == best_s and best is not None and key < best):
                best, best_s = key, s
        return SelectionResult(selected=best, verifications=vers, selector=self.name)


@register("selector", "heuristic")
class HeuristicSelector(Selector):
    """The "Rule Selector" ablation: the shortlisted card of highest detection score wins."""

    class Options(StageOptions):
        """No options."""

    def select(
        self,
        scene: Scene,
        request: FinderRequest,
        plan: SearchPlan,
        context: LoopContext,
        selection_plan: SelectionPlan,
        candidates: dict[str, Candidate],
    ) -> SelectionResult:
        cards = {c.candidate_key: c for c in context.cards}
        short = [cards[k] for k in selection_plan.shortlist if k in cards]
        vers = [
            Verification(
                candidate_key=c.candidate_key,
                object_type_match=object_type_level(c, plan),
                cited_images=list(range(len(selection_plan.view_allocation.get(c.candidate_key, [])))),
                rationale=f"label '{c.label}', detection score {c.detection_score:.2f}",
            )
            for c in short
        ]
        best = min(short, key=lambda c: (-c.detection_score, c.candidate_key), default=None)
        return SelectionResult(selected=best.candidate_key if best else None, verifications=vers, selector=self.name)
