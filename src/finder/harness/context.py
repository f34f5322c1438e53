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

from finder.language import vocab as V
from finder.state import FinderRequest, MemoryHint

if TYPE_CHECKING:
    from finder.harness.session import HistoryEntry, Session

from finder.plan.context import REFERENT, REMEMBERED, apply_request_context, time_filter  # the stages' side

# leading verbs of task instructions; the rest is the grounding phrase
_VERBS = re.compile(
    r"^(?:now\s+|then\s+|and\s+|please\s+)*"
    r"(?:pick\s+up|pick|grab|take|carry|bring\s+me|bring|fetch|get|hand\s+me|put\s+back|put|place|move|"
    r"go\s+back\s+to|go\s+over\s+to|go\s+to|walk\s+over\s+to|walk\s+to|head\s+(?:back\s+|over\s+)?to|"
    r"return\s+to|find|look\s+for|locate|open|check|turn\s+on|turn\s+off|clean|wipe)\s+",
    re.I,
)
_TAIL = re.compile(r"\s+(?:again|back|up|please|too|instead|once more)\s*$", re.I)
_NO = re.compile(r"^(?:no|nope|not\s+(?:that|this)(?:\s+one)?|wait)\b[,.!]?\s*", re.I)
# "the other one", "the other mug": the instance of a category that is not the one resolved
_OTHER_OF = re.compile(r"^the\s+other\s+(?:one|([a-z][a-z ]*?))$", re.I)
# "the mug I used this morning", "the vase I had earlier": an object an earlier step resolved
_EARLIER = re.compile(
    r"^the\s+([a-z][a-z ]*?)\s+(?:that\s+|which\s+)?(?:i|we)\s+(?:used|had|took|picked\s+up|held|grabbed)\b.*$", re.I
)
_IT_TO = re.compile(r"^(?:it|them)\s+(?:on|onto|to|into|in|next\s+to|near|beside|by|under)\s+(?=the\s|a\s|an\s)", re.I)
_WHERE = re.compile(r"\bwhere\s+(?:it|they)\s+(?:was|were|had\s+been)\b", re.I)
_SAME = re.compile(r"\bthe\s+same\s+([a-z][a-z ]*?)(?:\s+(?:again|back|as before))?$", re.I)
_OTHER = re.compile(r"^(?:the\s+)?other(?:\s+one)?$", re.I)  # "the other one" (Session.other)
# going back to a place: "go back to", "return to", "head back to"
_RETURN = re.compile(r"\b(?:back|return(?:s|ing)?|revisit)\b", re.I)
SAME_PLACE_M = 0.3  # two resolutions of one category this close are one object
_SUPPORT_IT = re.compile(r"\b(on|in|inside|under|near|next\s+to|beside|by|above|behind)\s+(it|them)\b", re.I)


def step_phrase(instruction: str) -> str:
    """The grounding phrase of an instruction: "pick up the red mug in the kitchen" -> "the red mug
    in the kitchen"; "put it on the table" -> "the table"; "pick it up again" -> "it"."""
    text = _NO.sub("", instruction.strip().rstrip(".!?").strip())
    text = _NO.sub("", text)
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
    t = _NO.sub("", _NO.sub("", t))
    return bool(
        re.match(r"(?:pick|grab)\b", t)
        or re.match(r"(?:take|carry|bring|get|fetch|hand)\s+(?:me\s+)?(?:the|a|an)\b", t)
    )


@dataclass
class StepContext:
    """What the harness made of one instruction (also printed by ``finder demo --tasks``)."""

    instruction: str
    query: str  # the grounding query sent to the loop
    reference: str = "none"  # none | pronoun | support_ref | same | where_it_was | other | used_earlier
    referent: HistoryEntry | None = None
    memory_only: bool = False  # answered from the history, no loop run
    exclude: HistoryEntry | None = None  # "the other one": the instance the answer must not be
    support: HistoryEntry | None = None  # "the mug on it": the entry "it" is (a later step may re-open it)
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


def _named(e: HistoryEntry, words: str) -> bool:
    from finder.language import vocab as V

    return e.name == (V.canonical(words) or words)


def first_sighting(session: Session, entry: HistoryEntry) -> HistoryEntry:
    """The first history entry of the object ``entry`` is: the same category resolved within
    ``SAME_PLACE_M`` of it (an object followed by category and place, not by an episode's candidate
    key), else the first with its candidate key, else ``entry``."""
    import math

    for e in session.history:
        if e.name == entry.name and e.position is not None and entry.position is not None:
            if math.dist(e.position, entry.position) <= SAME_PLACE_M:
                return e
    if entry.candidate_key is not None:
        return next((e for e in session.history if e.candidate_key == entry.candidate_key), entry)
    return session.first(entry.name) or entry


def same_referent(session: Session, words: str, instruction: str) -> HistoryEntry | None:
    """ "the same desk": the desk resolved last, except that "go back to" / "return to" the same
    desk is not the desk the step before resolved (where one is now): it is the one before that,
    when the history holds another desk (more than ``SAME_PLACE_M`` away)."""
    import math

    last = session.last(words)
    if last is None or not _RETURN.search(instruction) or not session.history or session.history[-1] is not last:
        return last
    for e in reversed(session.history[:-1]):
        if e.name == last.name and e.position is not None and last.position is not None:
            if math.dist(e.position, last.position) > SAME_PLACE_M:
                return e
    return last


def _other_of(session: Session, words: str | None, ctx: StepContext) -> HistoryEntry | None:
    """ "the other one" / "the other mug": the query names the category; the instance resolved
    last (held first) is to be excluded (``ctx.exclude``)."""
    ref = (session.held if words is None else None) or (session.last(words) if words else session.last())
    if words is not None and ref is None:
        ref = next((e for e in reversed(session.history) if _named(e, words)), None)
    ctx.reference = "other"
    name = words or (ref.name if ref is not None else "one")
    ctx.query = f"the {name}"
    ctx.exclude = ref
    if ref is not None:
        ctx.notes.append(f"'the other {words or 'one'}' -> a {name} that is not the one of step {ref.step}")
    return ref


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
            ctx.referent = first_sighting(session, referent)
            ctx.memory_only = True
            ctx.notes.append(f"'where it was' -> where the {referent.name} was resolved (step {ctx.referent.step})")
    elif _OTHER.match(phrase) and (opt := session.other()) is not None:
        # "the other one": the option of the last question the answer did not choose
        ctx.query, ctx.reference = f"the {opt.label}", "other"
        hints.append(
            MemoryHint(
                label=f"{REMEMBERED} {V.canonical(opt.label) or opt.label}",
                position=opt.position,
                frame_indices=opt.views,
                source=REFERENT,
                confidence=0.9,
            )
        )
        ctx.notes.append(f"'{phrase}' -> option {opt.number} of the last question: {opt.description}")
    elif phrase.lower() in ("it", "them", "that", "this one"):
        referent = session.held or session.last()
        ctx.reference = "pronoun"
        if referent is not None:
            hints.append(referent_hint(referent))
            ctx.notes.append(f"'it' -> the {referent.name} of step {referent.step}")
    elif (m := _SUPPORT_IT.search(phrase)) is not None:
        # "the mug on it": "it" is the place of the step before (not the held object)
        referent = next((e for e in reversed(session.history) if e.role != "held"), None) or session.last()
        ctx.reference, ctx.support = "support_ref", referent
        if referent is not None:
            ctx.query = phrase[: m.start(2)] + f"the {referent.name}" + phrase[m.end(2) :]
            ctx.notes.append(f"'{m.group(0)}' -> {m.group(1)} the {referent.name} of step {referent.step}")
            referent = None  # a support, not the primary: resolved_objects carry its position
    elif (m := _SAME.search(phrase)) is not None:
        referent = same_referent(session, m.group(1), instruction)
        ctx.reference = "same"
        if referent is not None:
            hints.append(referent_hint(referent))
            ctx.notes.append(f"'the same {m.group(1)}' -> the {referent.name} of step {referent.step}")
    elif (m := _OTHER_OF.search(phrase)) is not None:
        _other_of(session, m.group(1), ctx)  # the request names the category; the step excludes the one resolved
    elif (m := _EARLIER.search(phrase)) is not None:
        key = m.group(1)
        referent = next((e for e in session.history if e.role == "held" and _named(e, key)), None) or session.first(key)
        ctx.reference = "used_earlier"
        ctx.query = f"the {key}"
        if referent is not None:
            hints.append(referent_hint(referent))
            ctx.notes.append(f"'{phrase}' -> the {referent.name} of step {referent.step}")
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
