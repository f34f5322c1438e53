"""Asking back and reading the answer: the "needs_clarification" result (issue 31).

When the judge ends an episode with ``clarify`` (``finder.verify.clarify``: the top candidates
stay tied and ``FinderConfig.ask`` is "auto"), :func:`ask` turns the episode's result into
status "needs_clarification": one ``question`` ("Do you mean the white chair by the desk or the
grey one by the window?") and its ``options``, each candidate described so it is told apart
(``finder.evidence.describe``, checked by reading the description back over the options alone).

:func:`answer` reads the person's answer against the options: an option's number ("2",
"option 2", "the second one"), or a free answer ("the one by the window"; "one" reads as the
options' category) read by the same reader and evidence over the options' candidates: the one
option it is true of, or where it is true of several or of none the one it means by the finer
rules of ``finder.clarify_reading`` (nearest the landmarks it names, not lying on a landmark it
puts them near, nearest a colour it names). It returns the result of the episode "found"
at the chosen candidate, or raises ``AnswerError`` (bad input: exit 2, HTTP 422) when the answer
is true of several options, or picks none. Where more candidates tied than the question names
(``verify.clarify.MAX_OPTIONS``; the decision's ``unlisted``), a free answer true of none or
several options but of exactly one of all the tied candidates selects that one ("the book on the
bed", when the question named six other books). Tied candidates that are parts of one object are
joined before asking (``finder.clarify_parts``).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from finder.clarify_parts import join_parts
from finder.clarify_reading import pick as reading_pick
from finder.errors import ConfigError
from finder.evidence.describe import Description, describe, noun_of
from finder.evidence.readback import Pool
from finder.state import Candidate, ClarifyOption, FinderResult

if TYPE_CHECKING:
    from finder.config import FinderConfig
    from finder.scene import Scene

_ORDINAL_WORDS = {"first": 1, "second": 2, "third": 3, "fourth": 4, "last": -1}
_NUMBER = re.compile(r"^\s*(?:option|number|no\.?|#)?\s*(\d+)\s*[.)]?\s*$", re.I)
_ORDINAL = re.compile(r"^\s*(?:the\s+)?(first|second|third|fourth|last)(?:\s+one)?\s*[.!]?\s*$", re.I)


class AnswerError(ConfigError):
    """An answer that picks no option, or more than one (bad input)."""


def option_candidates(result: FinderResult, keys: Sequence[str]) -> list[Candidate]:
    """The candidates named by ``keys``, from the episode's trace (latest loop first)."""
    found: dict[str, Candidate] = {}
    for snap in reversed(result.trace):
        for c in snap.candidates:
            if c.key in keys and c.key not in found:
                found[c.key] = c
    missing = [k for k in keys if k not in found]
    if missing:
        raise AnswerError(
            f"the result holds no candidate {', '.join(missing)} (its trace was left out)",
            "answer a result that keeps its trace (the service keeps it; --trace files do)",
        )
    return [found[k] for k in keys]


def make_pool(scene: Scene, config: FinderConfig, cands: Sequence[Candidate], stages: Any = None) -> Pool:
    """A read-back pool over ``cands`` with the episode's stages (or ones built from ``config``)."""
    detector = stages.detector if stages is not None else config.detector.setup()
    builder = stages.candidates if stages is not None else config.candidates.setup()
    evidence = stages.evidence if stages is not None else config.evidence.setup()
    pool = Pool(scene, config, cands, detector=detector, builder=builder, evidence=evidence)
    pool.restore_points()  # colour from the candidates' points, as the episode (and a later answer) samples it
    return pool


def options_noun(result: FinderResult, cands: Sequence[Candidate]) -> str:
    """The word the question names the options by: their shared category, else the query's own
    object word (a "plant" and a "potted plant" tied for "the plant" are both "the plant ...")."""
    said = result.trace[-1].plan.primary.name if result.trace else "object"
    return noun_of(cands, fallback=said)


def _one(text: str, noun: str, first: bool) -> str:
    """An option's description as the question says it: the category word said once ("the grey
    one by the window" after "the white chair by the desk")."""
    return text if first else re.sub(rf"^the (.*?)\b{re.escape(noun)}\b", r"the \1one", text, count=1)


def question_of(descriptions: Sequence[str], noun: str, distinct: bool = True) -> str:
    """One sentence asking which of the described candidates is meant."""
    said = [_one(d, noun, i == 0) for i, d in enumerate(descriptions)]
    body = said[0] if len(said) == 1 else ", ".join(said[:-1]) + f" or {said[-1]}"
    lead = "" if distinct else f"I cannot tell the {len(said)} {noun}s apart: "
    return f"{lead}{'Do' if not lead else 'do'} you mean {body}?"


def options_of(descriptions: Sequence[Description], cands: Sequence[Candidate]) -> list[ClarifyOption]:
    by_key = {c.key: c for c in cands}
    return [
        ClarifyOption(
            number=i + 1,
            description=d.text,
            candidate_key=d.key,
            label=by_key[d.key].label,
            position=by_key[d.key].centroid,
            views=list(by_key[d.key].representative_views or by_key[d.key].frame_indices[:3]),
            distinct=d.distinct,
        )
        for i, d in enumerate(descriptions)
    ]


def ask(scene: Scene, config: FinderConfig, stages: Any, result: FinderResult) -> FinderResult:
    """The episode's result as "needs_clarification" (module docstring); ``result`` is the loop's
    result of an episode whose last decision is ``clarify``."""
    decision = result.trace[-1].decision
    assert decision is not None and decision.action == "clarify"
    cands, made = join_parts(option_candidates(result, decision.options))
    if made:  # the joined candidates join the last loop's, so an answer finds them in the trace
        last = result.trace[-1]
        trace = [*result.trace[:-1], last.model_copy(update={"candidates": [*last.candidates, *made]})]
        result = result.model_copy(update={"trace": trace})
    if len(cands) < 2:
        return whole(result, cands[0], decision.reason)
    pool = make_pool(scene, config, cands, stages)
    noun = options_noun(result, cands)
    descriptions = describe(pool, noun)
    options = options_of(descriptions, cands)
    question = question_of([o.description for o in options], noun, any(o.distinct for o in options))
    return result.model_copy(
        update={"status": "needs_clarification", "question": question, "options": options, "reason": decision.reason}
    )


def _numbered(text: str, n: int) -> int | None:
    """The option number an answer says ("2", "option 2", "the second one"), else None."""
    m = _NUMBER.match(text)
    if m:
        k = int(m.group(1))
        if not 1 <= k <= n:
            raise AnswerError(f"there is no option {k}", f"answer with a number from 1 to {n}, or say which one")
        return k
    m = _ORDINAL.match(text)
    if m:
        k = _ORDINAL_WORDS[m.group(1).lower()]
        k = n if k == -1 else k
        return k if 1 <= k <= n else None
    return None


def choose(
    pool: Pool, options: Sequence[ClarifyOption], text: str, noun: str | None = None, wider: Pool | None = None
) -> ClarifyOption:
    """The option a free answer selects, read over the options' candidates only (``noun``: the
    word the question named them by, default their shared category). ``wider``: a pool of the
    options' candidates and the tied ones the question left unnamed (more than
    ``verify.clarify.MAX_OPTIONS``): an answer true of none or several options but of exactly one
    of those ("the book on the bed", when that one was not named) selects it, as a new option."""
    noun = noun or noun_of(pool.candidates)
    said = re.sub(r"\bones?\b", noun, text.strip().rstrip(".!?"), flags=re.I)
    tries = [said] if noun in said.lower() else [said, f"the {noun} {said}"]
    for t in tries:
        r = pool.read(t)
        if r.plan is not None and len(r.selected) == 1:
            return next(o for o in options if o.candidate_key == r.selected[0])
        w = wider.read(t) if wider is not None and r.plan is not None else None
        if w is not None and len(w.selected) == 1:
            return _option(options, w.selected[0], wider.candidates if wider is not None else [], t)
        pick = reading_pick(pool, r)
        if r.plan is not None and len(pick) == 1:
            return next(o for o in options if o.candidate_key == pick[0])
    same = [o for o in options if o.description.lower() == text.strip().lower()]
    if len(same) == 1:
        return same[0]
    raise AnswerError(
        f"the answer {text[:80]!r} does not pick one of the {len(options)} options",
        f"answer with the option's number (1 to {len(options)}), or name what tells it apart",
    )


def _option(options: Sequence[ClarifyOption], key: str, cands: Sequence[Candidate], said: str) -> ClarifyOption:
    """The option of candidate ``key``: one of ``options``, or a new one (an unnamed tied candidate)."""
    listed = next((o for o in options if o.candidate_key == key), None)
    if listed is not None:
        return listed
    cand = next(c for c in cands if c.key == key)
    views = list(cand.representative_views or cand.frame_indices[:3])
    return ClarifyOption(
        number=len(options) + 1,
        description=said,
        candidate_key=key,
        label=cand.label,
        position=cand.centroid,
        views=views,
    )


def answer(
    scene: Scene,
    result: FinderResult,
    reply: str | int,
    config: FinderConfig | None = None,
    stages: Any = None,
    pool: Pool | None = None,
) -> FinderResult:
    """The episode ``result`` (status "needs_clarification") ended at the option ``reply`` picks."""
    from finder.config import FinderConfig

    if result.status != "needs_clarification" or not result.options:
        raise AnswerError(f"the result is {result.status}, not a question", "answer a needs_clarification result")
    options = result.options
    text = str(reply).strip()
    if not text:
        raise AnswerError("the answer is empty", f"answer with a number from 1 to {len(options)}, or say which one")
    k = _numbered(text, len(options))
    if k is not None:
        chosen = options[k - 1]
    else:
        cands = option_candidates(result, [o.candidate_key for o in options])
        pool = pool or make_pool(scene, config or FinderConfig(), cands, stages)
        decision = result.trace[-1].decision if result.trace else None
        unlisted = option_candidates(result, decision.unlisted) if decision is not None else []
        wider = make_pool(scene, config or FinderConfig(), cands + unlisted, stages) if unlisted else None
        chosen = choose(pool, options, text, options_noun(result, cands), wider)
    return found_at(result, chosen, text)


def whole(result: FinderResult, cand: Candidate, why: str) -> FinderResult:
    """``result`` as "found" at ``cand``, the one object the tied candidates were parts of."""
    option = ClarifyOption(
        number=1,
        description=f"the {cand.label}",
        candidate_key=cand.key,
        label=cand.label,
        position=cand.centroid,
        views=list(cand.representative_views or cand.frame_indices[:3]),
    )
    done = found_at(result, option, "")
    return done.model_copy(
        update={"reason": f"the tied candidates are parts of one object ({cand.key}): {why}", "confidence": 0.5}
    )


def found_at(result: FinderResult, chosen: ClarifyOption, said: str) -> FinderResult:
    """``result`` as "found" at ``chosen`` (its candidate from the trace, its card when seen)."""
    [cand] = option_candidates(result, [chosen.candidate_key])
    card = None
    for snap in reversed(result.trace):
        if snap.context is not None:
            card = next((c for c in snap.context.cards if c.candidate_key == cand.key), None)
            if card is not None:
                break
    update: dict[str, Any] = {
        "status": "found",
        "reason": f"answered {said!r} to {result.question!r}: {chosen.description}",
        "centroid": cand.centroid,
        "bbox_min": cand.bbox_min,
        "bbox_max": cand.bbox_max,
        "label": cand.label,
        "candidate_key": cand.key,
        "confidence": 1.0,
        "views": list(chosen.views),
        "evidence": card,
        "first_seen": card.first_seen if card is not None else None,
        "last_seen": card.last_seen if card is not None else None,
    }
    return result.model_copy(update=update)
