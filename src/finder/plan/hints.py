"""How the judge's next-loop hints become changes of the next loop, shared by the planners and the router.

Every field of ``NextLoopHints`` has one reader, and the reader says what it changed in one
``HintEffect`` (its ``kind``, one of ``HINT_KINDS``, and its line "<kind>: <what changed>"; the
loop records the lines on ``LoopSnapshot.hint_effects``, their kinds on ``hint_kinds``):

| hint field                 | read by          | effect on the next loop                                   |
|----------------------------|------------------|-----------------------------------------------------------|
| preference                 | planner, router  | phrase/both: primary (and undetected support) phrases      |
|                            |                  | retargeted; routing: phrases kept, fresh frames only;      |
|                            |                  | phrase: the previous loop's frames re-routed for the new   |
|                            |                  | phrases (only the phrases change)                          |
| follow_up_candidates       | router           | fresh views of those candidates routed first               |
| deprioritized_candidates   | router           | frames that look only at them demoted to the last tier     |
| explored_constraints       | planner, router  | merged into the scope plan without duplicates; frames /    |
|                            |                  | points / regions / rooms demoted or excluded by the router |
| phrase_policy              | planner          | locked phrases kept; a support left out of a locked policy |
|                            |                  | is free and is retargeted (never restored)                 |
| suggested_rooms            | planner          | soft scopes added (weight 0.9)                             |
| (no primary of the reading | planner          | ``next_reading``: the word's next reading is looked for    |
|  seen so far)              |                  | (``TargetSpec.alternatives``), phrases from its own set     |
| check_labels               | planner          | confusable categories detected under the primary's name    |
|                            |                  | (``TargetSpec.check_labels``, kept for the episode): the   |
|                            |                  | candidates' labels vote between them (``with_checks``)     |
| landmark_checks            | planner          | a landmark's confusable categories detected under its name |
|                            |                  | (the support's ``check_labels``, kept for the episode): its |
|                            |                  | candidates vote, and relations are measured against those  |
|                            |                  | labelled as the landmark (``with_landmark_checks``)        |

``merge_explored`` keeps one constraint per place: the frame sets of every "frames" constraint
are united into one, points and regions at the same centre keep the larger radius, rooms are
kept once, so constraints do not pile up over loops. ``detection_phrases`` applies the phrase
budgets of ``FinderConfig`` (``primary_phrases`` / ``support_phrases``, 1..3) to a target's two
planned phrases: the first ``n``, a third one taken from the lexicon's alternative set.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, get_args

from finder.language import lexicon as L
from finder.language import vocab as V
from finder.language.kinds import kind_of
from finder.language.purpose import next_window
from finder.state import ExploredConstraint, HintEffect, HintKind, TargetSpec

if TYPE_CHECKING:
    from finder.config import FinderConfig
    from finder.state import LoopState

# ScopePlan.frame_budgets key of the frames kept for candidate-local support detection
SUPPORT_BUDGET_KEY = "support:local"

# the kinds of the table above, in its order (every HintKind but the router's "rescue")
HINT_KINDS: tuple[HintKind, ...] = tuple(k for k in get_args(HintKind) if k != "rescue")
# the hint kind of an explored constraint of each kind
EXPLORED_KINDS: dict[str, HintKind] = {
    "point": "explored_point",
    "region": "explored_region",
    "frames": "explored_frames",
    "room": "explored_room",
}


def effect(kind: HintKind, change: str) -> HintEffect:
    """The effect line "<kind>: <change>" of a hint of ``kind``."""
    return HintEffect(kind=kind, text=f"{kind}: {change}")


def _same_place(a: ExploredConstraint, b: ExploredConstraint, tol: float = 0.1) -> bool:
    if a.center is None or b.center is None:
        return a.center is b.center
    return max(abs(x - y) for x, y in zip(a.center, b.center)) <= tol


def merge_explored(constraints: list[ExploredConstraint]) -> list[ExploredConstraint]:
    """One constraint per place, in first-seen order (see the module docstring)."""
    out: list[ExploredConstraint] = []
    frames: ExploredConstraint | None = None
    for c in constraints:
        if c.kind == "frames":
            if frames is None:
                frames = c.model_copy(update={"frame_indices": sorted(set(c.frame_indices))})
                out.append(frames)
            else:
                union = sorted(set(frames.frame_indices) | set(c.frame_indices))
                idx = out.index(frames)
                frames = frames.model_copy(update={"frame_indices": union, "reason": c.reason or frames.reason})
                out[idx] = frames
            continue
        if c.kind == "room":
            if not any(o.kind == "room" and V.normalize(o.room or "") == V.normalize(c.room or "") for o in out):
                out.append(c)
            continue
        j = next((k for k, o in enumerate(out) if o.kind == c.kind and _same_place(o, c)), None)
        if j is None:
            out.append(c)
        elif c.radius > out[j].radius:
            out[j] = out[j].model_copy(update={"radius": c.radius})
    return out


def constraint_counts(constraints: list[ExploredConstraint]) -> dict[str, int]:
    out: dict[str, int] = {}
    for c in constraints:
        out[c.kind] = out.get(c.kind, 0) + 1
    return out


def retarget(name: str, used: list[str]) -> list[str]:
    """Two phrases for ``name`` that differ from ``used`` first (the lexicon's other set)."""
    alt = [p for p in L.alternative_phrases(name, used=used) if V.normalize(p) not in {V.normalize(u) for u in used}]
    out: list[str] = []
    for p in [*alt, *used, *L.phrases_for(name)]:
        p = " ".join(p.split())
        if p and p.lower() not in {o.lower() for o in out}:
            out.append(p)
    return out[:2]


def phrase_budget(target: TargetSpec, config: FinderConfig) -> int:
    return config.primary_phrases if target.role == "primary" else config.support_phrases


def detection_phrases(target: TargetSpec, config: FinderConfig) -> list[str]:
    """The phrases detected for ``target`` under the config's phrase budget (1..3 in practice)."""
    n = phrase_budget(target, config)
    phrases = list(target.phrases)
    if n <= len(phrases):
        base = phrases[:n] + choice_phrases(target, n)
        return said_phrase(target, base) + check_phrases(target, base)
    used = {V.normalize(p) for p in phrases}
    head = target.name.split()[-1]
    extra = [*L.alternative_phrases(target.name, used=phrases), *L.phrases_for(target.name), f"{head} object"]
    for p in extra:
        if len(phrases) >= n:
            break
        if V.normalize(p) not in used:
            used.add(V.normalize(p))
            phrases.append(p)
    base = phrases + choice_phrases(target, n)
    return said_phrase(target, base) + check_phrases(target, base)


def said_phrase(target: TargetSpec, have: list[str]) -> list[str]:
    """``have`` and then the query's own word for the target (``TargetSpec.said``) where ``have``
    lacks it: beyond the phrase budget, as it names what was asked for in the user's words."""
    if not target.said or V.normalize(target.said) in {V.normalize(p) for p in have}:
        return have
    return [*have, target.said]


def check_phrases(target: TargetSpec, have: list[str]) -> list[str]:
    """One phrase of each confusable category checked under the target (``TargetSpec.check_labels``,
    the judge's "confusable_check" hint) that ``have`` lacks."""
    seen = {V.normalize(p) for p in have}
    out = []
    for name in target.check_labels:
        p = next(iter(L.phrases_for(name)), name)
        if V.normalize(p) not in seen:
            seen.add(V.normalize(p))
            out.append(p)
    return out


def with_checks(primary: TargetSpec, state: LoopState, config: FinderConfig) -> tuple[TargetSpec, list[HintEffect]]:
    """The primary with the confusable categories the judge asked to check (``check_labels``),
    those of the previous loop's plan kept; and the effect of each new one."""
    if not config.feedback or state.loop_index == 0:
        return primary, []
    prev = state.previous_plan
    kept = list(prev.primary.check_labels) if prev is not None and prev.primary.name == primary.name else []
    asked = state.hints.check_labels if state.hints is not None else []
    own = V.canonical(primary.name)
    new = [c for c in dict.fromkeys(asked) if c not in kept and V.canonical(c) != own]
    if not kept and not new:
        return primary, []
    effects = [
        effect("confusable_check", f"'{c}' also detected under '{primary.name}': the candidates' labels vote")
        for c in new
    ]
    return primary.model_copy(update={"check_labels": kept + new}), effects


def with_landmark_checks(
    supports: list[TargetSpec], state: LoopState, config: FinderConfig
) -> tuple[list[TargetSpec], list[HintEffect]]:
    """The supports with the confusable categories the judge asked to check as landmarks
    (``NextLoopHints.landmark_checks``, into each support's ``check_labels``), those of the
    previous loop's plan kept; and the effect ("landmark_check") of each new one."""
    if not config.feedback or state.loop_index == 0:
        return supports, []
    prev = state.previous_plan
    before = {t.name: list(t.check_labels) for t in prev.supports} if prev is not None else {}
    asked = state.hints.landmark_checks if state.hints is not None else {}
    out, effects = [], []
    for t in supports:
        kept = [c for c in before.get(t.name, []) if c not in t.check_labels]
        own = V.canonical(t.name)
        have = [*t.check_labels, *kept]
        new = [c for c in dict.fromkeys(asked.get(t.name, [])) if c not in have and V.canonical(c) != own]
        if kept or new:
            t = t.model_copy(update={"check_labels": have + new})
        effects += [
            effect("landmark_check", f"'{c}' also detected under the landmark '{t.name}': its candidates vote")
            for c in new
        ]
        out.append(t)
    return out, effects


def choice_phrases(target: TargetSpec, n: int) -> list[str]:
    """The phrases of the other categories that answer as well (``TargetSpec.any_of``: a choice
    question's second object), up to ``n`` each, detected under the target's name."""
    out: list[str] = []
    seen = {V.normalize(p) for p in target.phrases}
    for name in target.any_of:
        for p in L.phrases_for(name)[: max(1, n)]:
            if V.normalize(p) not in seen:
                seen.add(V.normalize(p))
                out.append(p)
    return out


def next_reading(readings: list[str], previous: str | None, seen_labels: list[str]) -> tuple[str, str | None]:
    """The reading of the query's word to look for next, and why it changed (None: kept).

    ``readings`` are the word's categories, best first (the parse's reading and its
    ``others``); ``previous`` the primary the last loop looked for; ``seen_labels`` the labels
    of the primary candidates seen so far. The last reading is kept while some candidate is
    that category or a kind of it (``plan.kinds``); otherwise the next one is tried, in turn,
    back to the first after the last."""
    current = previous if previous in readings else readings[0]
    if len(readings) < 2 or previous not in readings:
        return current, None
    if any(
        V.canonical(lb) == current or V.singular_phrase(lb) == current or kind_of(lb, current) for lb in seen_labels
    ):
        return current, None
    nxt = readings[(readings.index(current) + 1) % len(readings)]
    return nxt, f"reading: no {current} seen so far -> looking for {nxt} (the word may also mean it)"


PURPOSE_LOOPS = 2  # loops a purpose's categories are searched without a sighting before the next ones


def _windows(text: str, first: list[str], n: int) -> list[list[str]]:
    """The first ``n`` windows of a purpose's ranking: ``first``, then each ``next_window``."""
    windows, tried = [first], list(first)
    while len(windows) < n and (nxt := next_window(text, tried)):
        windows.append(nxt)
        tried += nxt
    return windows


def purpose_window(
    text: str,
    first: list[str],
    previous: TargetSpec | None,
    seen_labels: list[str],
    detected: dict[str, int],
    loop_index: int,
    formed: bool | None = None,
    rejected_labels: Sequence[str] = (),
) -> tuple[list[str], str | None]:
    """The categories a purpose reading ("something to eat soup from") looks for in loop
    ``loop_index``, the primary's name first, and why they changed (None: kept).

    ``first`` are the serving categories of the parse; ``previous`` the last loop's primary
    (None in the first loop); ``seen_labels`` the labels of the primary candidates seen so far
    that the judge did not reject; ``formed`` whether any primary candidate formed at all (None:
    whether ``seen_labels`` has any); ``detected`` the detections so far per target name.

    The last loop's categories are kept while a candidate the judge did not reject is one of
    them or a kind of one, or any of them was detected and no candidate formed yet (its
    candidates may still form from more views); detections that only formed candidates of other
    labels ("chair" finding side tables) or rejected ones (the backpacks of another room, for
    "what can I pack my stuff into in the hallway") keep nothing. Otherwise the categories move
    down the purpose's ranking (``purpose.next_window``) once every ``PURPOSE_LOOPS`` loops (a
    loop's empty search may be its frames', not the categories'), or at once when the last loop's
    categories were seen and every candidate of them was rejected (``rejected_labels``: the labels
    of the primary candidates the judge rejected; the backpacks of another room say the category
    does not serve here, an empty search does not), and stay on the last ones when the ranking has
    none left."""
    if previous is None or previous.purpose != text:
        return first, None
    window = [previous.name, *previous.any_of]
    of_window = lambda labels: any(V.canonical(lb) in window or any(kind_of(lb, c) for c in window) for lb in labels)  # noqa: E731
    if of_window(seen_labels):
        return window, None
    formed = bool(seen_labels) if formed is None else formed
    if any(detected.get(c, 0) for c in window) and not formed:  # no candidate formed yet
        return window, None
    step = loop_index // PURPOSE_LOOPS
    windows = _windows(text, first, loop_index + 2)
    if window not in windows:  # the last loop's categories came from elsewhere: keep them
        return window, None
    if of_window(rejected_labels):
        step = max(step, windows.index(window) + 1)  # seen, and every candidate of it rejected
    want = windows[min(step, len(windows) - 1)]
    if windows.index(want) <= windows.index(window):
        return window, None
    return (
        want,
        f"reading: no {' / '.join(window)} seen so far -> looking for {' / '.join(want)} (next serving '{text}')",
    )
