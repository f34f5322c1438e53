"""Model-free loop judges: accept / continue / abort with next-loop hints (paper Sec. 3.4).

``evidence`` (default offline judge) follows the rules of the paper's Loop-Judgment
Prompt (Appendix D) over the same four signal families as the LLM judge: the selector's
visual facts, support-relation metrics, room binding and loop-history stability.
Decision order, first match wins:

1. zero primary candidates -> continue (recovery split between scope/frame and phrase,
   preference "both") while budget remains, else abort naming the missing target;
2. every candidate explicitly contradicted (type/colour mismatch, a relation measured as
   violated with its support detected, a local relation's landmark detected nowhere in the
   candidate's own searched views (``facts.landmark_unseen``), wall distance against "against
   the wall", room outside a hard scope) -> continue with routing changes and locked phrases
   (an unseen landmark's phrases freed for one retarget), else abort;
3. several viable candidates while a support target was detected nowhere -> the relation
   evidence is unavailable (never negative); continue once to retarget that support if
   budget remains, otherwise go on to 4;
4. in the first loop, an answer the views do not agree on (split label votes, one view, few of
   the views that show its place, an inconclusive relation, a colour only near the asked one:
   ``finder.verify.corroboration``)
   -> continue, following it up, its confusable categories detected under the target's name;
   one viable candidate clearly strongest (margin, halved when it was also last loop's
   best) -> accept; several indistinguishable ones while a landmark of theirs was seen
   nowhere (and budget remains) -> continue with routing, the ambiguity is not shown yet;
   several indistinguishable ones all satisfying room and relation constraints -> query
   ambiguity, accept the highest-scoring, or the closest fit (``_closest_fit``: the one whose
   colour is clearly closest to an asked colour none shows by name, or the one nearest the
   landmark they all stand near), among those of the category that serves a purpose reading
   clearly best (``_best_serving``: a bed, not a nightstand, for "a place to spend the night");
   members that all fit the plan's group - "one of the twin lamps" - are no ambiguity: any
   member answers; else continue with routing follow-ups while budget remains, else accept the
   best non-contradicted candidate.

It never returns continue at the last loop (``state.loop_index == config.max_loops - 1``).
With config ``ask`` "auto", a final accept or abort between tied candidates becomes the fourth
decision, ``clarify`` (ask which one is meant; ``finder.verify.clarify``).
``heuristic`` is the paper's "Rule Judge" ablation: accept whatever was selected.

Hints name every kind of explored constraint: a "point" per rejected candidate standing alone, a
"region" over a cluster of rejected (or far-behind) candidates, a "room" per soft-scope room
searched with nothing viable found, and one "frames" constraint; deprioritized candidates are the
rejected ones and the viable ones more than twice the margin behind the followed-up group;
suggested rooms are the follow-ups' rooms, or, with nothing viable, the primary's likely rooms
not searched yet. How the next loop reads each field: ``finder.plan.hints``.

PhrasePolicy convention: ``locked`` asks the planner to keep the listed phrases; a target
left out of the policy (a support to retarget) is free for the planner to rephrase.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from collections.abc import Set as AbstractSet
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from finder.config import StageOptions, configure
from finder.evidence.cards import count_progress, missing_choices
from finder.evidence.color import COLOUR_MARGIN, colour_distance
from finder.language import vocab as V
from finder.language.purpose import MARGINS, category_scores
from finder.registry import register
from finder.stages import Judge
from finder.state import (
    EvidenceCard,
    ExploredConstraint,
    FinderRequest,
    HintPreference,
    JudgeDecision,
    LoopContext,
    LoopState,
    NextLoopHints,
    PhrasePolicy,
    SearchPlan,
    SelectionResult,
    TargetSpec,
    Verification,
)
from finder.verify.clarify import Scored, ask_back
from finder.verify.corroboration import (
    check_labels,
    colour_doubt,
    doubts,
    landmark_doubts,
    reports_confusions,
    vote_line,
)
from finder.verify.facts import (
    Contradiction,
    core_constraints_ok,
    find_contradictions,
    landmark_unseen,
    strength,
    too_close_to_call,
)

if TYPE_CHECKING:
    from finder.config import FinderConfig

_REL_STATE = {True: "satisfied", False: "violated", None: "unavailable"}
# how the judge's notes word a retarget (``NextLoopHints.retarget_supports`` records it)
RETARGET_MARK = "retarget support"


@dataclass(frozen=True)
class JudgeThresholds:
    """The evidence judge's confidences. A viable best starts at ``base + per_strength *
    strength`` (strength clipped to [0, 1]; "base" below) and the decision adjusts it."""

    base: float = 0.25  # confidence of a viable best before its strength
    per_strength: float = 0.5  # added per unit of the best's (clipped) strength
    clear_lead: float = 0.15  # accept: added for a clear winner, or a confirmed ranked answer
    stable: float = 0.1  # accept: added when the best was also the previous loop's best
    per_tie: float = 0.05  # accept of an ambiguous query: taken off per further indistinguishable candidate
    unmet_constraints: float = 0.1  # accept at the budget: taken off when the room/relation constraints fail
    continuing: float = 0.5  # continue with a best selected: this share of base
    ranking_continuing: float = 0.6  # continue to confirm a ranked answer against unseen instances: share of base
    colour_only: float = 0.2  # accept at the budget of a candidate contradicted by its colour alone


JUDGE_THRESHOLDS = JudgeThresholds()


class Assessed(NamedTuple):
    key: str
    card: EvidenceCard
    ver: Verification
    score: float
    contra: list[Contradiction]


PROXIMITY = ("near", "beside", "next_to")  # relations a closer landmark fits better
CLOSER_M = 0.05  # a member nearer its landmarks by this much (summed) is the closer fit
CONTACT_M = 0.1  # a member this close to a landmark touches it (lies on it): no "closer" reading
LIGHTER = 1.25  # luminance ratio by which one grey-scale look-alike stands out from the others
_LUMA = np.array([0.2126, 0.7152, 0.0722])


def _closest_fit(group: list[Assessed], colour: str | None = None) -> tuple[Assessed, str]:
    """The member of an ambiguous ``group`` (best first) to accept, and how it was chosen:

    - with an asked ``colour`` no member shows by name, the member whose colour is closer to it by
      ``COLOUR_MARGIN`` than every other's (a white counter in shade reads light gray beside a
      mid-gray one: both "near" white by name, one much closer); with an asked shade of gray all
      members show by name, the one their lightness singles out (``_lightness_pick``);
    - of members that all stand "near" / "beside" / "next to" the same landmark instances, the one
      nearest them (the sum of the measured distances, by ``CLOSER_M``): "the counter by the table"
      is the counter closest to it when two are near. Members measured against different
      instances (each bowl beside its own chair), or one touching its landmark (within
      ``CONTACT_M``: a backpack on the bed is not the one "close to the bed"), are not compared;
    - else the highest-scoring.
    """
    if colour and all(a.ver.color_match != "strong" for a in group):
        ds = [d for a in group if (d := colour_distance(a.card.color_rgb, colour)) is not None]
        if len(ds) == len(group):
            k = min(range(len(group)), key=lambda i: (ds[i], i))
            if all(ds[k] < x - COLOUR_MARGIN for i, x in enumerate(ds) if i != k):
                return group[k], f"the one whose colour is closest to {colour}"
    if colour and all(a.ver.color_match == "strong" for a in group):
        lit = _lightness_pick(group, colour)
        if lit is not None:
            return group[lit], f"the {'lightest' if colour == 'white' else 'darkest'} of them, as {colour} is"

    def reach(a: Assessed) -> tuple[float, tuple[str, ...]] | None:
        """Summed distance to its proximity landmarks and which ones; None: not comparable."""
        rels = [r for r in a.card.support_relations if r.relation in PROXIMITY and not r.negated]
        ds = [r.distance for r in rels if r.satisfied is True and r.distance is not None]
        if not rels or len(ds) != len(rels) or min(ds) < CONTACT_M:
            return None
        return sum(ds), tuple(str(r.support_candidate_key) for r in rels)

    measured = [m for a in group if (m := reach(a)) is not None]
    if len(measured) != len(group) or len({m[1] for m in measured}) > 1:
        return group[0], "the highest-scoring"
    sums = [m[0] for m in measured]
    k = min(range(len(group)), key=lambda i: (sums[i], i))
    if sums[k] < sums[0] - CLOSER_M:
        return group[k], "the one closest to its landmark"
    return group[0], "the highest-scoring"


def _best_serving(group: list[Assessed], target: TargetSpec) -> list[Assessed]:
    """Of tied members whose labels are several of the categories that serve a use ("a place to
    spend the night": bed, nightstand), those of the category that serves it clearly best: its
    score (``purpose.category_scores``) leads every other member's category by half the serving
    margin (``purpose.MARGINS``). Any of them answers when it is the only one seen; seen
    together, the clearly better-serving one is meant. Scores that tie (the lexical measure often
    gives two categories the same) keep the group, as does any other target."""
    if not target.purpose:
        return group
    backend, ranked = category_scores(target.purpose)
    score = {c: s for s, c in ranked}
    cats = [V.canonical(a.card.label) for a in group]
    have = {c: score.get(c, 0.0) for c in cats if c is not None}
    if len(have) < 2:
        return group
    name, best = max(have.items(), key=lambda kv: kv[1])
    lead = min(best - s for c, s in have.items() if c != name)
    if lead < MARGINS[backend] / 2:
        return group
    return [a for a, c in zip(group, cats) if c == name]


def _lightness_pick(group: list[Assessed], colour: str) -> int | None:
    """Of look-alikes all named the asked grey-scale ``colour``, the index of the one its lightness
    singles out: for white the lightest, for gray or black the darkest, when every other member is
    ``LIGHTER`` times lighter (or, for white, darker) in luminance. Shade moves a white counter's
    pixels to a gray name, never a gray counter's to a lighter one than a white counter's; None:
    no member stands out, or the colour is not a shade of gray."""
    if colour not in ("white", "gray", "black") or any(a.card.color_rgb is None for a in group):
        return None
    lum = [float(np.dot(a.card.color_rgb or (0, 0, 0), _LUMA)) for a in group]
    order = sorted(range(len(group)), key=lambda i: (lum[i], i))
    k, rest = (order[-1], order[:-1]) if colour == "white" else (order[0], order[1:])
    lo, hi = (lum[k], min(lum[i] for i in rest)) if colour != "white" else (max(lum[i] for i in rest), lum[k])
    return k if hi >= LIGHTER * max(lo, 1.0) else None


def _last_loop(state: LoopState, config: FinderConfig) -> bool:
    return state.loop_index >= config.max_loops - 1


def _rank_distance(a: Assessed, index: int) -> int:
    """How many ranks a candidate is from the wanted position (large when unranked)."""
    r = a.card.ranking
    return abs(r.position - index) if r is not None and r.position is not None else 10**6


def _rank_value(a: Assessed) -> str:
    r = a.card.ranking
    return f"{r.value:.2f}" if r is not None and r.value is not None else "?"


def _clip(x: float) -> float:
    return min(1.0, max(0.0, x))


class _Viable(NamedTuple):
    """What the rules over viable candidates (3 and 4) share in one ``judge`` call."""

    plan: SearchPlan
    context: LoopContext
    state: LoopState
    config: FinderConfig
    ev: list[Assessed]  # every assessed candidate, strongest first
    viable: list[Assessed]  # those not contradicted
    best: Assessed
    stable: bool  # the best was also the previous loop's best
    margin: float  # the lead of a clear winner (halved when stable)
    base: float  # the best's confidence before the decision (``JudgeThresholds``)
    last: bool  # the last loop of the budget
    missing: list[TargetSpec]  # supports detected nowhere whose retarget was not tried yet


@register("judge", "evidence")
class EvidenceJudge(Judge):
    """Rule judge over verifier facts, relations, room binding and history (see module doc).

    Options: ``margin`` - strength lead that makes a clear winner; ``selector_bonus`` -
    added to the selector's own pick (it saw the images); ``min_radius`` - metres around a
    rejected candidate marked explored; ``thresholds`` - the decisions' confidences
    (``JudgeThresholds``; a mapping of its fields is taken too).
    """

    class Options(StageOptions):
        margin: float = 0.10
        selector_bonus: float = 0.05
        min_radius: float = 0.30
        region_gap: float = 2.0
        thresholds: JudgeThresholds = JUDGE_THRESHOLDS

    def __init__(self, config: EvidenceJudge.Options | None = None, /, **options: Any):
        c = configure(EvidenceJudge.Options, config, options)
        self.margin, self.selector_bonus = float(c.margin), float(c.selector_bonus)
        self.min_radius, self.region_gap = float(c.min_radius), float(c.region_gap)
        thresholds: JudgeThresholds | Mapping[str, float] = c.thresholds  # a mapping of its fields is taken too
        self.thresholds = thresholds if isinstance(thresholds, JudgeThresholds) else JudgeThresholds(**thresholds)

    # ------------------------------------------------------------ evidence
    def assess(self, plan: SearchPlan, context: LoopContext, selection: SelectionResult) -> list[Assessed]:
        """Strength and contradictions of the verified candidates, strongest first (ties by key).

        Only verified candidates can be accepted; without any verification (no shortlist)
        every card is assessed from its own facts, with the visual fields "unclear".
        """
        cards = {c.candidate_key: c for c in context.cards}
        vers = [v for v in selection.verifications if v.candidate_key in cards]
        if not vers:
            vers = [Verification(candidate_key=k) for k in sorted(cards)]
        out, seen = [], set()
        for v in vers:
            if v.candidate_key in seen:  # a verifier may repeat a key: the first verdict counts
                continue
            seen.add(v.candidate_key)
            card = cards[v.candidate_key]
            s = strength(card, v, plan, context) + (self.selector_bonus if v.candidate_key == selection.selected else 0)
            out.append(Assessed(v.candidate_key, card, v, s, find_contradictions(card, v, plan, context)))
        return sorted(out, key=lambda a: (-a.score, a.key))

    @staticmethod
    def missing_supports(plan: SearchPlan, context: LoopContext) -> list[TargetSpec]:
        """Supports meant to be detected that the loop detected nowhere."""
        return [
            s
            for s in plan.supports
            if s.usage in ("detect", "disambiguate")
            and s.support_policy is not None
            and s.support_policy.execution_mode != "none"
            and context.support_detection_summary.get(s.name) == 0
        ]

    @staticmethod
    def retarget_tried(support: TargetSpec, state: LoopState) -> bool:
        """A retarget of ``support`` was already asked for (the last hints'
        ``retarget_supports``), or its phrases already changed."""
        if state.hints is not None and support.name in state.hints.retarget_supports:
            return True
        prev = state.previous_plan
        if prev is not None:
            for s in prev.supports:
                if s.name == support.name and s.phrases != support.phrases:
                    return True
        return False

    # ------------------------------------------------------------ hints
    def _explored(
        self,
        context: LoopContext,
        state: LoopState,
        rejected: list[Assessed],
        plan: SearchPlan | None = None,
        nothing_viable: bool = False,
        weak: list[Assessed] | None = None,
    ) -> list[ExploredConstraint]:
        """Explored constraints of every kind: a "point" per rejected (or weak) candidate standing
        alone, one "region" over a cluster of them (within ``region_gap`` metres of each other),
        "room" for each soft-scope room searched with no viable candidate when nothing viable
        was found at all, and one "frames" constraint with every frame searched so far."""
        out: list[ExploredConstraint] = []
        items = [(a, "; ".join(c.text for c in a.contra) or "weak candidate") for a in [*rejected, *(weak or [])]]
        clusters: list[list[tuple[Assessed, str]]] = []
        for item in items:
            c = item[0].card.centroid
            home = next(
                (cl for cl in clusters if any(math.dist(c, o[0].card.centroid) <= self.region_gap for o in cl)), None
            )
            if home is None:
                clusters.append([item])
            else:
                home.append(item)
        for cl in clusters:
            if len(cl) == 1:
                a, why = cl[0]
                out.append(
                    ExploredConstraint(
                        kind="point",
                        center=a.card.centroid,
                        radius=max(self.min_radius, 0.5 * math.hypot(*a.card.size)),
                        reason=why,
                    )
                )
                continue
            pts = [a.card.centroid for a, _ in cl]
            center = tuple(sum(p[i] for p in pts) / len(pts) for i in range(3))
            radius = max(math.dist(center, p) + 0.5 * math.hypot(*a.card.size) for (a, _), p in zip(cl, pts))
            out.append(
                ExploredConstraint(
                    kind="region",
                    center=(center[0], center[1], center[2]),
                    radius=max(self.min_radius, radius),
                    reason=f"{len(cl)} rejected candidates: {', '.join(a.key for a, _ in cl)}",
                )
            )
        if nothing_viable and plan is not None:
            viable_rooms = {c.room_binding.room for c in context.cards if c.room_binding.room}
            for s in plan.scope_plan.soft_scopes:
                if s.kind == "room" and (s.name not in viable_rooms or rejected):
                    out.append(
                        ExploredConstraint(
                            kind="room", room=s.name, reason=f"searched in loop {state.loop_index}: nothing viable"
                        )
                    )
        frames = sorted(set(state.explored_frames).union(*(c.views for c in context.cards)))
        if frames:
            out.append(
                ExploredConstraint(
                    kind="frames", frame_indices=frames, reason=f"searched up to loop {state.loop_index}"
                )
            )
        return out

    @staticmethod
    def _rooms(plan: SearchPlan, follow: list[Assessed], nothing_viable: bool = False) -> list[str]:
        """Hard-scope rooms bind every loop; otherwise the rooms of the followed-up candidates, or,
        when nothing viable was found, the primary's likely room types not searched this loop."""
        hard = [s.name for s in plan.scope_plan.hard_scopes if s.kind == "room"]
        if hard:
            return hard
        rooms = list(dict.fromkeys(a.card.room_binding.room for a in follow if a.card.room_binding.room))
        if nothing_viable and not rooms:
            searched = [V.normalize(s.name) for s in plan.scope_plan.soft_scopes]
            rooms = [
                rt
                for rt in V.likely_rooms(plan.primary.name)
                if not any(n.startswith(V.normalize(rt)) for n in searched)
            ][:2]
        return rooms

    def _hints(
        self,
        plan: SearchPlan,
        context: LoopContext,
        state: LoopState,
        ev: list[Assessed],
        follow: list[Assessed],
        preference: HintPreference,
        policy: PhrasePolicy,
        notes: list[str],
        nothing_viable: bool = False,
        retarget: Sequence[str] = (),
        check: Sequence[str] = (),
        marks: dict[str, list[str]] | None = None,
        survey: bool = False,
    ) -> NextLoopHints:
        """The next-loop hints; every field is read by the next loop (``finder.plan.hints``).
        Deprioritized: the rejected candidates and viable ones far behind the best (more than
        twice the margin) that are not followed up. ``retarget``: the supports to retarget;
        ``check``: the confusable categories to detect under the primary's name; ``marks``: those
        to detect under each landmark's name; ``survey``: the answer needs instances not seen yet."""
        rejected = [a for a in ev if a.contra]
        viable = [a for a in ev if not a.contra]
        follow_keys = {a.key for a in follow}
        weak = (
            [a for a in viable if a.key not in follow_keys and viable[0].score - a.score > 2 * self.margin]
            if follow
            else []
        )
        return NextLoopHints(
            follow_up_candidates=[a.key for a in follow],
            deprioritized_candidates=[a.key for a in [*rejected, *weak]],
            explored_constraints=self._explored(context, state, rejected, plan, nothing_viable or not viable, weak),
            phrase_policy=policy,
            preference=preference,
            suggested_rooms=self._rooms(plan, follow, nothing_viable or not viable),
            notes=notes,
            retarget_supports=list(retarget),
            check_labels=list(check),
            landmark_checks=dict(marks or {}),
            survey=survey,
        )

    @staticmethod
    def _locked(plan: SearchPlan, free: AbstractSet[str] = frozenset()) -> PhrasePolicy:
        return PhrasePolicy(
            locked=True,
            primary_phrases=list(plan.primary.phrases),
            support_phrases={s.name: list(s.phrases) for s in plan.supports if s.name not in free},
        )

    def _decide(
        self,
        action: str,
        reason: str,
        selected: str | None = None,
        confidence: float = 0.0,
        hints: NextLoopHints | None = None,
    ) -> JudgeDecision:
        return JudgeDecision(
            action=action, reason=reason, selected=selected, confidence=_clip(confidence), hints=hints, judge=self.name
        )

    # ------------------------------------------------------------ stage
    def judge(
        self,
        request: FinderRequest,
        plan: SearchPlan,
        context: LoopContext,
        selection: SelectionResult,
        state: LoopState,
        config: FinderConfig,
    ) -> JudgeDecision:
        last = _last_loop(state, config)
        if not context.cards:  # rule 1: zero primaries
            return self._nothing_detected(plan, context, state, last)
        ev = self.assess(plan, context, selection)
        viable = [a for a in ev if not a.contra]
        if not viable:  # rule 2: primaries exist but all contradicted
            return self._all_contradicted(plan, context, state, ev, last)

        best = viable[0]
        # entries of earlier loops only, in case the loop already recorded this one
        history = [h for h in state.best_history[: state.loop_index] if h]
        stable = bool(history) and history[-1] == best.key
        v = _Viable(
            plan=plan,
            context=context,
            state=state,
            config=config,
            ev=ev,
            viable=viable,
            best=best,
            stable=stable,
            margin=self.margin / 2 if stable else self.margin,
            base=self.thresholds.base + self.thresholds.per_strength * _clip(best.score),
            last=last,
            missing=[s for s in self.missing_supports(plan, context) if not self.retarget_tried(s, state)],
        )
        decision = self._unsettled(v)  # rule 3, and counts not reached yet
        if decision is None and plan.ranking is not None:
            decision = self._ranking(plan, context, state, ev, viable, best, stable, last, v.base, config)
        decision = decision if decision is not None else self._strongest(v)
        # ask back on a tie (config "ask"), judged on the evidence alone (without the selector's bonus)
        bonus = {selection.selected: self.selector_bonus}
        scored = sorted(
            (Scored(a.key, a.score - bonus.get(a.key, 0.0), a.card) for a in viable), key=lambda s: -s.score
        )
        return ask_back(decision, plan, context, scored, self.margin, config)

    def _nothing_detected(self, plan: SearchPlan, context: LoopContext, state: LoopState, last: bool) -> JudgeDecision:
        """Rule 1, zero primaries: split recovery between scope/frame and phrases, or abort."""
        primary, loops = plan.primary.name, state.loop_index + 1
        tried = ", ".join(plan.primary.phrases)
        if last:
            return self._decide(
                "abort",
                f"no '{primary}' candidates detected in loop {state.loop_index} "
                f"(phrases: {tried}); loop budget of {loops} loop(s) exhausted",
            )
        hints = self._hints(
            plan,
            context,
            state,
            [],
            [],
            "both",
            PhrasePolicy(locked=False),
            [f"primary '{primary}' not detected with phrases: {tried}"],
            nothing_viable=True,
        )
        return self._decide(
            "continue",
            f"no '{primary}' candidates detected in loop {state.loop_index}; retrying with new frames and phrases",
            hints=hints,
        )

    def _all_contradicted(
        self, plan: SearchPlan, context: LoopContext, state: LoopState, ev: list[Assessed], last: bool
    ) -> JudgeDecision:
        """Rule 2, every candidate contradicted: keep the phrases, change where we look; at the
        last loop accept one contradicted by colour alone (a weak pixel estimate), else abort."""
        primary = plan.primary.name
        why = "; ".join(f"{a.key}: {', '.join(c.text for c in a.contra)}" for a in ev)
        if last:
            colour_only = [a for a in ev if all(c.kind == "colour" for c in a.contra)]
            if colour_only:  # colour is a pixel estimate under shading: weak, not decisive, at the end
                best = max(colour_only, key=lambda a: (a.score, a.key))
                return self._decide(
                    "accept",
                    f"loop budget exhausted; no candidate matched the colour, "
                    f"accepting {best.key} whose only contradiction is colour "
                    f"({', '.join(c.text for c in best.contra)}; {self._summary(best)})",
                    best.key,
                    self.thresholds.colour_only,
                )
            return self._decide(
                "abort",
                f"loop budget exhausted; every '{primary}' candidate is contradicted ({why})",
                confidence=0.0,
            )
        # a landmark detected nowhere, not even in the candidates' own views: its phrases are
        # retargeted once (a detector may miss it under one phrase and not under its synonym)
        unseen = {r.support_target for a in ev for r in a.card.support_relations if landmark_unseen(a.card, r, context)}
        free = sorted(s.name for s in plan.supports if s.name in unseen and not self.retarget_tried(s, state))
        hints = self._hints(
            plan,
            context,
            state,
            ev,
            [],
            "routing",
            self._locked(plan, set(free)),
            [f"{len(ev)} '{primary}' candidate(s) contradicted"]
            + [f"{RETARGET_MARK} '{n}': not seen in the candidates' own views" for n in free],
            retarget=free,
        )
        return self._decide(
            "continue",
            f"all {len(ev)} verified '{primary}' candidate(s) contradicted ({why}); searching other frames",
            hints=hints,
        )

    def _follow_up(
        self,
        v: _Viable,
        reason: str,
        pref: HintPreference,
        policy: PhrasePolicy,
        notes: list[str],
        retarget: Sequence[str] = (),
    ) -> JudgeDecision:
        """Continue with the viable shortlist followed up, the best one kept as selected."""
        follow = v.viable[: v.config.shortlist_size]
        hints = self._hints(v.plan, v.context, v.state, v.ev, follow, pref, policy, notes, retarget=retarget)
        confidence = self.thresholds.continuing * v.base
        return self._decide("continue", reason, selected=v.best.key, confidence=confidence, hints=hints)

    def _look_again(self, v: _Viable, reason: str, notes: list[str]) -> JudgeDecision:
        """Follow the shortlist up from other frames, phrases kept."""
        return self._follow_up(v, reason, "routing", self._locked(v.plan), notes)

    def _unsettled(self, v: _Viable) -> JudgeDecision | None:
        """Rule 3 (several viable while a support was detected nowhere: retarget it once), a
        leader whose count of a support is not reached yet, and a leader whose group ("one of the
        pair") is undecided: no group of the stated size seen yet; None: none applies."""
        if len(v.viable) > 1 and v.missing and not v.last:  # relation evidence unavailable, not negative
            names = ", ".join(f"'{s.name}'" for s in v.missing)
            pref: HintPreference = (
                "phrase"
                if any(s.support_policy is not None and s.support_policy.execution_mode == "global" for s in v.missing)
                else "routing"
            )
            return self._follow_up(
                v,
                f"support {names} not detected anywhere, so relations are "
                f"unavailable for {len(v.viable)} viable candidates; retargeting support detection",
                pref,
                self._locked(v.plan, {s.name for s in v.missing}),
                [f"{RETARGET_MARK} '{s.name}': not detected with phrases {', '.join(s.phrases)}" for s in v.missing],
                retarget=[s.name for s in v.missing],
            )
        best = v.best
        unsettled = [r.support_target for r in best.card.support_relations if count_progress(r) > 0]
        if unsettled and not v.last:  # "with three books": fewer seen so far; look at its surroundings again
            return self._look_again(
                v,
                f"{best.key} leads but its count of {', '.join(unsettled)} is not settled; "
                "looking at the candidates again from other frames",
                [f"count of '{name}' not reached yet on {best.key}" for name in unsettled],
            )
        spec, member = v.plan.group, best.card.group
        if spec is not None and spec.strict and member is not None and member.satisfied is None and not v.last:
            # "one of the pair of mugs" and no group of the stated size seen yet: the leader's group is
            # undecided (``finder.evidence.groups``), so fresh frames look for members not seen yet
            why = f"{best.key} leads but no group for '{spec.word or spec.kind}' is seen yet ({member.reason})"
            hints = self._hints(
                v.plan, v.context, v.state, v.ev, [], "routing", self._locked(v.plan), [why], survey=True
            )
            return self._decide(
                "continue",
                f"{why}; looking for members not seen yet",
                best.key,
                self.thresholds.continuing * v.base,
                hints,
            )
        return None

    def _strongest(self, v: _Viable) -> JudgeDecision:
        """Rule 4: a clear winner, an ambiguity not shown yet or of the query, more views, or at
        the last loop the best non-contradicted candidate."""
        t, best, viable, context = self.thresholds, v.best, v.viable, v.context
        group = [a for a in viable if best.score - a.score < v.margin]
        stable_note = "; also best in the previous loop" if v.stable else ""
        doubted = self._corroborate(v, group)
        if doubted is not None:
            return doubted
        if len(group) == 1:
            lead = (
                f"lead {best.score - viable[1].score:.2f} over {viable[1].key}"
                if len(viable) > 1
                else "the only viable candidate"
            )
            return self._decide(
                "accept",
                f"{best.key} is strongest (score {best.score:.2f}, {lead}; {self._summary(best)}){stable_note}",
                best.key,
                v.base + t.clear_lead + (t.stable if v.stable else 0),
            )
        keys = ", ".join(a.key for a in group)
        member = self._any_member(v, group, keys)
        if member is not None:
            return member
        unseen = sorted(
            {r.support_target for a in group for r in a.card.support_relations if r.source == "unavailable"}
        )
        if unseen and not v.last and not v.missing:  # the landmark was seen nowhere: ambiguity is not shown yet
            return self._look_again(
                v,
                f"candidates {keys} are indistinguishable while {', '.join(repr(u) for u in unseen)} "
                "has not been seen; looking from other frames",
                [f"landmark '{u}' not seen yet" for u in unseen],
            )
        if all(core_constraints_ok(a.card, context) for a in group):
            serving = _best_serving(group, v.plan.primary)
            pick, how = _closest_fit(serving, v.plan.primary.attributes.color)
            if len(serving) < len(group):
                how = f"{how} of the category that serves '{v.plan.primary.purpose}' best,"
            return self._decide(
                "accept",
                f"{len(group)} candidates ({keys}) are indistinguishable and all satisfy "
                f"the room/relation constraints: query ambiguity, accepting {how} {pick.key}",
                pick.key,
                v.base + (t.stable if v.stable else 0) - t.per_tie * (len(group) - 1),
            )
        if not v.last:
            hints = self._hints(
                v.plan,
                context,
                v.state,
                v.ev,
                group,
                "routing",
                self._locked(v.plan),
                [f"follow up {keys}: scores within {v.margin:.2f}"],
            )
            return self._decide(
                "continue",
                f"candidates {keys} are within {v.margin:.2f} and not all satisfy "
                "the room/relation constraints; gathering more views",
                best.key,
                t.continuing * v.base,
                hints,
            )
        return self._decide(
            "accept",
            f"loop budget exhausted; accepting the best non-contradicted candidate {best.key} ({self._summary(best)})",
            best.key,
            v.base - (0 if core_constraints_ok(best.card, context) else t.unmet_constraints),
        )

    def _corroborate(self, v: _Viable, members: list[Assessed]) -> JudgeDecision | None:
        """In the first loop, an answer the views do not agree on (``finder.verify.corroboration``)
        is followed up instead: fresh views of the doubted candidates, and the target's confusable
        categories detected under its name when their votes split or few views detected them.
        None: the first loop is over, the budget is spent, or every member is corroborated."""
        if v.state.loop_index > 0 or v.last:
            return None
        confusions = reports_confusions(v.config)
        marks: dict[str, list[str]] = {}
        doubted = []
        for a in members:
            lms = landmark_doubts(v.plan, a.card, v.context.landmarks, confusions)
            for name, (_, cs) in lms.items():
                marks[name] = list(dict.fromkeys([*marks.get(name, []), *cs]))
            said = doubts(a.card) + [w for w, _ in lms.values()] + colour_doubt(v.plan, a.ver)
            if said:
                doubted.append((a, said))
        if not doubted:
            return None
        check = check_labels(v.plan, [a.card for a, _ in doubted])
        notes = [f"corroborate {a.key}: {'; '.join(why)}" for a, why in doubted]
        notes += [f"check confusable '{c}' under '{v.plan.primary.name}'" for c in check]
        notes += [f"check confusable '{c}' as the landmark '{n}'" for n, cs in marks.items() for c in cs]
        hints = self._hints(  # the whole group followed up: the doubt is about telling them apart too
            v.plan, v.context, v.state, v.ev, members, "routing", self._locked(v.plan), notes, check=check, marks=marks
        )
        why = "; ".join(f"{a.key} {', '.join(w)}" for a, w in doubted)
        return self._decide(
            "continue",
            f"the views do not agree on the answer yet ({why}); looking again"
            + (f", also detecting {', '.join(repr(c) for c in check)}" if check else "")
            + "".join(f", checking {', '.join(repr(c) for c in cs)} as the landmark {n!r}" for n, cs in marks.items()),
            v.best.key,
            self.thresholds.continuing * v.base,
            hints,
        )

    def _any_member(self, v: _Viable, group: list[Assessed], keys: str) -> JudgeDecision | None:
        """A query for one of a group ("one of the twin lamps", "either of the two mugs") is
        answered by any member that fits: indistinguishable candidates that all fit it and the
        room / relation constraints are no ambiguity, the highest-scoring is accepted. None: the
        plan names no such group, or one of them does not fit (``finder.evidence.groups``)."""
        spec = v.plan.group
        if spec is None or spec.kind == "only" or not spec.strict:  # "the only lamp": two that fit are ambiguous
            return None
        if not all(a.card.group is not None and a.card.group.satisfied for a in group):
            return None
        if not all(core_constraints_ok(a.card, v.context) for a in group):
            return None
        t = self.thresholds
        return self._decide(
            "accept",
            f"{len(group)} candidates ({keys}) are members of the group '{spec.word or spec.kind}' and satisfy "
            f"the room/relation constraints: any member answers, accepting the highest-scoring {v.best.key} "
            f"({self._summary(v.best)})",
            v.best.key,
            v.base + t.clear_lead + (t.stable if v.stable else 0),
        )

    def _ranking(
        self,
        plan: SearchPlan,
        context: LoopContext,
        state: LoopState,
        ev: list[Assessed],
        viable: list[Assessed],
        best: Assessed,
        stable: bool,
        last: bool,
        base: float,
        config: FinderConfig,
    ) -> JudgeDecision | None:
        """Superlatives, comparatives and ordinals (rule 4 for a ranking plan).

        The wanted-position candidate too close to call against a neighbour -> continue for
        more views, and at the last loop report the ambiguity (abort) instead of guessing. A
        clear ranked answer is accepted once it is confirmed: a comparative whose group is
        complete ("the smaller of the two"), or a winner that was also last loop's best; else
        one more loop looks for instances of the category not yet seen (a loop with nothing
        left to look at accepts it). None: the ranking does not decide, the general rules do.
        """
        spec, rk = plan.ranking, best.card.ranking
        if spec is None or rk is None or rk.position != spec.index:
            return None
        word = spec.word or f"{spec.order} {spec.quantity}"
        if too_close_to_call(best.card, plan):
            close = [a for a in viable if _rank_distance(a, spec.index) <= 1]
            vals = ", ".join(f"{a.key} {_rank_value(a)}" for a in close)
            why = f"'{word}' is too close to call by {spec.quantity} ({vals}; margin {rk.margin:.2f})"
            if last:
                return self._decide("abort", f"{why}: reporting the ambiguity rather than guessing", confidence=0.0)
            # two of a group tie by symmetry ("the lone toy": each is the other's nearest): only a
            # member not seen yet decides, so the next loop looks elsewhere, not at these two again
            unseen = spec.quantity in ("isolation", "centrality") and rk.n_ranked <= 2
            notes = [f"ranking ambiguous: {why}" + ("; looking for members not seen yet" if unseen else "")]
            follow = [] if unseen else close
            hints = self._hints(plan, context, state, ev, follow, "routing", self._locked(plan), notes, survey=unseen)
            return self._decide(
                "continue", f"{why}; gathering more views", best.key, self.thresholds.continuing * base, hints
            )
        missing = missing_choices([a.card for a in ev], plan)
        if missing and not last:  # "which is taller, the clock or the book?" with no clock seen yet
            why = f"no {' / '.join(missing)} seen yet: the choice between {', '.join([plan.primary.name, *plan.primary.any_of])} is not compared"
            hints = self._hints(plan, context, state, ev, [], "routing", self._locked(plan), [why])
            return self._decide("continue", why, best.key, self.thresholds.continuing * base, hints)
        complete = spec.group is not None and rk.n_ranked >= spec.group
        if complete or stable or last:
            how = (
                "the group is complete"
                if complete
                else ("confirmed over two loops" if stable else "loop budget reached")
            )
            return self._decide(
                "accept",
                f"{best.key} is the '{word}' one: {rk.reason} ({how}; {self._summary(best)})",
                best.key,
                base + self.thresholds.clear_lead,
            )
        hints = self._hints(
            plan,
            context,
            state,
            ev,
            [best],
            "routing",
            self._locked(plan),
            [f"ranking: confirm '{word}' {best.key} against instances not yet seen"],
        )
        return self._decide(
            "continue",
            f"{best.key} is the '{word}' one of {rk.n_ranked} seen so far; looking for unseen instances",
            best.key,
            self.thresholds.ranking_continuing * base,
            hints,
        )

    @staticmethod
    def _summary(a: Assessed) -> str:
        parts = [f"type {a.ver.object_type_match}"]
        if a.ver.color_match != "unclear":
            parts.append(f"colour {a.ver.color_match}")
        for r in a.card.support_relations:
            parts.append(f"{r.relation} {r.support_target} {_REL_STATE[r.satisfied]}")
        if a.card.room_binding.room:
            parts.append(f"room {a.card.room_binding.room}")
        if vote_line(a.card):
            parts.append(vote_line(a.card))
        return ", ".join(parts)


@register("judge", "heuristic")
class HeuristicJudge(Judge):
    """The "Rule Judge" ablation: accept any selection; else continue while budget remains, else abort."""

    class Options(StageOptions):
        """No options."""

    def judge(
        self,
        request: FinderRequest,
        plan: SearchPlan,
        context: LoopContext,
        selection: SelectionResult,
        state: LoopState,
        config: FinderConfig,
    ) -> JudgeDecision:
        if selection.selected:
            card = next((c for c in context.cards if c.candidate_key == selection.selected), None)
            return JudgeDecision(
                action="accept",
                reason=f"selector chose {selection.selected}",
                selected=selection.selected,
                confidence=card.detection_score if card else 0.5,
                judge=self.name,
            )
        if not _last_loop(state, config):
            return JudgeDecision(
                action="continue",
                reason="no candidate selected; budget remains",
                hints=NextLoopHints(notes=["no candidate selected"]),
                judge=self.name,
            )
        return JudgeDecision(
            action="abort",
            reason=f"no '{plan.primary.name}' candidate selected; loop budget exhausted",
            judge=self.name,
        )
