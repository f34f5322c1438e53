"""Sequential grounding: a task chain, step by step, through one inner loop (paper Sec. 3.5).

For each step the harness injects the step label, the previously resolved objects (the session
history, the referent of a back-reference last) and, optionally, the future steps; references
("it", "the mug on it", "the same desk", "where it was") resolve through the history
(:func:`finder.harness.context.resolve_step`). With ``inject=False`` each step is an isolated
episode: the same grounding phrase, no context (the benchmark's "isolated" method).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

from pydantic import BaseModel, ConfigDict, Field

from finder.errors import FinderError
from finder.harness.colours import as_answer, closest_colour
from finder.harness.context import StepContext, holds, resolve_step
from finder.harness.recover import keep_same, mark_weak, reopen_support
from finder.harness.session import HistoryEntry, Session
from finder.state import FinderResult, Vec3

if TYPE_CHECKING:
    from finder.api import Finder
    from finder.scene import Scene


class StepResult(BaseModel):
    model_config = ConfigDict(extra="forbid")

    step: int
    instruction: str
    query: str
    reference: str = "none"
    status: str  # found | not_found | error | memory
    position: Vec3 | None = None
    label: str | None = None
    room: str | None = None
    reason: str = ""
    loops: int = 0
    injected: dict = Field(default_factory=dict)  # what the harness wrote into the request
    notes: list[str] = Field(default_factory=list)


def injected_summary(ctx: StepContext) -> dict:
    r = ctx.request
    if r is None:
        return {}
    out: dict = {}
    if r.step_label:
        out["step_label"] = r.step_label
    if r.future_steps:
        out["future_steps"] = r.future_steps
    if r.resolved_objects:
        out["resolved_objects"] = [o.name + (f"@{o.room}" if o.room else "") for o in r.resolved_objects]
    if r.memory_hints:
        out["memory_hints"] = [
            f"{h.label} ({h.source}) at " + (", ".join(f"{v:.2f}" for v in h.position) if h.position else "?")
            for h in r.memory_hints
        ]
    if r.time_window is not None:
        out["time_window"] = r.time_window.model_dump(exclude_defaults=True)
    return out


def _step_result(step: int, instruction: str, ctx: StepContext, **kw: Any) -> StepResult:
    """The result of a step: its number, instruction, query, reference and notes, and ``kw``."""
    return StepResult(
        step=step, instruction=instruction, query=ctx.query, reference=ctx.reference, notes=ctx.notes, **kw
    )


def run_chain(
    finder: Finder,
    scene: Scene,
    instructions: Sequence[str],
    *,
    session: Session | None = None,
    task: str = "",
    inject: bool = True,
    future: bool = True,
    first_step: int = 1,
    on_step: Callable[[StepResult, StepContext, FinderResult | None], None] | None = None,
) -> list[StepResult]:
    """Ground every step of a chain in order; returns one StepResult per step. ``session`` (new
    when None) receives every resolved object, so a saved session continues the chain later."""
    session = session if session is not None else Session(scene=scene.name, task=task)
    out: list[StepResult] = []
    for n, text in enumerate(instructions, start=1):
        k = first_step + n - 1
        fut = list(instructions[n:]) if future and inject else []
        ctx = resolve_step(text, session, step=k, future_steps=fut, task=task, inject=inject)
        res: FinderResult | None = None
        if ctx.memory_only and ctx.referent is not None:
            e = ctx.referent
            sr = _step_result(
                k,
                text,
                ctx,
                status="memory",
                position=e.position,
                label=e.name,
                room=e.room,
                reason=f"answered from the session: where the {e.name} was resolved at step {e.step}",
            )
            session.add(e.model_copy(update={"step": k, "source": "memory", "role": "place", "query": text}))
        else:
            assert ctx.request is not None
            try:
                res = finder.find(scene, ctx.request)
            except FinderError as exc:
                res = None
                sr = _step_result(k, text, ctx, status="error", reason=str(exc)[:300], injected=injected_summary(ctx))
            if res is not None and ctx.exclude is not None:
                res = other_instance(res, ctx)
                if _is_excluded(res, ctx):  # the loop's evidence held no other one: look room by room
                    res = _other_by_room(finder, scene, ctx) or res
            if res is not None and ctx.support is not None:  # "the mug on it": re-open a weak "it"
                res = reopen_support(finder, scene, session, ctx, res)
            if ctx.reference == "same":  # "the same desk" is the remembered one
                res = keep_same(res, ctx)
            if res is not None and ctx.reference == "none" and inject:  # "the white counter" of two gray-read ones
                res = closest_colour(res, _asked_colour(ctx.query))
            if res is not None:
                ev = res.evidence
                sr = _step_result(
                    k,
                    text,
                    ctx,
                    status=res.status,
                    position=res.centroid,
                    label=res.label,
                    room=ev.room_binding.room if ev is not None else None,
                    reason=res.reason[:300],
                    loops=res.loops_used,
                    injected=injected_summary(ctx),
                )
                if inject:
                    other_held = ctx.reference == "other" and ctx.exclude is not None and ctx.exclude.role == "held"
                    role = "held" if holds(text) or other_held else "place"
                    entry = session.record(res, text, step=k, step_label=ctx.request.step_label, role=role)
                    if entry is not None:
                        mark_weak(entry, res)
        out.append(sr)
        if on_step is not None:
            on_step(sr, ctx, res)
    return out


def _asked_colour(query: str) -> str | None:
    from finder.plan.parse import parse_query  # the harness sits above the planner

    head = parse_query(query).primary
    return head.attributes.color if head is not None else None


def other_instance(res: FinderResult, ctx: StepContext) -> FinderResult:
    """ "the other one": ``res`` unless it is the excluded instance (within ``SAME_PLACE_M``); then the
    best-ranked card of the loop's evidence of that category somewhere else, as the step's answer."""
    import math

    from finder.harness.context import SAME_PLACE_M
    from finder.language import vocab as V

    ex = ctx.exclude
    assert ex is not None
    if res.status != "found" or res.centroid is None or ex.position is None:
        return res
    if math.dist(res.centroid, ex.position) > SAME_PLACE_M:
        ctx.notes.append("the loop's answer is not the excluded one")
        return res
    key = V.canonical(res.label or "") or res.label or ex.name
    cards = [c for s in res.trace if s.context is not None for c in s.context.cards]
    cards = [
        c
        for c in cards
        if (V.canonical(c.label) or c.label) == key and math.dist(c.centroid, ex.position) > SAME_PLACE_M
    ]
    if not cards:
        ctx.notes.append("no other instance in the loop's evidence: kept its answer")
        return res
    c = max(cards, key=lambda c: (c.rank_score, c.detection_score, c.n_views))
    ctx.notes.append(f"the other {key}: card {c.candidate_key} at {', '.join(f'{v:.2f}' for v in c.centroid)}")
    return as_answer(res, c, f"the other {key} (not the one of step {ex.step}): {c.candidate_key}")


def _is_excluded(res: FinderResult, ctx: StepContext) -> bool:
    import math

    from finder.harness.context import SAME_PLACE_M

    ex = ctx.exclude
    if ex is None or ex.position is None or res.centroid is None:
        return False
    return math.dist(res.centroid, ex.position) <= SAME_PLACE_M


def _other_by_room(finder: Finder, scene: Scene, ctx: StepContext) -> FinderResult | None:
    """ "the other one" searched in each room (the excluded one's room last); the first found
    result that is not the excluded instance."""
    assert ctx.request is not None and ctx.exclude is not None
    ex_room = ctx.exclude.room
    rooms = sorted((r.name for r in scene.rooms), key=lambda r: r == ex_room)
    for room in rooms:
        req = ctx.request.model_copy(update={"room": room, "resolved_objects": [], "memory_hints": []})
        try:
            res = finder.find(scene, req)
        except FinderError:
            continue
        res = other_instance(res, ctx)
        if res.status == "found" and not _is_excluded(res, ctx):
            ctx.notes.append(f"the other one found in the {room}")
            return res
    return None


def inside_box(p: Sequence[float] | None, lo: Sequence[float], hi: Sequence[float], tol: float = 0.1) -> bool:
    """Whether point ``p`` lies inside the box ``lo``-``hi`` grown by ``tol`` metres on every side."""
    if p is None:
        return False
    return all(a - tol <= x <= b + tol for x, a, b in zip(p, lo, hi))


__all__ = ["HistoryEntry", "StepResult", "inside_box", "run_chain"]
