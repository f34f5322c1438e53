"""The plan stage's side of the outer harness's contract (paper Sec. 3.5; ``finder.harness``).

The harness writes context into ``FinderRequest``; these two functions are how the default
stages honour it, kept in the plan layer so no stage imports the harness:

- :func:`apply_request_context` (called by the rule planner at the end of ``plan``) copies
  ``request.time_window`` into ``ScopePlan.time_window`` and, when the request carries a
  *referent* memory hint for the primary (``MemoryHint.source == "referent"``, label
  "remembered <category>"), adds that remembered position as a never-detected memory support and
  ranks the candidates by distance to it, so the instance resolved earlier wins over other
  instances of its category;
- :func:`time_filter` (called by the scope router) restricts a frame inventory to the time
  window: mode "restrict" always, mode "prefer" in the first loop only (later loops see every
  frame; an empty preferred window falls back to every frame).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from finder.language import vocab as V
from finder.state import FinderRequest, RankingSpec, SearchPlan, SupportPolicy, TargetSpec, TimeWindow

if TYPE_CHECKING:
    from finder.scene import Scene

REFERENT = "referent"  # MemoryHint.source of the object a back-reference points at
REMEMBERED = "remembered"


def apply_request_context(request: FinderRequest, plan: SearchPlan, scene: Scene | None = None) -> SearchPlan:
    """The plan with the request's injected context applied (see module docstring); a request
    without injected context gets ``plan`` back unchanged."""
    sp = plan.scope_plan
    if request.time_window is not None and sp.time_window is None:
        sp = sp.model_copy(update={"time_window": request.time_window})
    supports = list(plan.supports)
    goals = list(plan.evidence_goals)
    ranking = plan.ranking
    key = V.canonical(plan.primary.name) or plan.primary.name
    for h in request.memory_hints:
        if h.source != REFERENT or h.position is None:
            continue
        name = h.label.removeprefix(f"{REMEMBERED} ").strip()
        if (V.canonical(name) or name) != key or any(s.name == h.label for s in supports):
            continue
        # the remembered position as a ranking reference: the candidate closest to it wins, however
        # near other instances stand (a "near" relation would accept every instance within 0.75 m)
        supports.append(
            TargetSpec(
                name=h.label,
                role="support",
                usage="memory_anchor",
                phrases=[h.label, f"{name} seen before"],
                relation=None,
                support_policy=SupportPolicy(semantic_type="memory", execution_mode="none", expected_value=0.9),
            )
        )
        if ranking is None:
            ranking = RankingSpec(
                form="superlative",
                quantity="distance",
                order="min",
                reference=h.label,
                word="closest to where it was resolved",
            )
        goals.append(f"memory: the {name} resolved earlier, closest to its remembered position")
    if sp is plan.scope_plan and len(supports) == len(plan.supports):
        return plan
    if sp.time_window is not None:
        tw = sp.time_window
        goals.append(f"time: frames {tw.mode}ed to [{tw.start}, {tw.end}] s" + (f" ({tw.reason})" if tw.reason else ""))
    return plan.model_copy(update={"scope_plan": sp, "supports": supports, "evidence_goals": goals, "ranking": ranking})


def time_filter(frames: list[int], scene: Scene, window: TimeWindow | None, loop_index: int | None = 0) -> list[int]:
    """``frames`` inside ``window`` (module docstring); frames without a timestamp stay out of a
    restricting window. ``loop_index`` None: restrict only (what ``routable`` reports)."""
    if window is None:
        return frames
    if window.mode == "prefer" and (loop_index is None or loop_index > 0):
        return frames
    t = scene.table  # the timestamps as one array: no frame objects per call
    rows = t.rows_of(frames)
    keep = t.has_time[rows] & (rows >= 0)
    if window.start is not None:
        keep &= t.timestamps[rows] >= window.start
    if window.end is not None:
        keep &= t.timestamps[rows] <= window.end
    inside = [f for f, k in zip(frames, keep.tolist()) if k]
    return inside if inside or window.mode == "restrict" else frames
