"""Chains that recover from a weak step (issue 29): mark an uncertain grounding, re-open it when a
later step contradicts it.

:func:`mark_weak` looks at the evidence of a found step: when another instance of the answer's
category (another card of the accepted loop, somewhere else) ranks within ``WEAK_MARGIN`` of it,
the session entry is marked ``uncertain`` and the other instances' positions are kept as its
``alternatives``. :func:`reopen_support` runs when a step refers to that entry as a support ("the
mug on it") and is contradicted: nothing is found on the chosen support, or what is found is not on
it (farther than ``ON_IT_M`` in the floor plan). Each alternative then stands in for the support in
the request's resolved objects; the first one with the object on it wins: the earlier entry is
re-grounded there (its position and room; a session note and the step's notes trace the change), and
the later steps ("the same desk", "put it back where it was") follow the corrected entry.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from finder.errors import FinderError
from finder.state import FinderResult

if TYPE_CHECKING:
    from finder.api import Finder
    from finder.harness.context import StepContext
    from finder.harness.session import HistoryEntry, Session
    from finder.scene import Scene

WEAK_MARGIN = 0.1  # rank-score margin over another instance below which a grounding is uncertain
SAME_M = 0.3  # another card this close is the same instance
ON_IT_M = 1.0  # an object farther than this from its support (floor plan) contradicts it
MAX_ALTERNATIVES = 3


def mark_weak(entry: HistoryEntry, res: FinderResult) -> None:
    """Mark ``entry`` (recorded from ``res``) uncertain when another instance of its category ranked
    within ``WEAK_MARGIN`` of the chosen one; keep their positions as alternatives."""
    from finder.language import vocab as V

    if res.centroid is None:
        return
    key = V.canonical(res.label or "") or res.label
    ctx = next((s.context for s in reversed(res.trace) if s.context is not None), None)
    if ctx is None:
        return
    cards = [c for c in ctx.cards if (V.canonical(c.label) or c.label) == key]
    chosen = next((c for c in cards if c.candidate_key == res.candidate_key), None)
    if chosen is None:
        chosen = min(cards, key=lambda c: math.dist(c.centroid, res.centroid), default=None)  # type: ignore[arg-type]
    if chosen is None:
        return
    others = sorted((c for c in cards if math.dist(c.centroid, chosen.centroid) > SAME_M), key=lambda c: -c.rank_score)
    close = [c for c in others if chosen.rank_score - c.rank_score < WEAK_MARGIN]
    if close:
        entry.uncertain = True
        entry.alternatives = [c.centroid for c in close[:MAX_ALTERNATIVES]]


def _flat(a, b) -> float:
    return math.dist(a[:2], b[:2])


def contradicts(res: FinderResult | None, support: HistoryEntry) -> bool:
    """Whether a "... on it" result contradicts the support: nothing found, or not on it."""
    if res is None or res.status != "found" or res.centroid is None:
        return True
    return support.position is not None and _flat(res.centroid, support.position) > ON_IT_M


def reopen_support(
    finder: Finder, scene: Scene, session: Session, ctx: StepContext, res: FinderResult | None
) -> FinderResult | None:
    """The step's result after re-opening its uncertain support (module docstring), else ``res``."""
    sup = ctx.support
    if sup is None or not sup.uncertain or not sup.alternatives or ctx.request is None:
        return res
    if not contradicts(res, sup):
        return res
    from finder.plan.rooms import room_at

    idx = next(i for i, e in enumerate(session.history) if e is sup)
    for alt in sup.alternatives:
        moved = sup.model_copy(update={"position": alt, "bbox_min": None, "bbox_max": None})
        objs = session.resolved_objects(None)
        objs[idx] = objs[idx].model_copy(update={"position": alt, "bbox_min": None, "bbox_max": None})
        try:
            new = finder.find(scene, ctx.request.model_copy(update={"resolved_objects": objs}))
        except FinderError:
            continue
        if contradicts(new, moved):
            continue
        old = sup.position
        room = room_at(alt, scene) or sup.room
        session.history[idx] = sup.model_copy(
            update={"position": alt, "bbox_min": None, "bbox_max": None, "room": room, "uncertain": False}
        )
        was = ", ".join(f"{v:.2f}" for v in old) if old else "?"
        now = ", ".join(f"{v:.2f}" for v in alt)
        why = "nothing found on it" if res is None or res.status != "found" else "what was found is not on it"
        line = (
            f"re-grounded step {sup.step} ({sup.name}): ({was}) -> ({now}): '{ctx.instruction}' contradicted it ({why})"
        )
        ctx.notes.append(line)
        session.notes.append(line)
        return new
    ctx.notes.append(f"step {sup.step} ({sup.name}) was uncertain; no alternative holds '{ctx.instruction}' either")
    return res


def keep_same(res: FinderResult | None, ctx: StepContext) -> FinderResult | None:
    """ "the same desk": the loop's answer when it is the remembered desk (inside its box grown by
    ``SAME_M``, or within ``2 * SAME_M`` of its position without a box); otherwise - nothing found,
    or another desk - the remembered one itself (object identity through the session, traced)."""
    ref = ctx.referent
    if ref is None or ref.position is None or res is None:
        return res
    if res.status == "found" and res.centroid is not None:
        if ref.bbox_min is not None and ref.bbox_max is not None:
            lo, hi = ref.bbox_min, ref.bbox_max
            if all(a - SAME_M <= x <= b + SAME_M for x, a, b in zip(res.centroid, lo, hi)):
                return res
        elif math.dist(res.centroid, ref.position) <= 2 * SAME_M:
            return res
    why = "found nothing" if res.status != "found" else "found another one"
    ctx.notes.append(f"'{ctx.instruction}': the loop {why}; kept the {ref.name} of step {ref.step}")
    return res.model_copy(
        update={
            "status": "found",
            "centroid": ref.position,
            "bbox_min": ref.bbox_min,
            "bbox_max": ref.bbox_max,
            "label": ref.name,
            "candidate_key": ref.candidate_key,
            "reason": f"the same {ref.name} as step {ref.step} (the loop {why})",
        }
    )
