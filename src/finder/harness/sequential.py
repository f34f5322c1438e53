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
from finder.harness.context import StepContext, holds, resolve_step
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
                    role = "held" if holds(text) else "place"
                    session.record(res, text, step=k, step_label=ctx.request.step_label, role=role)
        out.append(sr)
        if on_step is not None:
            on_step(sr, ctx, res)
    return out


def inside_box(p: Sequence[float] | None, lo: Sequence[float], hi: Sequence[float], tol: float = 0.1) -> bool:
    """Whether point ``p`` lies inside the box ``lo``-``hi`` grown by ``tol`` metres on every side."""
    if p is None:
        return False
    return all(a - tol <= x <= b + tol for x, a, b in zip(p, lo, hi))


__all__ = ["HistoryEntry", "StepResult", "inside_box", "run_chain"]
