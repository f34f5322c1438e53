"""The LLM loop judge (registry "judge"/"llm"): the paper's loop-judgment prompt.

The model sees the verifier's facts, room binding, support-relation metrics, the
support-detection summary and the loop history (``judgment_payload``) and answers
accept / continue / abort with next-loop hints. Code then enforces what must hold:

- ``selected`` must be a candidate of this loop; an accept that names none takes the
  selector's pick (and is sent back for repair when there is none);
- never continue when the loop budget is exhausted (``state.loop_index ==
  config.max_loops - 1``): the continue becomes an accept of the named/selected
  candidate, or an abort when there is none - and the reason says so;
- hints keep only candidate keys that exist; ``explored_candidates`` become point
  constraints around those candidates; ``lock_phrases`` locks this loop's phrases.

Failure of any kind falls back to the rule judge for that loop (see ``ModelStage``).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from finder.config import configure
from finder.models.prompts import JUDGMENT_OUTPUT, LOOP_JUDGMENT_PROMPT, dumps, judgment_payload
from finder.models.responses import HintsOut, JudgeResponse
from finder.models.stage import CheckError, ModelStage, ModelStageOptions, system_user
from finder.registry import register
from finder.stages import Judge
from finder.state import (
    ExploredConstraint,
    FinderRequest,
    JudgeDecision,
    LoopContext,
    LoopState,
    NextLoopHints,
    PhrasePolicy,
    SearchPlan,
    SelectionResult,
)

if TYPE_CHECKING:
    from finder.config import FinderConfig


@register("judge", "llm")
class LLMJudge(ModelStage, Judge):
    """Options: the shared ``ModelStageOptions`` (``fallback`` default "evidence"; see ``ModelStage``),
    ``min_radius`` (metres around an explored candidate) and ``budget_confidence`` (cap on the
    confidence of a forced accept)."""

    kind = "judge"

    class Options(ModelStageOptions):
        fallback: str | None = "evidence"
        min_radius: float = 0.3
        budget_confidence: float = 0.5

    def __init__(self, config: LLMJudge.Options | None = None, /, **options: Any) -> None:
        c = configure(LLMJudge.Options, config, options)
        super().__init__(c)  # the shared options: ModelStage
        self.min_radius = float(c.min_radius)
        self.budget_confidence = float(c.budget_confidence)

    def judge(
        self,
        request: FinderRequest,
        plan: SearchPlan,
        context: LoopContext,
        selection: SelectionResult,
        state: LoopState,
        config: FinderConfig,
    ) -> JudgeDecision:
        return self.run(
            state.loop_index,
            lambda: self._judge(request, plan, context, selection, state, config),
            lambda rule: self.enforce_budget(
                rule.judge(request, plan, context, selection, state, config), selection, context, state, config
            ),
        )

    def messages(self, request, plan, context, selection, state, config) -> list[dict]:
        payload = judgment_payload(request, plan, context, selection, state, config)
        return system_user(LOOP_JUDGMENT_PROMPT + JUDGMENT_OUTPUT, dumps(payload))

    def _judge(self, request, plan, context, selection, state, config) -> JudgeDecision:
        msgs = self.messages(request, plan, context, selection, state, config)
        return self.ask(msgs, JudgeResponse, lambda out: self.to_decision(out, plan, context, selection, state, config))

    # ------------------------------------------------------------ answer -> JudgeDecision
    def to_decision(
        self,
        out: JudgeResponse,
        plan: SearchPlan,
        context: LoopContext,
        selection: SelectionResult,
        state: LoopState,
        config: FinderConfig,
    ) -> JudgeDecision:
        cards = {c.candidate_key: c for c in context.cards}
        selected = out.selected
        if selected is not None and selected not in cards:
            raise CheckError(
                f"selected {selected!r} is not a candidate of this loop; use one of "
                f"{sorted(cards) or 'none (there are no candidates)'} or null"
            )
        if out.action == "accept" and selected is None:
            selected = selection.selected if selection.selected in cards else None
            if selected is None:
                raise CheckError(
                    "action accept must name the selected candidate key"
                    + ("" if cards else "; there are no candidates, so accept is impossible")
                )
        hints = self._hints(out.hints, plan, cards) if out.hints is not None else None
        decision = JudgeDecision(
            action=out.action,
            reason=out.reason.strip(),
            selected=selected,
            confidence=out.confidence,
            hints=hints,
            judge=self.name,
        )
        return self.enforce_budget(decision, selection, context, state, config)

    def enforce_budget(
        self, d: JudgeDecision, selection: SelectionResult, context: LoopContext, state: LoopState, config: FinderConfig
    ) -> JudgeDecision:
        """Never continue past the loop budget (the prompt says so; this makes sure)."""
        if d.action != "continue" or state.loop_index < config.max_loops - 1:
            return d
        keys = {c.candidate_key for c in context.cards}
        pick = d.selected if d.selected in keys else (selection.selected if selection.selected in keys else None)
        reason = f"loop budget exhausted, continue overridden ({d.reason})"
        if pick is None:
            return JudgeDecision(action="abort", reason=reason, confidence=0.0, hints=d.hints, judge=d.judge)
        return JudgeDecision(
            action="accept",
            reason=reason,
            selected=pick,
            confidence=min(d.confidence, self.budget_confidence),
            hints=d.hints,
            judge=d.judge,
        )

    def _hints(self, h: HintsOut, plan: SearchPlan, cards: dict) -> NextLoopHints:
        known = lambda keys: [k for k in dict.fromkeys(keys) if k in cards]  # noqa: E731
        explored = [
            ExploredConstraint(
                kind="point",
                center=cards[k].centroid,
                radius=max(self.min_radius, 0.5 * math.hypot(*cards[k].size)),
                reason="judge: surroundings searched",
            )
            for k in known(h.explored_candidates)
        ]
        policy = PhrasePolicy()
        if h.lock_phrases:
            policy = PhrasePolicy(
                locked=True,
                primary_phrases=list(plan.primary.phrases),
                support_phrases={s.name: list(s.phrases) for s in plan.supports},
            )
        return NextLoopHints(
            follow_up_candidates=known(h.follow_up_candidates),
            deprioritized_candidates=known(h.deprioritized_candidates),
            explored_constraints=explored,
            phrase_policy=policy,
            preference=h.preference,
            suggested_rooms=[r.strip() for r in h.suggested_rooms if r.strip()],
            notes=[n for n in h.notes if n.strip()],
        )
