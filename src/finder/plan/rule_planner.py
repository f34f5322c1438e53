"""RulePlanner: a deterministic request planner that runs anywhere (paper Sec. 3.2, App. A, App. D).

It follows the request-planning prompt's rules without a model: exactly one primary target,
supports only from relational mentions (or injected context), exactly 2 short object phrases
per target from the lexicon, a support policy per support, evidence goals, and a ScopePlan
(hard scopes from explicit room/floor constraints, soft scopes from room priors, memory and
judge hints, per-scope frame budgets with a global reserve, explored constraints).

What the parser reads (``finder.plan.grammar``) maps onto the plan as follows: landmarks become
supports with a ``RelationSpec`` (``negated`` for "not on", "far from"; ``count`` for "with two
chairs"); "against the wall" / "in the corner" become the primary's relation (against_wall /
in_corner); a superlative, comparative or ordinal becomes ``SearchPlan.ranking``. A distance
ranking's landmark must be detected, so it is added as a support whose ``relation`` is None
(usage "disambiguate"), unless it already is a support with a relation: the evidence builder
reads a support with relation None named by ``ranking.reference`` as the ranking's reference
only. A wall as the reference ("the chair closest to the wall") adds no support. Unknown head
nouns read as known categories (WordNet, ``lexicon.resolve_noun``) are listed in the notes, and
so are the target's details no stage checks ("unverifiable: glass top": unknown evidence). A
query that names no object and no pronoun ("thanks a lot") raises ``NoObjectNamed``: the loop
ends with status not_found after zero loops.

Unknown rooms: an explicit room (query text or ``FinderRequest.room``) that the scene does
not have raises ``StageError`` naming the room and listing the scene's rooms, because a hard
constraint silently dropped would search the wrong place. Pass ``unknown_room="note"`` to
record it in ``SearchPlan.notes`` and search globally instead. A scene without any room
information cannot apply room constraints at all; that is always recorded as a note. Room words
are the lexicon's and WordNet's (``rooms.room_kind``: "in the attic" is a room, refused where
the scene has none, and kept as a room scope without a scene); every floor word is a floor
("ninth", "9th", "twenty first", "floor 12"), refused where the scene lacks the storey.

Conflicts: a clause the reader cannot reconcile with another is refused, never dropped: the
plan raises ``RequestError`` (exit 2, error kind "input") naming both clauses, with a fix. The
rule: room (floor) mentions are conjoined ("in the bathroom that is in the kitchen", a
``--room`` and the query's room), so two that share no room (storey) of the scene conflict;
"or" joins alternatives ("in the bathroom or the kitchen" searches both). A clause and its own
negation conflict: "in the bathroom and not in the bathroom", "on the table ... not on the
table", "next to the sofa, far from the sofa", "against the wall, not against the wall". Two
relations to one landmark that cannot both hold conflict (``OPPOSED_RELATIONS``: on / under,
above / under, left / right of, in front of / behind; "on the table under the table"); one
landmark means the same category, neither "the other" one, no attribute said differently. A
second relation to a landmark that can hold with the first ("near the table and on the table")
is not measured (one relation per landmark), and the notes say which clause was left out. A
negated room ("not in the bathroom", "outside the kitchen") leaves the scene's other rooms as
hard scopes (without a scene: the rooms are searched last). A count over
``finder.limits.MAX_COUNT`` ("with 100000 books") is refused the same way; any smaller count is read, "with 0 books" as "no books".
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Literal

from pydantic import Field

from finder.config import StageOptions, configure
from finder.errors import ConfigError, NoObjectNamed, RequestError
from finder.language import lexicon as L
from finder.language import vocab as V
from finder.plan import objecthood as O
from finder.plan.hints import (
    EXPLORED_KINDS,
    SUPPORT_BUDGET_KEY,
    constraint_counts,
    detection_phrases,
    effect,
    merge_explored,
    next_reading,
    purpose_window,
    retarget,
    with_checks,
    with_landmark_checks,
)
from finder.plan.parse import ParsedQuery, ParsedRanking, ParsedTarget, parse_query
from finder.plan.rooms import resolve_room, room_at, scene_floors, scene_rooms
from finder.registry import register
from finder.stages import Planner
from finder.state import (
    ExploredConstraint,
    FinderRequest,
    HintEffect,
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
from finder.plan.conflicts import (
    FLOOR_FIX,
    NEGATION_FIX,
    ROOM_FIX,
    _conflict,
    _refuse_conflicts,
    _refuse_counts,
    _rows_without_scene,
    _storeys,
)
from finder.plan.plan_text import (
    _choice_names,
    _distinct,
    _group_spec,
    _parse_notes,
    _purpose,
    _purpose_text,
    _ranking_spec,
    _ranking_text,
    _relation_text,
    _split,
    said_word,
)
from finder.plan.support_policy import adaptive_support_policy


@register("planner", "rule")
class RulePlanner(Planner):
    """Lexicon-and-grammar planner (see module docstring). Options: unknown_room, max_supports, max_soft_scopes."""

    class Options(StageOptions):
        unknown_room: Literal["error", "note"] = "error"
        max_supports: int = Field(3, ge=0)
        max_soft_scopes: int = Field(3, ge=0)
        prior_weight: float = Field(0.6, ge=0.0, le=1.0)
        support_share: float = Field(0.2, ge=0.0, lt=1.0)

    def __init__(self, config: RulePlanner.Options | None = None, /, **options: Any):
        c = configure(RulePlanner.Options, config, options)
        if c.unknown_room not in ("error", "note"):
            raise ConfigError(
                f"planner option unknown_room must be 'error' or 'note' (got {c.unknown_room!r})",
                "set the planner's option unknown_room to 'error' (refuse a room the scene lacks) or 'note'",
            )
        if not 0.0 <= c.support_share < 1.0:
            raise ConfigError(
                f"planner option support_share must be in [0, 1) (got {c.support_share!r})",
                "set the planner's option support_share to a fraction of the frame cap, e.g. 0.2",
            )
        self.unknown_room = c.unknown_room
        self.max_supports = c.max_supports
        self.max_soft_scopes = c.max_soft_scopes
        self.prior_weight = c.prior_weight
        self.support_share = c.support_share
        self.hint_effects: list[HintEffect] = []  # what the judge's hints changed in the last plan
        self._primary_np: ParsedTarget | None = None
        self._any_of: list[str] = []  # the other categories of a choice question (TargetSpec.any_of)

    # ------------------------------------------------------------------ entry point
    def plan(self, request: FinderRequest, state: LoopState, scene: Scene | None, config: FinderConfig) -> SearchPlan:
        """The plan for ``request``; ``scene`` None plans without a scene (no rooms, floors or
        memory positions to resolve: ``finder parse``)."""
        parsed = parse_query(request.query)
        notes: list[str] = _parse_notes(parsed)
        rooms = scene_rooms(scene) if scene is not None else _rows_without_scene(parsed, request)
        primary_np, memory_room = self._resolve_primary(parsed.primary, request, scene, notes)
        _refuse_counts(parsed)
        _refuse_conflicts(parsed)
        hard, excluded = self._hard_scopes(parsed, request, scene, rooms, notes)
        feedback = config.feedback and state.loop_index > 0
        hints = state.hints if feedback else None
        effects: list[HintEffect] = []
        self.hint_effects = effects

        name, readings = self._reading(primary_np, state, feedback, notes, effects)
        serving = self._purpose_window(primary_np, state, feedback, notes, effects)
        name = serving[0] if serving else name
        primary = TargetSpec(
            name=name,
            role="primary",
            attributes=primary_np.attributes,
            phrases=self._primary_phrases(name, state, config, notes, effects) if feedback else L.phrases_for(name),
            relation=parsed.primary_relation,
            alternatives=[r for r in readings if r != name and not serving],
            any_of=_choice_names(parsed, name) + [c for c in serving if c != name],
            purpose=_purpose_text(primary_np),
            said=said_word(primary_np, name),
        )
        primary, checks = with_checks(primary, state, config)
        effects.extend(checks)
        ranking = _ranking_spec(parsed.ranking)
        self._primary_np, self._any_of = primary_np, primary.any_of
        supports = self._supports(parsed.supports, request, state, config, notes, primary.name)
        supports = self._ranking_reference(parsed.ranking, supports, request, state, config, notes)
        supports, marks = with_landmark_checks(supports, state, config)  # the judge's landmark checks
        effects.extend(marks)
        explored = self._explored(primary.name, primary_np, request, state, hints, feedback, effects)
        explored = merge_explored(
            explored + [ExploredConstraint(kind="room", room=n, reason="the query says not there") for n in excluded]
        )
        soft = (
            []
            if any(s.kind == "room" for s in hard)
            else self._soft_scopes(
                primary_np, parsed.supports, request, hints, scene, rooms, hard, memory_room, explored, effects
            )
        )
        soft = [s for s in soft if s.name not in excluded]  # "not in the bathroom": no likely room there
        scope_plan = self._budgets(hard, soft, config, self._support_share(supports, config))
        scope_plan.explored_constraints = explored
        extra = {t.name: [p for p in detection_phrases(t, config)[2:] if p != t.said] for t in [primary, *supports]}
        extra = {k: v for k, v in extra.items() if v}
        if extra:
            notes.append(
                f"phrase budget {config.primary_phrases}/{config.support_phrases}: also detecting "
                + "; ".join(f"{k}: +{', '.join(v)}" for k, v in extra.items())
            )
        notes += [
            f"{t.said!r} is detected too (the query's own word for {t.name})" for t in [primary, *supports] if t.said
        ]
        goals = self._goals(primary, supports, parsed.structure_notes, hard, request, ranking)
        plan = SearchPlan(
            primary=primary,
            supports=supports,
            evidence_goals=goals,
            scope_plan=scope_plan,
            ranking=ranking,
            group=_group_spec(parsed),
            planner=self.name,
            notes="; ".join(notes),
        )
        # --- outer harness (issue 14): injected time window and back-reference memory support
        from finder.plan.context import apply_request_context

        return apply_request_context(request, plan, scene)

    # ------------------------------------------------------------------ targets
    def _resolve_primary(
        self, np_: ParsedTarget | None, request: FinderRequest, scene: Scene | None, notes: list[str]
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
                ), obj.room or (room_at(obj.position, scene) if scene is not None else None)
        if np_ is not None and np_.name:
            return np_, None
        if request.mentioned_entities:
            ent = request.mentioned_entities[0]
            notes.append(f"primary refers to the mentioned entity {ent!r}")
            return ParsedTarget(
                name=V.canonical(ent) or V.singular_phrase(ent), known=bool(V.canonical(ent)), attributes=attrs
            ), None
        light = np_ is not None and bool(O.LIGHT_NOUNS & set(np_.text.split()))  # "the small item": no pronoun
        if np_ is None or light:  # no pronoun either: nothing to look for (``parse._choose_target``)
            read = f" (read: {'; '.join(notes)})" if notes else ""
            raise NoObjectNamed(f"name the object to look for, e.g. 'the blue mug on the desk'{read}")
        raise RequestError(
            f"cannot find the object to look for in query {request.query!r}",
            "name the object (e.g. 'the blue mug on the desk'), or pass resolved_objects / "
            "mentioned_entities for pronouns",
        )

    @staticmethod
    def _purpose_window(
        np_: ParsedTarget, state: LoopState, feedback: bool, notes: list[str], effects: list[HintEffect]
    ) -> list[str]:
        """The categories a purpose reading looks for in this loop, the primary's name first ([]
        for no purpose reading; ``hints.purpose_window``)."""
        text = _purpose_text(np_)
        if not text:
            return []
        prev = state.previous_plan.primary if feedback and state.previous_plan is not None else None
        primaries = [c for c in state.seen_candidates.values() if c.role == "primary"]
        rejected = set(state.hints.deprioritized_candidates) if feedback and state.hints is not None else set()
        seen = [c.label for c in primaries if c.key not in rejected]
        gone = [c.label for c in primaries if c.key in rejected]
        first = [np_.name, *_purpose(np_)]
        detected = state.previous_detections
        window, why = purpose_window(
            text, first, prev, seen, detected, state.loop_index, formed=bool(primaries), rejected_labels=gone
        )
        if why:
            effects.append(HintEffect(kind="reading", text=why))
            notes.append(why.split(": ", 1)[1])
        return window

    @staticmethod
    def _reading(
        np_: ParsedTarget, state: LoopState, feedback: bool, notes: list[str], effects: list[HintEffect]
    ) -> tuple[str, list[str]]:
        """The primary's category for this loop and all the readings of its word: the parse's
        reading first; in a later loop, the next one when none of the last is seen yet
        (``hints.next_reading``). A tentative reading's category follows the word itself
        ("sideboard", then cabinet), and once the word was looked for in vain, the loop does
        not go back to it."""
        res = np_.resolution
        if _purpose(np_):  # the categories a purpose serves are searched together (``_purpose``)
            return np_.name, [np_.name]
        readings = list(dict.fromkeys([np_.name, *((res.category, *res.others) if res else ())]))
        if not feedback or len(readings) < 2:
            return np_.name, readings
        prev = state.previous_plan.primary.name if state.previous_plan is not None else None
        seen = [c.label for c in state.seen_candidates.values() if c.role == "primary"]
        cycle = readings[1:] if res is not None and res.tentative and prev in readings[1:] else readings
        name, why = next_reading(cycle, prev, seen)
        if why:
            effects.append(HintEffect(kind="reading", text=why))
            notes.append(why.split(": ", 1)[1])
        return name, readings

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
        said: dict[str, ParsedTarget] = {}
        for np_ in nps:
            first = said.get(np_.name)
            if first is not None:  # one relation per landmark: a second one is said, not measured
                if (first.relation, first.negated) != (np_.relation, np_.negated):
                    notes.append(
                        f"{np_.clause or np_.name!r} not applied: {np_.name!r} is a landmark already "
                        f"({first.clause or first.name!r}), and one relation per landmark is measured"
                    )
                continue
            said[np_.name] = np_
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

    def _ranking_reference(
        self,
        ranking: ParsedRanking | None,
        supports: list[TargetSpec],
        request: FinderRequest,
        state: LoopState,
        config: FinderConfig,
        notes: list[str],
    ) -> list[TargetSpec]:
        """Add a distance ranking's landmark as a relation-less support, unless it is one already."""
        ref = ranking.reference if ranking is not None and ranking.quantity == "distance" else None
        if ref is None or ref.name.split()[-1] in L.STRUCTURES or config.support_execution == "none":
            return supports
        if any(s.name == ref.name for s in supports):
            return supports
        spec = self._support(ref, request, state, config, with_relation=False)
        if len(supports) >= self.max_supports:
            notes.append(f"ranking reference {ref.name!r} kept in place of support {supports[-1].name!r}")
            supports = supports[: self.max_supports - 1]
        return [*supports, spec]

    def _support(
        self,
        np_: ParsedTarget,
        request: FinderRequest,
        state: LoopState,
        config: FinderConfig,
        with_relation: bool = True,
    ) -> TargetSpec:
        """A support target: its policy from its relation and size (see the module docstring);
        ``with_relation`` False for a ranking's reference (relation None, usage disambiguate)."""
        rel = np_.relation or "near"
        memory = self._memory_position(np_.name, request)
        semantic, mode, usage, value = adaptive_support_policy(
            np_, getattr(self, "_primary_np", None), memory, with_relation
        )
        if mode != "none" and config.support_execution == "global":
            mode = "global"
        elif mode != "none" and config.support_execution == "local":
            mode = "local_after_primary"
        phrases = self._support_phrases(np_.name, state, config)
        relation = RelationSpec(
            type=rel,
            reference=np_.name,
            negated=np_.negated,
            count=np_.count,
            of=np_.of,
            unmarked=np_.unmarked and np_.of is not None,
            either=np_.either,
        )
        return TargetSpec(
            name=np_.name,
            role="support",
            usage=usage,
            phrases=phrases,
            attributes=np_.attributes,
            relation=relation if with_relation else None,
            support_policy=SupportPolicy(
                semantic_type=semantic, execution_mode=mode, expected_value=round(min(1.0, value), 3)
            ),
            said=said_word(np_, np_.name),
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

    def _support_phrases(self, name: str, state: LoopState, config: FinderConfig) -> list[str]:
        """A support's phrases for this loop (module ``finder.plan.hints``): phrases the judge lists
        are used; a support a locked policy leaves out is free, so it is retargeted (its old
        phrases are never restored); with a "phrase"/"both" preference a support not detected
        so far is retargeted; otherwise the previous loop's phrases are kept."""
        default = L.phrases_for(name)
        hints = state.hints if config.feedback and state.loop_index > 0 else None
        if hints is None:
            return default
        prev = state.previous_plan
        prev_phr = next((list(s.phrases) for s in prev.supports if s.name == name), None) if prev else None
        policy = hints.phrase_policy
        listed = _distinct(policy.support_phrases.get(name, []))
        effects = self.hint_effects
        if len(listed) >= 2:
            if prev_phr is not None and [p.lower() for p in listed[:2]] != [p.lower() for p in prev_phr]:
                effects.append(
                    effect("support_retarget", f"'{name}' phrases {prev_phr} -> {listed[:2]} (judge's phrases)")
                )
            return listed[:2]
        seen = any(c.role == "support" and c.target == name for c in state.seen_candidates.values())
        freed = policy.locked and name not in policy.support_phrases and prev_phr is not None
        asked = not policy.locked and hints.preference in ("phrase", "both") and prev_phr is not None and not seen
        if freed or asked:
            assert prev_phr is not None
            new = retarget(name, prev_phr)
            why = "freed by the judge" if freed else f"preference {hints.preference}, not detected so far"
            effects.append(effect("support_retarget", f"'{name}' phrases {prev_phr} -> {new} ({why})"))
            return new
        return prev_phr or default

    def _primary_phrases(
        self, name: str, state: LoopState, config: FinderConfig, notes: list[str], effects: list[HintEffect]
    ) -> list[str]:
        """Phrases for a later loop: a new reading of the word -> its own phrases; locked -> keep;
        preference "phrase"/"both" -> retarget;
        "routing" -> keep (the judge asked to change where, not what); no preference from the
        judge and zero primary detections so far -> retarget."""
        hints, prev = state.hints, state.previous_plan
        prev_phr = prev.primary.phrases if prev is not None and prev.primary.name == name else None
        policy = hints.phrase_policy if hints else None
        if prev is not None and prev.primary.name != name:  # a new reading: its own phrases first
            return L.phrases_for(name)  # (the judge's lock was on the last reading's phrases)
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
        pref = hints.preference if hints is not None else "none"
        if pref in ("phrase", "both") or (zero and pref == "none"):
            given = _distinct(policy.primary_phrases) if policy else []
            used = list(prev_phr or L.phrases_for(name))
            given = [g for g in given if g.lower() not in {u.lower() for u in used}]
            phrases = _distinct(given + retarget(name, used))[:2]
            notes.append(
                f"retargeted primary phrases to {phrases}" + (" (no primary detections so far)" if zero else "")
            )
            effects.append(effect("preference", f"{pref} -> primary phrases {used} -> {phrases}"))
            return phrases
        if pref == "routing":
            effects.append(effect("preference", "routing -> primary phrases kept; the router changes the frames"))
        return list(prev_phr) if prev_phr else L.phrases_for(name)

    # ------------------------------------------------------------------ scopes
    def _hard_scopes(
        self, parsed: ParsedQuery, request: FinderRequest, scene: Scene | None, rooms: list, notes: list[str]
    ) -> tuple[list[Scope], list[str]]:
        """Hard room and floor scopes, and the rooms the query rules out ("not in the bathroom"),
        which are searched last. Mentions are conjoined (``parse.ScopeMention``): each narrows the
        rooms (floors) to those it names too, and two that share none are a conflict
        (RequestError naming both, see the module docstring); a negated one takes its rooms
        out of the others, and all of them is a conflict too."""
        known = sorted(n for n, _, _ in rooms)
        fl_known = scene_floors(scene) if scene is not None else {int(f) for f in parsed.floors if isinstance(f, int)}
        scene_name = scene.name if scene is not None else "(none)"
        floor_set = self._floor_set(parsed, request, scene, fl_known, notes)
        groups = [(f"the requested room {request.room!r}", [request.room])] if request.room else []
        groups += [
            (m.text, m.values)
            for m in parsed.mentions
            if m.kind == "room" and not m.negated and m.values != [request.room]
        ]
        names: list[str] | None = None
        first = ""
        for text, words in groups:
            found: list[str] = []
            for w in words:
                hits = resolve_room(w, rooms)
                if floor_set:
                    hits = [n for n in hits if next(fl for m, _, fl in rooms if m == n) in floor_set | {None}]
                if hits:
                    found += [n for n in hits if n not in found]
                elif not rooms:
                    notes.append(f"room {w!r} requested but the scene has no room information: searching everywhere")
                elif self.unknown_room == "error":
                    raise RequestError(
                        f"room {w!r} is not in scene {scene_name!r}"
                        + (f" on floor(s) {sorted(floor_set)}" if floor_set else ""),
                        f"rooms in this scene: {', '.join(known)}",
                    )
                else:
                    notes.append(f"room {w!r} is not in this scene (rooms: {', '.join(known)}): searching everywhere")
            if not found:
                continue
            if names is None:
                names, first = found, text
            elif not set(names) & set(found):
                raise _conflict(first, text, "one object is in one room", ROOM_FIX)
            else:
                names = [n for n in names if n in found]
        names = names or []
        excluded: list[str] = []
        for m in (m for m in parsed.mentions if m.kind == "room" and m.negated):
            out = [n for w in m.values for n in resolve_room(w, rooms)]
            if not out:
                why = "no such room in this scene" if rooms else "the scene has no room information"
                notes.append(f"{m.text!r} not applied: {why}, nothing to leave out")
            elif names:
                if not set(names) - set(out):
                    raise _conflict(first, m.text, "a clause and its own negation", NEGATION_FIX)
                names = [n for n in names if n not in out]
            else:
                excluded += [n for n in out if n not in excluded]
        if excluded and not names and scene is not None:  # "not in the bathroom": every other room
            names = [n for n in known if n not in excluded]
            said = ", ".join(repr(m.text) for m in parsed.mentions if m.kind == "room" and m.negated)
            if not names:
                raise RequestError(
                    f"{said} rules out every room of scene {scene_name!r}", f"rooms in this scene: {', '.join(known)}"
                )
            notes.append(f"{said}: searching the other rooms ({', '.join(names)})")
            excluded = []
        elif excluded:  # no scene: the rooms are searched last
            notes.append(f"{', '.join(excluded)} searched last (the query says not there)")
        return [Scope(kind="room", name=n, reason="explicit room constraint") for n in names] + [
            Scope(kind="floor", name=str(f), reason="explicit floor constraint") for f in sorted(floor_set)
        ], excluded

    @staticmethod
    def _floor_set(
        parsed: ParsedQuery, request: FinderRequest, scene: Scene | None, fl_known: set[int], notes: list[str]
    ) -> set[int]:
        """The storeys the request and the query's floor mentions allow (empty: any). An upstream
        floor overrides the query's; a storey the scene lacks is refused (RequestError); two
        mentions with no storey in common, or a mention and its negation, are a conflict."""
        scene_name = scene.name if scene is not None else "(none)"
        mentions = [m for m in parsed.mentions if m.kind == "floor"]
        if request.floor is not None:
            if mentions:
                notes.append(f"request floor {request.floor} overrides the floor named in the query")
            groups = [(f"the requested floor {request.floor}", [request.floor])]
            mentions = []
        else:
            groups = [(m.text, m.values) for m in mentions if not m.negated]
        chosen: set[int] | None = None
        first = ""
        for text, specs in groups:
            this = _storeys(specs, text, fl_known, scene_name, notes)
            if not this:
                continue
            if chosen is None:
                chosen, first = this, text
            elif not chosen & this:
                raise _conflict(first, text, "one object is on one floor", FLOOR_FIX)
            else:
                chosen &= this
        floor_set = chosen or set()
        for m in (m for m in mentions if m.negated):
            out = _storeys(m.values, m.text, fl_known, scene_name, None)
            if floor_set:
                if not floor_set - out:
                    raise _conflict(first, m.text, "a clause and its own negation", NEGATION_FIX)
                floor_set -= out
            elif scene is None or not fl_known:
                notes.append(f"{m.text!r} not applied: no floors known to search instead")
            elif not fl_known - out:
                raise RequestError(
                    f"{m.text!r} rules out every floor of scene {scene_name!r}",
                    f"floors in this scene: {', '.join(map(str, sorted(fl_known)))}",
                )
            elif out & fl_known:
                floor_set = fl_known - out
                notes.append(f"{m.text!r}: searching floor(s) {', '.join(map(str, sorted(floor_set)))}")
            else:
                notes.append(f"{m.text!r}: the scene has no such floor, nothing to leave out")
        return floor_set

    def _soft_scopes(
        self,
        primary: ParsedTarget,
        supports: list[ParsedTarget],
        request: FinderRequest,
        hints,
        scene: Scene | None,
        rooms: list,
        hard: list[Scope],
        memory_room,
        explored: list[ExploredConstraint] | None = None,
        effects: list[HintEffect] | None = None,
    ) -> list[Scope]:
        """Likely rooms, strongest first: query modifiers, judge hints, memory, the category prior.
        Rooms under an explored "room" constraint keep a quarter of their weight (searched
        already without a viable answer), so unsearched likely rooms come first."""
        floors = {int(s.name) for s in hard if s.kind == "floor"}
        weights: dict[str, tuple[float, str]] = {}
        effects = effects if effects is not None else []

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
            before = dict(weights)
            add(w, 0.9, "judge suggestion")
            changed = sorted(n for n in weights if before.get(n) != weights[n])
            if changed:
                effects.append(effect("suggested_rooms", f"'{w}' -> soft scope(s) {', '.join(changed)} at weight 0.9"))
        add(memory_room, 0.9, "room of the resolved object")
        key = V.canonical(primary.name) or primary.name
        for hint in request.memory_hints:
            if (V.canonical(hint.label) or V.singular_phrase(hint.label)) == key:
                room = hint.room or (room_at(hint.position, scene) if scene is not None else None)
                add(room, 0.5 + 0.4 * hint.confidence, f"memory: {hint.label} seen there")
        for name in [primary.name, *self._any_of]:  # a choice: where either usually is
            for k, rt in enumerate(V.likely_rooms(name)):
                add(rt, max(0.3, self.prior_weight - 0.1 * k), f"{name} is usually in a {rt}")
        searched = {V.normalize(c.room) for c in explored or [] if c.kind == "room" and c.room}
        lowered = []
        for n, (wt, why) in list(weights.items()):
            rtype = next((t for m, t, _ in rooms if m == n), None)
            if V.normalize(n) in searched or (rtype is not None and V.normalize(rtype) in searched):
                weights[n] = (round(wt / 4, 3), f"{why}; searched already")
                lowered.append(n)
        if lowered:
            effects.append(
                effect("explored_room", f"soft scope(s) {', '.join(sorted(lowered))} down to a quarter weight")
            )
        ranked = sorted(weights.items(), key=lambda kv: (-kv[1][0], kv[0]))[: self.max_soft_scopes]
        return [Scope(kind="room", name=n, weight=round(w, 3), reason=r) for n, (w, r) in ranked]

    def _explored(
        self,
        name: str,
        primary: ParsedTarget,
        request: FinderRequest,
        state: LoopState,
        hints,
        feedback: bool,
        effects: list[HintEffect] | None = None,
    ) -> list[ExploredConstraint]:
        """The previous plan's constraints and the judge's new ones, merged (``merge_explored``),
        plus points at objects already resolved for "another X"."""
        out: list[ExploredConstraint] = []
        if feedback and state.previous_plan is not None:
            out += state.previous_plan.scope_plan.explored_constraints
        n_old = len(out)
        if hints is not None:
            out = merge_explored(out + list(hints.explored_constraints))
            if effects is not None:
                new = constraint_counts(hints.explored_constraints)
                kept = constraint_counts(out)
                for kind, n in sorted(new.items()):
                    effects.append(
                        effect(
                            EXPLORED_KINDS[kind],
                            f"{n} from the judge merged into the scope plan "
                            f"({kept.get(kind, 0)} {kind} constraint(s) now, {n_old} carried before)",
                        )
                    )
        if primary.other:  # "another mug": look away from the mugs already resolved
            for obj in request.resolved_objects:
                if obj.position is not None and (V.canonical(obj.name) or obj.name) == name:
                    out.append(
                        ExploredConstraint(
                            kind="point", center=obj.position, radius=0.3, reason=f"already resolved {obj.name}"
                        )
                    )
        return out

    def _support_share(self, supports: list[TargetSpec], config: FinderConfig) -> int:
        """Frames of the cap kept for candidate-local support detection (local_after_primary)."""
        local = any(
            s.support_policy is not None
            and s.support_policy.execution_mode == "local_after_primary"
            and s.usage != "context_only"
            for s in supports
        )
        if not local or config.frame_cap < 4:
            return 0
        return max(1, int(round(config.frame_cap * self.support_share)))

    @staticmethod
    def _budgets(hard: list[Scope], soft: list[Scope], config: FinderConfig, support: int = 0) -> ScopePlan:
        """Per-scope budgets summing to ``frame_cap``: ``support`` frames (key ``support:local``)
        for candidate-local supports, the rest to the scopes and the global reserve."""
        plan = RulePlanner._scope_budgets(hard, soft, config.frame_cap - support, config)
        if support:
            plan.frame_budgets = {**plan.frame_budgets, SUPPORT_BUDGET_KEY: support}
        return plan

    @staticmethod
    def _scope_budgets(hard: list[Scope], soft: list[Scope], total: int, config: FinderConfig) -> ScopePlan:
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
        primary: TargetSpec,
        supports: list[TargetSpec],
        structure: list[str],
        hard: list[Scope],
        request: FinderRequest,
        ranking: RankingSpec | None = None,
    ) -> list[str]:
        a = primary.attributes
        desc = " ".join(x for x in (a.size, a.color, a.material, primary.name) if x)
        goals = [f"primary: {desc}"]
        goals += [f"attribute: {f} {getattr(a, f)}" for f in ("color", "size", "material") if getattr(a, f)]
        goals += [f"attribute: {o}" for o in a.other]
        if primary.relation is not None:
            goals.append(f"relation: {'not ' if primary.relation.negated else ''}{primary.relation.type}")
        for s in supports:
            if s.usage == "context_only":
                goals.append(f"context: {s.name}")
            elif s.relation is None:
                goals.append(f"reference: {s.name} (ranking)")
            else:
                tag = " (memory)" if s.support_policy and s.support_policy.semantic_type == "memory" else ""
                goals.append(f"relation: {_relation_text(s.relation, s.name)}{tag}")
        if ranking is not None:
            goals.append(f"ranking: {_ranking_text(ranking)}")
        goals += [f"relation: {n}" for n in structure]
        goals += [f"scope: {s.kind} {s.name}" for s in hard]
        goals += [f"memory: {h.label} seen in {h.room}" for h in request.memory_hints if h.room]
        return goals
