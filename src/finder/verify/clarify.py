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
decisions). Once there is a tie, the question also offers the candidates the query does not
separate from it that were seen less well, shortlisted by the judge or not (:func:`also_fitting`:
same category, every constraint holding, within twice the margin, the judge's bound of a weak
candidate). With "auto", a first loop that would accept the only viable candidate it saw looks
once more on fresh frames first (:func:`_lone`: another instance may not have been in view).
The loop words the question from the candidates (``finder.clarify``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, NamedTuple

from finder.language import vocab as V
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
    if len(group) < 2:
        return []
    return group if plan.ranking is not None else group + also_fitting(plan, context, viable, group, margin)


def also_fitting(
    plan: SearchPlan, context: LoopContext, viable: Sequence[Scored], group: Sequence[Scored], margin: float
) -> list[Scored]:
    """The candidates beyond the tie that the query does not separate from it either (module
    docstring), strongest first: of the tie's category, every constraint holding, a stated colour
    matched as well, and not weak by the judge's own rule - the viable ones within twice the
    margin of the strongest, then those the judge did not shortlist (no verification: no fact of
    the query measured false of them, ``readback.measured_false``) whose evidence score is within
    twice the margin of the strongest one's. A tie between well-seen instances of "the pillow" is
    a tie with one seen less well: the person may mean that one."""
    from finder.evidence.readback import measured_false

    best, keys = group[0], {v.key for v in group}
    label = V.canonical(best.card.label) or best.card.label
    want = plan.primary.attributes.color
    level = colour_level(best.card.color_name, want) if want else None

    def fits(card: EvidenceCard) -> bool:
        same = (V.canonical(card.label) or card.label) == label
        colour = not want or colour_level(card.color_name, want) == level
        return same and colour and core_constraints_ok(card, context)

    near = [v for v in viable if v.key not in keys and best.score - v.score < 2 * margin and fits(v.card)]
    judged = {v.key for v in viable} | keys
    lead = best.card.rank_score
    unjudged: dict[str, Scored] = {}
    for c in sorted(context.cards, key=lambda c: -c.rank_score):
        if c.candidate_key in judged or c.candidate_key in unjudged or lead - c.rank_score >= 2 * margin:
            continue
        if fits(c) and not measured_false(c, plan):
            unjudged[c.candidate_key] = Scored(c.candidate_key, best.score - (lead - c.rank_score), c)
    return near + list(unjudged.values())


def _lone(
    decision: JudgeDecision, context: LoopContext, viable: Sequence[Scored], config: FinderConfig
) -> JudgeDecision:
    """A first loop that would accept its only viable candidate looks once more first (module
    docstring): one instance seen is not yet one instance there, and a second one seen later is a
    question rather than a guess. The loop turns this into the accept when nothing is left to see."""
    if decision.action != "accept" or len(viable) != 1 or context.loop_index > 0 or config.max_loops < 2:
        return decision
    return decision.model_copy(
        update={
            "action": "continue",
            "reason": f"one candidate seen: looking at fresh frames for another before accepting ({decision.reason})",
        }
    )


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
        return _lone(decision, context, viable, config)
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
        unlisted=[v.key for v in group[MAX_OPTIONS:]],
    )
