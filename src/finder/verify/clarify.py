"""The judge's fourth decision: ask back which of tied candidates the person means.

With ``FinderConfig.ask`` "auto" the evidence judge (``finder.verify.rule_judge``) hands its
final decision of a loop to :func:`ask_back`, which turns it into ``clarify`` when the query fits
several candidates equally after the loop has looked. "Tied" is the judge's own margin rule,
unhalved: the viable candidates (no explicit contradiction) within ``margin`` of the strongest
one's strength (the evidence's: the judge leaves its selector bonus out) that all satisfy the room
and relation constraints and match a stated colour equally well - for a ranking plan, the
candidates too close to call at the wanted position (``facts.too_close_to_call``, the ranking's
margins). It asks only where the judge ends the episode (accept or abort: a loop that
continues is still looking), never for a group any member of which answers ("one of the twin
lamps"), and never when the config says "never" (the default: every benchmark keeps today's
decisions). The loop words the question from the candidates (``finder.clarify``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, NamedTuple

from finder.language.vocab import colour_level
from finder.state import EvidenceCard, JudgeDecision, LoopContext, SearchPlan
from finder.verify.facts import core_constraints_ok, too_close_to_call

if TYPE_CHECKING:
    from finder.config import FinderConfig

MAX_OPTIONS = 6  # a question names at most this many candidates, strongest first


class Scored(NamedTuple):
    """A viable candidate as the judge scored it (strongest first)."""

    key: str
    score: float
    card: EvidenceCard


def tied(plan: SearchPlan, context: LoopContext, viable: Sequence[Scored], margin: float) -> list[Scored]:
    """The candidates the query cannot tell apart (module docstring); [] or one: no tie."""
    if not viable:
        return []
    best = viable[0]
    if plan.ranking is not None:
        index = plan.ranking.index
        best = next((v for v in viable if v.card.ranking is not None and v.card.ranking.position == index), best)
    if plan.ranking is not None and best.card.ranking is not None and best.card.ranking.position is not None:
        if not too_close_to_call(best.card, plan):
            return []  # the ranking decides
        group = [
            v
            for v in viable
            if v.card.ranking is not None
            and v.card.ranking.position is not None
            and abs(v.card.ranking.position - index) <= 1
            and (v.key == best.key or v.card.ranking.decisive is not True)
        ]
    else:
        group = [v for v in viable if best.score - v.score < margin]
    want = plan.primary.attributes.color
    if want:  # the query's colour separates a candidate that matches it better than another
        level = colour_level(best.card.color_name, want)
        group = [v for v in group if colour_level(v.card.color_name, want) == level]
    if not all(core_constraints_ok(v.card, context) for v in group):
        return []
    spec = plan.group
    if spec is not None and spec.kind != "only" and spec.strict:
        if all(v.card.group is not None and v.card.group.satisfied for v in group):
            return []  # any member of the group answers
    return group if len(group) > 1 else []


def ask_back(
    decision: JudgeDecision,
    plan: SearchPlan,
    context: LoopContext,
    viable: Sequence[Scored],
    margin: float,
    config: FinderConfig,
) -> JudgeDecision:
    """``decision``, or a ``clarify`` decision between the tied candidates (module docstring)."""
    if config.ask != "auto" or decision.action not in ("accept", "abort"):
        return decision
    group = tied(plan, context, viable, margin)
    if len(group) < 2:
        return decision
    keys = [v.key for v in group[:MAX_OPTIONS]]
    more = f" (the {MAX_OPTIONS} strongest of {len(group)})" if len(group) > MAX_OPTIONS else ""
    return JudgeDecision(
        action="clarify",
        reason=f"{len(group)} '{plan.primary.name}' candidates fit the query equally ({', '.join(keys)}){more}: "
        f"asking which one is meant instead of guessing ({decision.reason})",
        selected=group[0].key,
        confidence=0.0,
        judge=decision.judge,
        options=keys,
    )
