"""The LLM request planner (registry "planner"/"llm"): the paper's request-planning prompt.

The model answers a small ``PlannerResponse`` (``finder.models.responses``: targets, phrases, support policies,
evidence goals, optional scope plan); code then applies what it knows for certain,
after the model has answered, so no model can break these rules:

- exactly one primary, supports are supports (roles are structural, not asked for);
- exactly 2 distinct short object phrases per target, none naming a room ("mug in the
  kitchen" is a scope, not a phrase) - otherwise the answer is sent back for repair;
- every support carries a support policy; ``config.support_execution`` overrides its
  execution mode exactly as for the rule planner; at most ``max_supports`` supports;
- locked phrases: when the judge's ``phrase_policy.locked`` is set, the previous primary
  (and listed support) phrases are restored whatever the model wrote;
- upstream hard constraints (``FinderRequest.room``/``floor``) are always hard scopes;
  scopes naming rooms the scene does not have are dropped (with a note), budgets are
  scaled to ``frame_cap``, explored constraints are carried from the judge's hints;
- no scope plan from the model: the rule planner's scope plan is used.

Failure of any kind falls back to the rule planner for that loop (see ``ModelStage``).
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING, Any

from finder.config import configure
from finder.errors import RequestError, StageError
from finder.language import relations as R
from finder.language import vocab as V
from finder.models.prompts import PLANNING_OUTPUT, REQUEST_PLANNING_PROMPT, dumps, planning_payload
from finder.models.responses import PlannerResponse, PrimaryOut, ScopePlanOut, SupportOut
from finder.models.stage import CheckError, ModelStage, ModelStageOptions, system_user
from finder.plan.hints import merge_explored, retarget, with_checks, with_landmark_checks
from finder.plan.objecthood import target_check
from finder.plan.rule_planner import resolve_room, scene_floors, scene_rooms
from finder.registry import register
from finder.stages import Planner
from finder.state import (
    ExploredConstraint,
    FinderRequest,
    GroupSpec,
    LoopState,
    RankingSpec,
    RelationSpec,
    Scope,
    ScopePlan,
    SearchPlan,
    SupportPolicy,
    TargetAttributes,
    TargetSpec,
)

if TYPE_CHECKING:
    from finder.config import FinderConfig
    from finder.scene import Scene


_ROOM_PREP = r"\b(?:in|inside|at|of|from|near)\s+(?:the\s+|a\s+|an\s+)?"
# "short object phrases" (the paper's rule): a phrase with a relation word describes a scene
# (the relations' unambiguous marks, ``RelationDef.marks``, and a copula)
_RELATION_WORDS = R.MARKS | {"is", "are"}
MAX_PHRASE_WORDS = 6


def distinct(phrases: list[str]) -> list[str]:
    out: list[str] = []
    for p in phrases:
        p = " ".join(str(p).split()).strip(" .,;")
        if p and p.lower() not in {o.lower() for o in out}:
            out.append(p)
    return out


def _object_primary(out: PlannerResponse, query: str) -> PrimaryOut:
    """The answer's primary, where it names an object of ``query`` (the rule planner's contract,
    ``objecthood.target_check``); otherwise a ``CheckError``: the answer goes back for repair, then
    to the rule planner."""
    why = target_check(out.primary.name, query)
    if why is not None:
        raise CheckError(f"primary {out.primary.name!r} names no object ({why}): name the object the query means")
    return out.primary


@register("planner", "llm")
class LLMPlanner(ModelStage, Planner):
    """Options: the shared ``ModelStageOptions`` (``fallback`` default "rule"; see ``ModelStage``) and
    ``max_supports``."""

    kind = "planner"

    class Options(ModelStageOptions):
        fallback: str | None = "rule"
        max_supports: int = 3

    def __init__(self, config: LLMPlanner.Options | None = None, /, **options: Any) -> None:
        c = configure(LLMPlanner.Options, config, options)
        super().__init__(c)  # the shared options: ModelStage
        self.max_supports = int(c.max_supports)

    # ------------------------------------------------------------ stage
    def plan(self, request: FinderRequest, state: LoopState, scene: Scene, config: FinderConfig) -> SearchPlan:
        return self.run(
            state.loop_index,
            lambda: self._plan(request, state, scene, config),
            lambda rule: rule.plan(request, state, scene, config),
        )

    def messages(self, request: FinderRequest, state: LoopState, scene: Scene, config: FinderConfig) -> list[dict]:
        rooms = [{"name": n, "type": t, "floor": f} for n, t, f in scene_rooms(scene)]
        payload = planning_payload(request, state, config, rooms)
        return system_user(REQUEST_PLANNING_PROMPT + PLANNING_OUTPUT, dumps(payload))

    def _plan(self, request: FinderRequest, state: LoopState, scene: Scene, config: FinderConfig) -> SearchPlan:
        msgs = self.messages(request, state, scene, config)
        return self.ask(msgs, PlannerResponse, lambda out: self.to_plan(out, request, state, scene, config))

    # ------------------------------------------------------------ answer -> SearchPlan
    def to_plan(
        self, out: PlannerResponse, request: FinderRequest, state: LoopState, scene: Scene, config: FinderConfig
    ) -> SearchPlan:
        notes: list[str] = [out.notes] if out.notes else []
        rooms = scene_rooms(scene)
        room_words = sorted({*V.room_aliases(), *(V.normalize(n) for n, _, _ in rooms)}, key=len, reverse=True)
        p = _object_primary(out, request.query)
        primary = TargetSpec(
            name=p.name.strip(),
            role="primary",
            phrases=self._phrases(p.phrases, p.name, room_words),
            attributes=TargetAttributes(**p.attributes.model_dump()),
            relation=RelationSpec(
                type=p.relation.type, reference=R.relation(p.relation.type).structure, negated=p.relation.negated
            )
            if p.relation is not None and R.family(p.relation.type) == "structural"
            else None,
            any_of=[n.strip() for n in p.any_of if V.normalize(n) != V.normalize(p.name)],
        )
        ranking = self._ranking(out)
        supports: list[TargetSpec] = []
        for s in out.supports:
            if V.normalize(s.name) == V.normalize(primary.name) or any(
                V.normalize(s.name) == V.normalize(o.name) for o in supports
            ):
                continue
            supports.append(self._support(s, ranking, config, room_words))
        supports = self._capped(supports, config, notes)
        primary, supports = self._lock(primary, supports, state, config, notes)
        primary, self.hint_effects = with_checks(primary, state, config)  # the judge's confusable checks
        supports, marks = with_landmark_checks(supports, state, config)
        self.hint_effects += marks
        scope_plan = self._scope_plan(out.scope_plan, request, state, scene, config, rooms, notes)
        goals = [g for g in out.evidence_goals if g.strip()] or [f"primary: {primary.name}"]
        plan = SearchPlan(
            primary=primary,
            supports=supports,
            evidence_goals=goals,
            scope_plan=scope_plan,
            ranking=ranking,
            group=GroupSpec(**out.group.model_dump()) if out.group is not None else None,
            planner=self.name,
            notes="; ".join(n for n in notes if n),
        )
        # the harness's context is honoured whatever the model wrote: its time window restricts the
        # router, a referent's remembered position ranks the candidates (as for the rule planner)
        from finder.plan.context import apply_request_context

        return apply_request_context(request, plan, scene)

    def _support(
        self, s: SupportOut, ranking: RankingSpec | None, config: FinderConfig, room_words: list[str]
    ) -> TargetSpec:
        """One support target of the model's answer, its policy under the config's support mode."""
        policy = SupportPolicy(**s.support_policy.model_dump())
        if s.usage == "context_only":
            policy = policy.model_copy(update={"execution_mode": "none"})
        elif config.support_execution in ("global", "local"):
            mode = "global" if config.support_execution == "global" else "local_after_primary"
            policy = policy.model_copy(update={"execution_mode": mode})
        rel: RelationSpec | None = (
            RelationSpec(
                type=s.relation.type,
                reference=s.relation.reference or s.name,
                negated=s.relation.negated,
                count=s.relation.count,
                of=s.relation.of,
                either=s.relation.either,
            )
            if s.relation
            else RelationSpec(type="near", reference=s.name)
        )
        if s.relation is None and ranking is not None and V.normalize(s.name) == V.normalize(ranking.reference or ""):
            rel = None  # the ranking's landmark: measured by the ranking, not by a relation
        return TargetSpec(
            name=s.name.strip(),
            role="support",
            usage=s.usage,
            phrases=self._phrases(s.phrases, s.name, room_words),
            relation=rel,
            support_policy=policy,
        )

    def _capped(self, supports: list[TargetSpec], config: FinderConfig, notes: list[str]) -> list[TargetSpec]:
        """At most ``max_supports`` supports, none under ``support_execution=none`` (noted)."""
        if len(supports) > self.max_supports:
            notes.append(f"kept {self.max_supports} of {len(supports)} supports")
            supports = supports[: self.max_supports]
        if config.support_execution == "none" and supports:
            notes.append("support targets removed (support_execution=none)")
            supports = []
        return supports

    @staticmethod
    def _ranking(out: PlannerResponse) -> RankingSpec | None:
        """The answer's ranking as typed state; a distance ranking without its landmark is repaired."""
        r = out.ranking
        if r is None:
            return None
        try:
            return RankingSpec(**r.model_dump())
        except ValueError as e:
            raise CheckError(f"ranking: {e}") from e

    @staticmethod
    def _phrases(phrases: list[str], name: str, room_words: list[str]) -> list[str]:
        got = distinct(phrases)
        if len(got) < 2:
            raise CheckError(f"target {name!r}: phrases must be 2 different short object phrases, got {phrases}")
        for ph in got[:2]:
            low = V.normalize(ph)
            words = low.split()
            if low in room_words or V.room_type(low):
                raise CheckError(f"target {name!r}: phrase {ph!r} is a room, not an object; rooms belong in scope_plan")
            for w in room_words:
                if re.search(_ROOM_PREP + re.escape(w) + r"\b", low):
                    raise CheckError(
                        f"target {name!r}: phrase {ph!r} names a room ({w!r}); phrases describe the "
                        "object only, rooms belong in scope_plan"
                    )
            rel = [w for w in words if w in _RELATION_WORDS]
            if rel or len(words) > MAX_PHRASE_WORDS:
                raise CheckError(
                    f"target {name!r}: phrase {ph!r} is a spatial description, not a short object "
                    f"phrase (at most {MAX_PHRASE_WORDS} words, no relation words like {rel or 'on'}); "
                    "put related objects in supports"
                )
        return got[:2]

    @staticmethod
    def _lock(
        primary: TargetSpec, supports: list[TargetSpec], state: LoopState, config: FinderConfig, notes: list[str]
    ) -> tuple[TargetSpec, list[TargetSpec]]:
        """Restore phrases the judge locked (the model is asked to, this makes sure)."""
        hints = state.hints if config.feedback else None
        if hints is None:
            return primary, supports
        pol, prev = hints.phrase_policy, state.previous_plan
        if pol.locked:
            keep = distinct(pol.primary_phrases)
            if len(keep) < 2 and prev is not None:
                keep = list(prev.primary.phrases)
            if len(keep) >= 2 and [k.lower() for k in keep[:2]] != [q.lower() for q in primary.phrases]:
                notes.append(f"primary phrases locked by the judge: kept {keep[:2]} (model said {primary.phrases})")
                primary = primary.model_copy(update={"phrases": keep[:2]})
        out = []
        for s in supports:
            listed = distinct(pol.support_phrases.get(s.name, []))
            old = next((list(o.phrases) for o in prev.supports if o.name == s.name), None) if prev else None
            if pol.locked and s.name not in pol.support_phrases and old is not None:
                # a support the locked policy leaves out is free: never restore its old phrases
                if [p.lower() for p in s.phrases] == [p.lower() for p in old]:
                    s = s.model_copy(update={"phrases": retarget(s.name, old)})
                    notes.append(f"support '{s.name}' freed by the judge: retargeted to {s.phrases}")
            elif pol.locked and len(listed) >= 2:
                s = s.model_copy(update={"phrases": listed[:2]})
            out.append(s)
        return primary, out

    # ------------------------------------------------------------ scope plan
    def _scope_plan(
        self,
        sp: ScopePlanOut | None,
        request: FinderRequest,
        state: LoopState,
        scene: Scene,
        config: FinderConfig,
        rooms: list,
        notes: list[str],
    ) -> ScopePlan:
        floors = scene_floors(scene)
        hard: list[Scope] = []

        def add(into: list[Scope], kind: str, name: str, weight: float, reason: str) -> None:
            if kind == "floor":
                try:
                    f = int(str(name).strip())
                except ValueError:
                    notes.append(f"dropped floor scope {name!r}: not a floor number")
                    return
                if floors and f not in floors:
                    notes.append(f"dropped floor scope {f}: scene floors are {sorted(floors)}")
                    return
                names = [str(f)]
            else:
                names = resolve_room(name, rooms)
                if not names:
                    notes.append(f"dropped room scope {name!r}: not a room of this scene")
                    return
            for n in names:
                if all(s.key != f"{kind}:{n}" for s in [*hard, *into]):
                    into.append(Scope(kind=kind, name=n, weight=weight, reason=reason[:80]))

        if request.room:  # upstream hard constraints are preserved whatever the model said
            if rooms and not resolve_room(request.room, rooms):
                # as the rule planner does: a hard constraint silently dropped would search the wrong place
                raise RequestError(
                    f"room {request.room!r} is not in scene {scene.name!r}",
                    f"rooms in this scene: {', '.join(sorted(n for n, _, _ in rooms))}",
                )
            add(hard, "room", request.room, 1.0, "upstream room constraint")
        if request.floor is not None:
            add(hard, "floor", str(request.floor), 1.0, "upstream floor constraint")
        if sp is None:
            base = self._rule_scope_plan(request, state, scene, config)
            if base is not None:
                keys = {s.key for s in base.hard_scopes}
                extra = [s for s in hard if s.key not in keys]
                plan = base.model_copy(update={"hard_scopes": [*base.hard_scopes, *extra]}) if extra else base
                notes.append("scope plan from the rule planner (model gave none)")
                return plan.model_copy(update={"explored_constraints": self._explored(state, config)})
            plan = _budgets(hard, [], config)
        else:
            for s in sp.hard_scopes:
                add(hard, s.kind, s.name, 1.0, s.reason or "model hard scope")
            soft: list[Scope] = []
            if not any(s.kind == "room" for s in hard):
                for s in sp.soft_scopes:
                    add(soft, s.kind, s.name, s.weight, s.reason or "model soft scope")
            plan = self._model_budgets(sp, hard, soft, config, notes, rooms) or _budgets(hard, soft, config)
        return plan.model_copy(update={"explored_constraints": self._explored(state, config)})

    def _rule_scope_plan(self, request, state, scene, config) -> ScopePlan | None:
        if self.fallback_name is None:
            return None
        try:
            return self.fallback_stage().plan(request, state, scene, config).scope_plan
        except StageError:
            return None

    @staticmethod
    def _model_budgets(
        sp: ScopePlanOut, hard: list[Scope], soft: list[Scope], config: FinderConfig, notes: list[str], rooms: list
    ) -> ScopePlan | None:
        """The model's own budgets when they name the kept scopes; scaled down to ``frame_cap``.

        A budget may name a scope as the model wrote it ("room:kitchen"): it is resolved to the
        scene's rooms like the scopes were, and split evenly when it means several rooms.
        """
        scopes = [*([s for s in hard if s.kind == "room"] or hard), *soft]
        keys = {s.key for s in scopes}
        budgets: dict[str, int] = {}
        for b in sp.frame_budgets:
            kind, _, name = b.scope.strip().rpartition(":")
            kind = kind.strip().lower() or "room"
            if f"{kind}:{name.strip()}" in keys:
                hit = [f"{kind}:{name.strip()}"]
            elif kind == "room":
                hit = [f"room:{n}" for n in resolve_room(name, rooms) if f"room:{n}" in keys]
            else:
                hit = []
            for k, share in zip(hit, _split(b.frames, [1.0] * len(hit))):
                budgets[k] = budgets.get(k, 0) + share
        total = sum(budgets.values()) + sp.global_reserve
        if not budgets or total <= 0:
            return None
        reserve = sp.global_reserve
        if total > config.frame_cap:
            scale = config.frame_cap / total
            budgets = {k: int(v * scale) for k, v in budgets.items()}
            reserve = config.frame_cap - sum(budgets.values())
            notes.append(f"scaled the model's frame budgets ({total} frames) to frame_cap={config.frame_cap}")
        return ScopePlan(hard_scopes=hard, soft_scopes=soft, frame_budgets=budgets, global_reserve=reserve)

    @staticmethod
    def _explored(state: LoopState, config: FinderConfig) -> list[ExploredConstraint]:
        out: list[ExploredConstraint] = []
        if config.feedback and state.loop_index > 0 and state.previous_plan is not None:
            out += state.previous_plan.scope_plan.explored_constraints
        if config.feedback and state.hints is not None:
            out = merge_explored(out + list(state.hints.explored_constraints))
        return out


def _budgets(hard: list[Scope], soft: list[Scope], config: FinderConfig) -> ScopePlan:
    """The rule planner's budget policy: the whole cap inside hard rooms, else soft scopes plus a reserve."""
    cap = config.frame_cap
    rooms_hard = [s for s in hard if s.kind == "room"]
    if rooms_hard or (hard and not soft):
        targets = rooms_hard or hard
        return ScopePlan(
            hard_scopes=hard, frame_budgets=dict(zip((s.key for s in targets), _split(cap, [1.0] * len(targets))))
        )
    if not soft:
        return ScopePlan(hard_scopes=hard, global_reserve=cap)
    reserve = int(round(cap * config.global_reserve_fraction))
    budgets = dict(zip((s.key for s in soft), _split(cap - reserve, [s.weight for s in soft])))
    if hard:  # a floor constraint: spend the reserve on that floor
        budgets[hard[0].key], reserve = reserve, 0
    return ScopePlan(hard_scopes=hard, soft_scopes=soft, frame_budgets=budgets, global_reserve=reserve)


def _split(total: int, weights: list[float]) -> list[int]:
    """Integer shares of ``total`` proportional to ``weights`` (largest remainder, ties by position)."""
    w = [max(0.0, float(x)) for x in weights]
    if not w:
        return []
    if sum(w) <= 0:
        w = [1.0] * len(w)
    raw = [total * x / sum(w) for x in w]
    base = [int(r) for r in raw]
    order = sorted(range(len(raw)), key=lambda i: (-(raw[i] - base[i]), i))
    for i in order[: total - sum(base)]:
        base[i] += 1
    return base
