"""Minimal stage stand-ins for loop tests: one card per primary candidate, shortlist everything,
select the first. Each implements only its interface's abstract method."""

from __future__ import annotations

from finder import state as S
from finder.stages import EvidenceBuilder, SelectionPlanner, Selector


class Cards(EvidenceBuilder):
    def build(self, scene, request, plan, primaries, supports, loop_index, config):
        cards = [
            S.EvidenceCard(
                candidate_key=c.key,
                label=c.label,
                centroid=c.centroid,
                size=c.extent,
                height=0.4,
                detection_score=c.score,
                views=c.representative_views,
            )
            for c in primaries
        ]
        return S.LoopContext(loop_index=loop_index, query=request.query, primary=plan.primary.name, cards=cards)


class Shortlist(SelectionPlanner):
    def plan(self, context, state, config):
        return S.SelectionPlan(shortlist=[c.candidate_key for c in context.cards])


class TakeFirst(Selector):
    def select(self, scene, request, plan, context, selection_plan, candidates):
        return S.SelectionResult(selected=selection_plan.shortlist[0] if selection_plan.shortlist else None)
