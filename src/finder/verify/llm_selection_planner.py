"""The LLM selection planner (registry "selection_planner"/"llm"): the paper's "LLM Sel. Planner" ablation.

It replaces the typed (structured) selection planner: the model ranks the evidence
cards, shortlists at most ``config.shortlist_size`` candidates and picks at most
``config.views_per_candidate`` views for each from the views listed on its card. The
paper gives no prompt for it; ours (``SELECTION_PLANNING_PROMPT``) states the same
contract as the typed planner. Code checks the answer: shortlisted keys must exist
(repair otherwise), the shortlist is cut to size, views not offered are dropped, and a
candidate left without views gets its first offered ones.

Failure of any kind falls back to the typed planner for that loop (see ``ModelStage``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from finder.config import configure
from finder.models.prompts import (
    SELECTION_PLANNING_OUTPUT,
    SELECTION_PLANNING_PROMPT,
    dumps,
    selection_planning_payload,
)
from finder.models.responses import SelectionPlanResponse
from finder.models.stage import CheckError, ModelStage, ModelStageOptions, system_user
from finder.registry import register
from finder.stages import SelectionPlanner
from finder.state import LoopContext, LoopState, SelectionPlan

if TYPE_CHECKING:
    from finder.config import FinderConfig


@register("selection_planner", "llm")
class LLMSelectionPlanner(ModelStage, SelectionPlanner):
    """Options: the shared ``ModelStageOptions`` (``fallback`` default "typed"; see ``ModelStage``)
    and ``max_offered_views`` per card."""

    kind = "selection_planner"

    class Options(ModelStageOptions):
        fallback: str | None = "typed"
        max_offered_views: int = 12

    def __init__(self, config: LLMSelectionPlanner.Options | None = None, /, **options: Any) -> None:
        c = configure(LLMSelectionPlanner.Options, config, options)
        super().__init__(c)  # the shared options: ModelStage
        self.max_offered_views = int(c.max_offered_views)

    def offered_views(self, context: LoopContext, state: LoopState) -> dict[str, list[int]]:
        """Frames each candidate may be verified in: its card's views, then what earlier loops saw."""
        out = {}
        for c in context.cards:
            pool = list(c.views)
            seen = state.seen_candidates.get(c.candidate_key)
            if seen is not None:
                pool += seen.representative_views + seen.frame_indices
            out[c.candidate_key] = list(dict.fromkeys(int(f) for f in pool))[: self.max_offered_views]
        return out

    def plan(self, context: LoopContext, state: LoopState, config: FinderConfig) -> SelectionPlan:
        if not context.cards:  # nothing to rank: no call, no cost
            return SelectionPlan(rationale=f"no candidates of '{context.primary}' to rank", planner=self.name)
        return self.run(
            context.loop_index,
            lambda: self._plan(context, state, config),
            lambda rule: rule.plan(context, state, config),
        )

    def messages(
        self, context: LoopContext, state: LoopState, config: FinderConfig, offered: dict[str, list[int]]
    ) -> list[dict]:
        payload = selection_planning_payload(context, state, config, offered)
        return system_user(SELECTION_PLANNING_PROMPT + SELECTION_PLANNING_OUTPUT, dumps(payload))

    def _plan(self, context: LoopContext, state: LoopState, config: FinderConfig) -> SelectionPlan:
        offered = self.offered_views(context, state)
        msgs = self.messages(context, state, config, offered)
        return self.ask(msgs, SelectionPlanResponse, lambda out: self.to_plan(out, offered, config))

    def to_plan(self, out: SelectionPlanResponse, offered: dict[str, list[int]], config: FinderConfig) -> SelectionPlan:
        unknown = [k for k in out.shortlist if k not in offered]
        if unknown:
            raise CheckError(f"shortlist keys {unknown} are not candidates; use keys from {sorted(offered)}")
        shortlist = list(dict.fromkeys(out.shortlist))
        if not shortlist:
            raise CheckError("the shortlist is empty; shortlist at least the best candidate")
        notes = []
        if len(shortlist) > config.shortlist_size:
            notes.append(f"cut the shortlist from {len(shortlist)} to {config.shortlist_size}")
            shortlist = shortlist[: config.shortlist_size]
        asked: dict[str, list[int]] = {}
        for v in out.views:
            if v.candidate in shortlist and v.candidate not in asked:
                asked[v.candidate] = list(dict.fromkeys(v.frames))
        allocation = {}
        k = config.views_per_candidate
        for key in shortlist:
            ok = [f for f in asked.get(key, []) if f in offered[key]][:k]
            if not ok:
                ok = offered[key][:k]
                if key in asked:
                    notes.append(f"{key}: no offered view chosen, used its first {len(ok)}")
            allocation[key] = ok
        rationale = "; ".join([out.rationale.strip(), *notes]).strip("; ")
        return SelectionPlan(shortlist=shortlist, view_allocation=allocation, rationale=rationale, planner=self.name)
