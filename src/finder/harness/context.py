"""Context injection: instruction text + session -> FinderRequest fields, and the two hooks the
inner stages call so injected context reaches the plan and the router.

- :func:`resolve_step` turns a task-step instruction and the session into the step's grounding
  query and context: "it" -> the held (or last) object, its category resolved by the planner
  through ``resolved_objects`` plus a *referent* memory hint at its position; "the mug on it" ->
  "the mug on the desk" with the desk's remembered position (a memory support); "the same desk" ->
  the desk resolved earlier; "where it was" -> answered from the history alone.
- :func:`apply_request_context` (in :mod:`finder.plan.context`, the plan stage's side of this
  contract, so the stages never import the harness; called by the rule planner) copies
  ``request.time_window`` into ``ScopePlan.time_window`` and, when the request carries a referent
  hint for the primary, adds a memory support ("near the remembered position", never detected),
  so the candidate where the object was resolved wins over other instances of its category.
- :func:`time_filter` (also in :mod:`finder.plan.context`; called by the scope router) restricts an inventory of frames to the time
  window: mode "restrict" always, mode "prefer" in the first loop only (later loops see every frame).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from finder.state import FinderRequest, MemoryHint

if TYPE_CHECKING:
    from finder.harness.session import HistoryEntry, Session

from finder.plan.context import REFERENT, REMEMBERED, apply_request_context, time_filter  # the stages' side

# leading verbs of task instructions; the rest is the grounding phrase
_VERBS = re.compile(
    r"^(?:now\s+|then\s+|and\s+|please\s+)*"
    r"(?:pick\s+up|pick|grab|take|carry|bring|put\s+back|put|place|move|go\s+back\s+to|go\s+to|walk\s+to|"
    r"return\s+to|find|look\s+for|locate|open|check|turn\s+on|turn\s+off|clean|wipe)\s+",
    re.I,
)
_TAIL = re.compile(r"\s+(?:again|back|up|please|too)\s*$", re.I)
_IT_TO = re.compile(r"^(?:it|them)\s+(?:on|onto|to|into|in|next\s+to|near|beside|by|under)\s+(?=the\s|a\s|an\s)", re.I)
_WHERE = re.compile(r"\bwhere\s+(?:it|they)\s+(?:was|were|had\s+been)\b", re.I)
_SAME = re.compile(r"\bthe\s+same\s+([a-z][a-z ]*?)(?:\s+(?:again|back|as before))?$", re.I)
_SUPPORT_IT = re.compile(r"\b(on|in|inside|under|near|next\s+to|beside|by|above|behind)\s+(it|them)\b", re.I)


def step_phrase(instruction: str) -> str:
    """The grounding phrase of an instruction: "pick up the red mug in the kitchen" -> "the red mug
    in the kitchen"; "put it on the table" -> "the table"; "pick it up again" -> "it"."""
    text = instruction.strip().rstrip(".!?").strip()
    for _ in range(2):
        text = _VERBS.sub("", text)
    text = _IT_TO.sub("", text)
    prev = None
    while prev != text:
        prev, text = text, _TAIL.sub("", text)
    return text.strip() or instruction.strip()


def holds(instruction: str) -> bool:
    """Whether the step picks its target up (its object becomes the held "it"): "pick up the mug",
    "pick it up again", "take the book"; not "take it to the table" (the table is a place)."""
    t = re.sub(r"^(?:(?:now|then|and|please)\s+)+", "", instruction.strip().lower())
    return bool(re.match(r"(?:pick|grab)\b", t) or re.match(r"(?:take|carry|bring)\s+(?:the|a|an)\b", t))


@dataclass
class StepContext:
    """What the harness made of one instruction (also printed by ``finder demo --tasks``)."""

    instruction: str
    query: str  # the grounding query sent to the loop
    reference: str = "none"  # none | pronoun | support_ref | same | where_it_was
    referent: HistoryEntry | None = None
    memory_only: bool = False  # answered from the history, no loop run
    request: FinderRequest | None = None
    notes: list[str] = field(default_factory=list)


def referent_hint(entry: HistoryEntry) -> MemoryHint:
    """The memory hint that points the planner at the remembered instance of ``entry``."""
    return MemoryHint(
        label=f"{REMEMBERED} {entry.name}",
        position=entry.position,
        room=entry.room,
        frame_indices=entry.views,
        source=REFERENT,
        confidence=0.9,
    )


def resolve_step(
    instruction: str,
    session: Session,
    *,
    step: int | None = None,
    future_steps: Sequence[str] = (),
    task: str = "",
    inject: bool = True,
) -> StepContext:
    """The grounding query and context of one task step (``inject`` False: the phrase alone)."""
    phrase = step_phrase(instruction)
    ctx = StepContext(instruction=instruction, query=phrase)
    if not inject:
        ctx.request = FinderRequest(query=phrase)
        return ctx
    hints: list[MemoryHint] = []
    referent: HistoryEntry | None = None
    if _WHERE.search(instruction):
        referent = session.held or session.last()
        ctx.reference = "where_it_was"
        if referent is not None:
            first = (
                session.first(referent.name)
                if referent.candidate_key is None
                else next((e for e in session.history if e.candidate_key == referent.candidate_key), referent)
            )
            ctx.referent = first or referent
            ctx.memory_only = True
            ctx.notes.append(f"'where it was' -> where the {referent.name} was resolved (step {ctx.referent.step})")
    elif phrase.lower() in ("it", "them", "that", "this one"):
        referent = session.held or session.last()
        ctx.reference = "pronoun"
        if referent is not None:
            hints.append(referent_hint(referent))
            ctx.notes.append(f"'it' -> the {referent.name} of step {referent.step}")
    elif (m := _SUPPORT_IT.search(phrase)) is not None:
        # "the mug on it": "it" is the place of the step before (not the held object)
        referent = next((e for e in reversed(session.history) if e.role != "held"), None) or session.last()
        ctx.reference = "support_ref"
        if referent is not None:
            ctx.query = phrase[: m.start(2)] + f"the {referent.name}" + phrase[m.end(2) :]
            ctx.notes.append(f"'{m.group(0)}' -> {m.group(1)} the {referent.name} of step {referent.step}")
            referent = None  # a support, not the primary: resolved_objects carry its position
    elif (m := _SAME.search(phrase)) is not None:
        referent = session.last(m.group(1))
        ctx.reference = "same"
        if referent is not None:
            hints.append(referent_hint(referent))
            ctx.notes.append(f"'the same {m.group(1)}' -> the {referent.name} of step {referent.step}")
    if ctx.referent is None:
        ctx.referent = referent
    ctx.request = FinderRequest(
        query=ctx.query,
        task_context=task,
        step_label=f"step {step}: {instruction}" if step is not None else instruction,
        future_steps=list(future_steps),
        session_context=session.summary_lines(),
        resolved_objects=session.resolved_objects(referent),
        memory_hints=hints,
        mentioned_entities=[],
    )
    return ctx


__all__ = [
    "REFERENT",
    "REMEMBERED",
    "StepContext",
    "apply_request_context",
    "resolve_step",
    "step_phrase",
    "time_filter",
]
