"""RulePlanner: a deterministic request planner that runs anywhere (paper Sec. 3.2, App. A, App. D).

It follows the request-planning prompt's rules without a model: exactly one primary target,
supports only from relational mentions (or injected context), exactly 2 short object phrases
per target from the lexicon, a support policy per support, evidence goals, and a ScopePlan
(hard scopes from explicit room/floor constraints, soft scopes from room priors, memory and
judge hints, per-scope frame budgets with a global reserve, explored constraints).

Unknown rooms: an explicit room (query text or ``FinderRequest.room``) that the scene does
not have raises ``StageError`` naming the room and listing the scene's rooms, because a hard
constraint silently dropped would search the wrong place. Pass ``unknown_room="note"`` to
record it in ``SearchPlan.notes`` and search globally instead. A scene without any room
information cannot apply room constraints at all; that is always recorded as a note.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

import numpy as np

from finder import vocab as V
from finder.config import StageOptions
from finder.errors import RequestError
from finder.plan import lexicon as L
from finder.plan.parse import ParsedTarget, parse_query
from finder.plan.rooms import resolve_room, room_at, scene_floors, scene_rooms
from finder.registry import register
from finder.stages import Planner
from finder.state import (
    ExploredConstraint,
    FinderRequest,
    LoopState,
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

VERIFIER_USAGE = "disambiguate"


@register("planner", "rule")
class RulePlanner(Planner):
    """Lexicon-and-grammar planner (see module docstring). Options: unknown_room, max_supports, max_soft_scopes."""

    name = "rule"

    class Options(StageOptions):
        unknown_room: Literal["error", "note"] = "error"
        max_supports: int = 3
        max_soft_scopes: int = 3
        prior_weight: float = 0.6

    def __init__(
        self,
        unknown_room: Literal["error", "note"] = "error",
        max_supports: int = 3,
        max_soft_scopes: int = 3,
        prior_weight: float = 0.6,
    ):
        if unknown_room not in ("error", "note"):
            raise ValueError("unknown_room must be 'error' or 'note'")
        self.unknown_room = unknown_room
        self.max_supports = max_supports
        self.max_soft_scopes = max_soft_scopes
        self.prior_weight = prior_weight

    # ------------------------------------------------------------------ entry point
    def plan(self, request: FinderRequest, state: LoopState, scene: Scene, config: FinderConfig) -> SearchPlan:
        parsed = parse_query(request.query)
        notes: list[str] = []
        rooms = scene_rooms(scene)
        primary_np, memory_room = self._resolve_primary(parsed.primary, request, scene, notes)
        hard = self._hard_scopes(parsed.hard_rooms, parsed.floors, request, scene, rooms, notes)
        feedback = config.feedback and state.loop_index > 0
        hints = state.hints if config.feedback else None

        primary = TargetSpec(
            name=primary_np.name,
            role="primary",
            attributes=primary_np.attributes,
            phrases=self._primary_phrases(primary_np.name, state, config, notes)
            if feedback
            else L.phrases_for(primary_np.name),
            relation=RelationSpec(type="against_wall", reference="wall") if parsed.against_wall else None,
        )
        supports = self._supports(parsed.supports, request, state, config, notes, primary.name)
        soft = (
            []
            if any(s.kind == "room" for s in hard)
            else self._soft_scopes(primary_np, parsed.supports, request, hints, scene, rooms, hard, memory_room)
        )
        explored = self._explored(primary.name, primary_np, request, state, hints, feedback)
        scope_plan = self._budgets(hard, soft, config)
        scope_plan.explored_constraints = explored
        goals = self._goals(primary, supports, parsed.structure_notes, hard, request)
        return SearchPlan(
            primary=primary,
            supports=supports,
            evidence_goals=goals,
            scope_plan=scope_plan,
            planner=self.name,
            notes="; ".join(notes),
        )

    # ------------------------------------------------------------------ targets
    def _resolve_primary(
        self, np_: ParsedTarget | None, request: FinderRequest, scene: Scene, notes: list[str]
    ) -> tuple[ParsedTarget, str | None]:
        """The primary noun phrase; pronouns and "the same X" resolve through injected context."""
        attrs = np_.attributes if np_ else TargetAttributes()
        if np_ is not None and np_.name and not np_.same:
            return np_, None
        wanted = V.canonical(np_.name) if np_ is not None and np_.name else None
        for obj in reversed(request.resolved_objects):
            if (
                wanted is None
                or V.canonical(obj.name) == wanted
                or (np_ is not None and V.normalize(obj.name) == np_.name)
            ):
                notes.append(f"primary refers to the resolved object {obj.name!r}")
                name = V.canonical(obj.name) or V.singular_phrase(obj.name)
                return ParsedTarget(
                    name=name, known=bool(V.canonical(obj.name)), attributes=attrs, same=True
                ), obj.room or room_at(obj.position, scene)
        if np_ is not None and np_.name:
            return np_, None
        if request.mentioned_entities:
            ent = request.mentioned_entities[0]
            notes.append(f"primary refers to the mentioned entity {ent!r}")
            return ParsedTarget(
                name=V.canonical(ent) or V.singular_phrase(ent), known=bool(V.canonical(ent)), attributes=attrs
            ), None
        raise RequestError(
            f"cannot find the object to look for in query {request.query!r}",
            "name the object (e.g. 'the blue mug on the desk'), or pass resolved_objects / "
            "mentioned_entities for pronouns",
        )

    def _supports(
        self,
        nps: list[ParsedTarget],
        request: FinderRequest,
        state: LoopState,
        config: FinderConfig,
        notes: list[str],
        primary: str,
    ) -> list[TargetSpec]:
        if config.support_execution == "none":
            if nps:
                notes.append(f"support targets removed (support_execution=none): {', '.join(n.name for n in nps)}")
            return []
        out: list[TargetSpec] = []
        for np_ in nps:
            if any(s.name == np_.name for s in out):
                continue
            out.append(self._support(np_, request, state, config))
        named = {V.canonical(s.name) or s.name for s in out} | {V.canonical(primary) or primary}
        for ent in request.mentioned_entities:  # QA context: mention it, do not detect it
            key = V.canonical(ent) or V.singular_phrase(ent)
            if key not in named and key:
                named.add(key)
                out.append(
                    TargetSpec(
                        name=key,
                        role="support",
                        usage="context_only",
                        phrases=L.phrases_for(key),
                        relation=RelationSpec(type="near", reference=key),
                        support_policy=SupportPolicy(
                            semantic_type="verifier", execution_mode="none", expected_value=0.1
                        ),
                    )
                )
        if len(out) > self.max_supports:
            notes.append(f"kept {self.max_supports} of {len(out)} supports")
            out = out[: self.max_supports]
        return out

    def _support(self, np_: ParsedTarget, request: FinderRequest, state: LoopState, config: FinderConfig) -> TargetSpec:
        rel = np_.relation or "near"
        memory = self._memory_position(np_.name, request)
        cat = V.category(np_.name)
        detect = cat.detectability if cat else 0.5
        if memory is not None:  # position known from the session: a memory anchor, nothing to detect
            semantic, mode, usage, value = "memory", "none", "memory_anchor", 0.4 + 0.5 * memory
        elif rel in L.ANCHOR_RELATIONS:
            # large furniture is found from afar, so a global pass pays; small anchors only near candidates
            semantic, usage, value = "anchor", "detect", 0.5 + 0.4 * detect
            mode = "global" if detect >= 0.8 else "local_after_primary"
        else:
            semantic, usage, value = "verifier", VERIFIER_USAGE, 0.3 + 0.3 * detect
            mode = "local_after_primary"
        if config.support_execution == "global":
            mode = "global"
        elif config.support_execution == "local":
            mode = "local_after_primary"
        phrases = L.phrases_for(np_.name)
        hints = state.hints if config.feedback and state.loop_index > 0 else None
        hinted = hints.phrase_policy.support_phrases.get(np_.name, []) if hints else []
        if len(_distinct(hinted)) >= 2:
            phrases = _distinct(hinted)[:2]
        elif hints and hints.phrase_policy.locked and state.previous_plan:
            phrases = next((s.phrases for s in state.previous_plan.supports if s.name == np_.name), phrases)
        return TargetSpec(
            name=np_.name,
            role="support",
            usage=usage,
            phrases=phrases,
            attributes=np_.attributes,
            relation=RelationSpec(type=rel, reference=np_.name),
            support_policy=SupportPolicy(
                semantic_type=semantic, execution_mode=mode, expected_value=round(min(1.0, value), 3)
            ),
        )

    @staticmethod
    def _memory_position(name: str, request: FinderRequest) -> float | None:
        """Confidence of a remembered position for ``name`` (resolved objects count as certain)."""
        key = V.canonical(name) or name
        for obj in request.resolved_objects:
            if obj.position is not None and (V.canonical(obj.name) or V.singular_phrase(obj.name)) == key:
                return 1.0
        for hint in request.memory_hints:
            if hint.position is not None and (V.canonical(hint.label) or V.singular_phrase(hint.label)) == key:
                return hint.confidence
        return None

    def _primary_phrases(self, name: str, state: LoopState, config: FinderConfig, notes: list[str]) -> list[str]:
        """Phrases for a later loop: locked -> keep; "phrase" preference or zero detections -> retarget."""
        hints, prev = state.hints, state.previous_plan
        prev_phr = prev.primary.phrases if prev is not None and prev.primary.name == name else None
        policy = hints.phrase_policy if hints else None
        if policy is not None and policy.locked:
            notes.append("primary phrases locked by the judge")
            if prev_phr:
                return list(prev_phr)
            return (
                _distinct(policy.primary_phrases)[:2]
                if len(_distinct(policy.primary_phrases)) >= 2
                else L.phrases_for(name)
            )
        zero = not any(c.role == "primary" for c in state.seen_candidates.values())
        if (hints is not None and hints.preference in ("phrase", "both")) or zero:
            given = _distinct(policy.primary_phrases) if policy else []
            alt = L.alternative_phrases(name, used=prev_phr or L.phrases_for(name))
            phrases = _distinct(given + alt)[:2]
            notes.append(
                f"retargeted primary phrases to {phrases}" + (" (no primary detections so far)" if zero else "")
            )
            return phrases
        return list(prev_phr) if prev_phr else L.phrases_for(name)

    # ------------------------------------------------------------------ scopes
    def _hard_scopes(
        self, words: list[str], floors: list, request: FinderRequest, scene: Scene, rooms: list, notes: list[str]
    ) -> list[Scope]:
        known = sorted(n for n, _, _ in rooms)
        fl_known = scene_floors(scene)
        floor_set: set[int] = set()
        specs = [request.floor] if request.floor is not None else floors
        if request.floor is not None and floors:
            notes.append(f"request floor {request.floor} overrides the floor named in the query")
        for spec in specs:
            if isinstance(spec, str):  # "upper" / "top": relative to the scene's storeys
                if len(fl_known) < 2:
                    notes.append(f"query names the {spec} floor but the scene has floors {sorted(fl_known)}")
                    continue
                floor_set |= {max(fl_known)} if spec == "top" else {f for f in fl_known if f > min(fl_known)}
            elif fl_known and spec not in fl_known:
                raise RequestError(
                    f"floor {spec} is not in scene {scene.name!r}",
                    f"floors in this scene: {', '.join(map(str, sorted(fl_known)))}",
                )
            elif not fl_known:
                notes.append(f"floor {spec} requested but the scene has no floor information")
            else:
                floor_set.add(int(spec))
        room_words = ([request.room] if request.room else []) + [w for w in words if w != request.room]
        names: list[str] = []
        for w in room_words:
            found = resolve_room(w, rooms)
            if floor_set:
                found = [n for n in found if next(fl for m, _, fl in rooms if m == n) in floor_set | {None}]
            if found:
                names += [n for n in found if n not in names]
            elif not rooms:
                notes.append(f"room {w!r} requested but the scene has no room information: searching everywhere")
            elif self.unknown_room == "error":
                raise RequestError(
                    f"room {w!r} is not in scene {scene.name!r}"
                    + (f" on floor(s) {sorted(floor_set)}" if floor_set else ""),
                    f"rooms in this scene: {', '.join(known)}",
                )
            else:
                notes.append(f"room {w!r} is not in this scene (rooms: {', '.join(known)}): searching everywhere")
        return [Scope(kind="room", name=n, reason="explicit room constraint") for n in names] + [
            Scope(kind="floor", name=str(f), reason="explicit floor constraint") for f in sorted(floor_set)
        ]

    def _soft_scopes(
        self,
        primary: ParsedTarget,
        supports: list[ParsedTarget],
        request: FinderRequest,
        hints,
        scene: Scene,
        rooms: list,
        hard: list[Scope],
        memory_room,
    ) -> list[Scope]:
        """Likely rooms, strongest first: query modifiers, judge hints, memory, the category prior."""
        floors = {int(s.name) for s in hard if s.kind == "floor"}
        weights: dict[str, tuple[float, str]] = {}

        def add(word: str | None, weight: float, reason: str) -> None:
            for n in resolve_room(word, rooms) if word else []:
                fl = next(f for m, _, f in rooms if m == n)
                if floors and fl is not None and fl not in floors:
                    continue
                if weights.get(n, (0.0, ""))[0] < weight:
                    weights[n] = (weight, reason)

        for w in primary.rooms + [r for s in supports for r in s.rooms]:
            add(w, 0.9, f"query mentions {w}")
        for w in hints.suggested_rooms if hints else []:
            add(w, 0.9, "judge suggestion")
        add(memory_room, 0.9, "room of the resolved object")
        key = V.canonical(primary.name) or primary.name
        for hint in request.memory_hints:
            if (V.canonical(hint.label) or V.singular_phrase(hint.label)) == key:
                room = hint.room or room_at(hint.position, scene)
                add(room, 0.5 + 0.4 * hint.confidence, f"memory: {hint.label} seen there")
        for k, rt in enumerate(V.likely_rooms(primary.name)):
            add(rt, max(0.3, self.prior_weight - 0.1 * k), f"{primary.name} is usually in a {rt}")
        ranked = sorted(weights.items(), key=lambda kv: (-kv[1][0], kv[0]))[: self.max_soft_scopes]
        return [Scope(kind="room", name=n, weight=round(w, 3), reason=r) for n, (w, r) in ranked]

    def _explored(
        self, name: str, primary: ParsedTarget, request: FinderRequest, state: LoopState, hints, feedback: bool
    ) -> list[ExploredConstraint]:
        out: list[ExploredConstraint] = []
        if feedback and state.previous_plan is not None:
            out += state.previous_plan.scope_plan.explored_constraints
        if hints is not None:
            out += [c for c in hints.explored_constraints if c not in out]
        if primary.other:  # "another mug": look away from the mugs already resolved
            for obj in request.resolved_objects:
                if obj.position is not None and (V.canonical(obj.name) or obj.name) == name:
                    out.append(
                        ExploredConstraint(
                            kind="point", center=obj.position, radius=0.3, reason=f"already resolved {obj.name}"
                        )
                    )
        return out

    @staticmethod
    def _budgets(hard: list[Scope], soft: list[Scope], config: FinderConfig) -> ScopePlan:
        total = config.frame_cap
        rooms_hard = [s for s in hard if s.kind == "room"]
        if rooms_hard or (hard and not soft):  # the whole budget inside the hard scope
            targets = rooms_hard or hard
            share = _split(total, [1.0] * len(targets))
            return ScopePlan(hard_scopes=hard, frame_budgets={s.key: b for s, b in zip(targets, share)})
        if not soft:
            return ScopePlan(global_reserve=total)
        reserve = int(round(total * config.global_reserve_fraction))
        budgets = {s.key: b for s, b in zip(soft, _split(total - reserve, [s.weight for s in soft]))}
        if hard:  # a floor constraint: the reserve is spent on that floor, not the whole scene
            budgets[hard[0].key] = reserve
            reserve = 0
        return ScopePlan(hard_scopes=hard, soft_scopes=soft, frame_budgets=budgets, global_reserve=reserve)

    @staticmethod
    def _goals(
        primary: TargetSpec, supports: list[TargetSpec], structure: list[str], hard: list[Scope], request: FinderRequest
    ) -> list[str]:
        a = primary.attributes
        desc = " ".join(x for x in (a.size, a.color, a.material, primary.name) if x)
        goals = [f"primary: {desc}"]
        goals += [f"attribute: {f} {getattr(a, f)}" for f in ("color", "size", "material") if getattr(a, f)]
        goals += [f"attribute: {o}" for o in a.other]
        if primary.relation is not None:
            goals.append("relation: against_wall")
        for s in supports:
            if s.usage == "context_only":
                goals.append(f"context: {s.name}")
            else:
                tag = " (memory)" if s.support_policy and s.support_policy.semantic_type == "memory" else ""
                goals.append(f"relation: {s.relation.type if s.relation else 'near'} {s.name}{tag}")
        goals += [f"relation: {n}" for n in structure]
        goals += [f"scope: {s.kind} {s.name}" for s in hard]
        goals += [f"memory: {h.label} seen in {h.room}" for h in request.memory_hints if h.room]
        return goals


def _distinct(phrases: list[str]) -> list[str]:
    out: list[str] = []
    for p in phrases:
        p = " ".join(p.split())
        if p and p.lower() not in {o.lower() for o in out}:
            out.append(p)
    return out


def _split(total: int, weights: list[float]) -> list[int]:
    """Integer shares of ``total`` proportional to ``weights`` (largest remainder, deterministic)."""
    if not weights:
        return []
    w = np.asarray(weights, dtype=float)
    w = np.ones_like(w) if w.sum() <= 0 else w
    raw = total * w / w.sum()
    base = np.floor(raw).astype(int)
    for i in np.argsort(-(raw - base), kind="stable")[: total - base.sum()]:
        base[i] += 1
    return base.tolist()
