"""Evidence cards: one per primary candidate, plus the loop context the selector and judge read.

A card summarises candidate-local measurements (size, height above the floor, distance to
the nearest wall), visual cues (colour of its pixels in representative views), support
relations measured in 3D against each support target's candidates, with the source of that
evidence (detected / memory / unavailable / geometry), and the room binding (paper Sec. 3.3,
Appendix A "Candidate formation and evidence cards").

Candidate points: the cards need only boxes, except the colour cue, which is most precise
from the candidate's own points. Pass them as ``build(..., points=builder.points)`` or set
``GeometricEvidenceBuilder.points``; without them colour is sampled from the view's depth
pixels inside the candidate's (shrunk) box.

``rank_score`` in [0, 1] (used by the typed selection planner)::

    0.25 detection score + 0.20 label similarity + 0.25 relation term + 0.15 room term
    + 0.10 colour term + 0.05 views term [+ 0.40 ranking term, only when the plan ranks]

normalised by the sum of the weights used.
relation term: mean over the card's relations of 1 satisfied, 0 measured as not satisfied,
0.5 unknown (support undetected, memory-only or unmeasurable; a count not reached yet adds 0.4
times the share seen, ``count_progress``); 0.5 without relations.
room term: with hard scopes 1 inside / 0 outside / 0.5 unknown; else with soft scopes 1
inside, 0.5 otherwise; else 0.5. colour term: 1 strong / 0.5 partial or unclear / 0
mismatch against the requested colour; 0.5 when none is requested. views term:
min(n_views, 5) / 5 - an object seen repeatedly is less likely a one-frame false positive.
ranking term (``finder.evidence.ranking``): 1 at the wanted position of a superlative,
comparative or ordinal, 0 ranked elsewhere, 0.5 unranked.

Each card also carries the candidate's measured ``quantities`` (volume, height, top,
bottom, length, footprint; ``finder.evidence.ranking.box_quantities``) and every relation
its pair quantities (``finder.evidence.relations.pair_metrics``). A negated relation ("not
on the shelf") is satisfied when no support candidate bears the relation out; a counted one
("with two chairs") when exactly that many do (``exact_count``).

Which landmark candidates a relation is measured against: those whose label names the
landmark's category when there are any (``named_supports``: the cup a "mug" prompt also
returned is no mug), of its colour when one is named (``coloured_supports``), and for
nearness (near / beside / next to) those in the target's room when the scene has room
footprints: a landmark only in other rooms, behind a wall, leaves nearness unknown
(``metrics["other_room"]``), never satisfied.
"""

from __future__ import annotations

import importlib
import re
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from pydantic import field_validator

from finder.config import StageOptions, configure
from finder.evidence import chains
from finder.evidence import groups as grp
from finder.evidence import ranking as rk
from finder.evidence import relations as rel
from finder.evidence.color import candidate_color
from finder.evidence.rooms import (
    FloorEstimator,
    bind_room,
    footprint_rooms,
    room_info,
    same_room,
    usable_rooms,
    wall_distance,
    walls,
)
from finder.language import relations as R
from finder.language import vocab as V
from finder.language.kinds import KIND_SIMILARITY, kind_of
from finder.language.purpose import serves_loosely
from finder.language.vocab import colour_level
from finder.registry import register
from finder.stages import EvidenceBuilder
from finder.state import (
    Candidate,
    EvidenceCard,
    FinderRequest,
    LoopContext,
    RoomBinding,
    ScopePlan,
    SearchPlan,
    SupportRelationEvidence,
    TargetSpec,
    Vec3,
)
from finder.timing import section

if TYPE_CHECKING:
    from finder.config import FinderConfig
    from finder.scene import Scene

RANK_WEIGHTS = {
    "detection": 0.25,
    "label": 0.20,
    "relation": 0.25,
    "room": 0.15,
    "color": 0.10,
    "views": 0.05,
    "ranking": 0.40,
}
_COLOR_TERM = {"strong": 1.0, "partial": 0.5, "weak": 0.25, "unclear": 0.5, "mismatch": 0.0}
# where a relation's landmark candidates came from (``SupportRelationEvidence.source``)
LandmarkSource = Literal["detected", "memory", "recalled"]


def _tokens(s: str) -> list[str]:
    return [
        w[:-1] if len(w) > 3 and w.endswith("s") and not w.endswith("ss") else w
        for w in re.findall(r"[a-z0-9]+", s.lower())
    ]


def default_label_similarity(label: str, name: str) -> float:
    """1 for equal names; 0.8 when the head nouns (last words) agree ("coffee mug" / "mug");
    else the word overlap (Jaccard). Plurals fold to singular."""
    a, b = _tokens(label), _tokens(name)
    if not a or not b:
        return 0.0
    if a == b:
        return 1.0
    jac = len(set(a) & set(b)) / len(set(a) | set(b))
    return max(jac, 0.8 if a[-1] == b[-1] else 0.0)


def exact_count(yes: int, unsure: int, wanted: int) -> bool | None:
    """Whether "the table with two chairs" holds: exactly ``wanted`` supports satisfy the
    relation (``yes`` clearly, ``unsure`` borderline). More than wanted is false, as people mean
    the count exactly; none at all is false, as for the relation without a count; fewer is
    unknown, not false, as a detector misses small objects and the frames seen so far may not
    show them all; None too while the borderline ones could still make it true or false."""
    if yes > wanted or yes + unsure == 0:
        return False
    return True if yes == wanted and unsure == 0 else None


def count_progress(r: SupportRelationEvidence) -> float:
    """For a count not settled yet ("with three books", two seen so far): the share of the count
    seen, in [0, 1); 0 for any other relation. Ranks the nearest count first among unknowns."""
    m = r.metrics
    if r.satisfied is not None or "count_wanted" not in m or m["count_wanted"] <= 0:
        return 0.0
    return min(m.get("count_satisfying", 0.0), m["count_wanted"] - 1) / m["count_wanted"]


def _resolve(fn: Callable[[str, str], float] | str | None) -> Callable[[str, str], float]:
    if fn is None:
        return default_label_similarity
    if isinstance(fn, str):  # "package.module:function", so a config file can name one
        mod, _, attr = fn.partition(":")
        return getattr(importlib.import_module(mod), attr)
    return fn


def seen_times(scene: Scene, cand: Candidate) -> dict[str, float | None]:
    """``first_seen`` / ``last_seen``: the earliest and latest timestamp of the frames that detected
    the candidate (None when the frames carry no time)."""
    ts = [scene.frame(f).timestamp for f in set(cand.frame_indices) if scene.has_frame(f)]
    times = [t for t in ts if t is not None]
    return {"first_seen": min(times, default=None), "last_seen": max(times, default=None)}


# a label of the category a phrase names in the lexicon ("screen" -> tv) or of a neighbour of it:
# the level at which the lexical detector reports it (``finder.language.textsim``), so a card never
# calls a mismatch what the detector found for that phrase
RELATED_SIMILARITY = 0.75


def _offered(label: str, name: str) -> bool:
    """Whether a card labelled ``label`` is of the offered category ``name`` (or a kind of it)."""
    return V.canonical(label) == V.canonical(name) or kind_of(label, name) or V.related(label, name)


def missing_choices(cards: list[EvidenceCard], plan: SearchPlan) -> list[str]:
    """The objects a choice question names (``TargetSpec.any_of``) of which no card is ranked."""
    if not plan.primary.any_of or plan.ranking is None:
        return []
    ranked = [c for c in cards if c.ranking is not None and c.ranking.position is not None]
    names = [plan.primary.name, *plan.primary.any_of]
    return [n for n in names if not any(_offered(c.label, n) for c in ranked)]


def _choice_complete(cards: list[EvidenceCard], plan: SearchPlan) -> list[EvidenceCard]:
    """A choice question compares the objects it names: while one of them has no ranked card, no
    ranking is decisive ("which is taller, the clock or the book?" with no clock seen yet is not
    answered by the one book; the judge looks on, ``missing_choices``), and the cards say which
    is missing."""
    missing = missing_choices(cards, plan)
    if not missing:
        return cards
    why = f"; no {' / '.join(missing)} seen yet: the choice is not compared"
    return [
        c.model_copy(
            update={"ranking": c.ranking.model_copy(update={"decisive": None, "reason": c.ranking.reason + why})}
        )
        if c.ranking is not None and c.ranking.position is not None
        else c
        for c in cards
    ]


def either_place(plan: SearchPlan, evidence: list[SupportRelationEvidence]) -> list[SupportRelationEvidence]:
    """Landmarks said as alternatives ("on the desk or the nightstand": ``RelationSpec.either``):
    the target need meet one of them. While one of them holds or is not measured, the others'
    failures are unknown (``satisfied`` None, ``metrics["either"]`` 1), no contradiction; when
    every one of them fails, they stay false."""
    groups: dict[str, set[str]] = {}
    for s in plan.supports:
        if s.relation is not None and s.relation.either:
            groups.setdefault(s.relation.either, {s.relation.either}).add(s.name)
    out = list(evidence)
    for names in groups.values():
        held = [e.satisfied for e in out if e.support_target in names]
        if False in held and (True in held or None in held):
            out = [
                e.model_copy(update={"satisfied": None, "metrics": {**e.metrics, "either": 1.0}})
                if e.support_target in names and e.satisfied is False
                else e
                for e in out
            ]
    return out


def label_similarity(fn: Callable[[str, str], float], label: str, target: TargetSpec) -> float:
    """Best similarity of a detector label to the target's name or phrases, in [0, 1]; with other
    categories that answer as well (``TargetSpec.any_of``), the best over them all."""
    names = [target.name, *target.phrases, *target.any_of, *([target.said] if target.said else [])]
    if label.strip().lower() in {n.strip().lower() for n in names}:
        return 1.0
    sim = float(min(1.0, max(0.0, max(fn(label, n) for n in names))))
    if any(V.related(label, n) for n in names):  # "tv" for the phrase "screen": the detector's level
        sim = max(sim, RELATED_SIMILARITY)
    kind = any(kind_of(label, n) for n in (target.name, *target.any_of))
    if target.purpose and not kind:  # a label that serves the use as well: "mug" for "to drink tea out of"
        have = V.canonical(label)
        kind = have is not None and serves_loosely(target.purpose, have)
    return max(sim, KIND_SIMILARITY) if kind else sim  # an armchair for "chair"


@register("evidence", "geometric")
class GeometricEvidenceBuilder(EvidenceBuilder):
    """Evidence cards from candidate geometry, colour, 3D support relations and room geometry.

    Options: relation thresholds (metres; see ``finder.evidence.relations.RelationThresholds``)
    ``contact_gap``, ``near_gap``, ``beside_gap``, ``wall_gap``; ``color_views`` - views
    sampled for colour; ``room_margin`` - a centroid this close outside a room footprint
    still binds to it; ``label_similarity`` - a callable ``(label, name) -> [0, 1]`` or a
    ``"module:function"`` string (default: word overlap); ``rank_weights`` - overrides of
    ``RANK_WEIGHTS``.
    """

    class Options(StageOptions):
        contact_gap: float = 0.10
        near_gap: float = 0.75
        beside_gap: float = 0.4
        wall_gap: float = 0.25
        color_views: int = 3
        room_margin: float = 0.3
        label_similarity: Callable[[str, str], float] | str | None = None
        rank_weights: dict[str, float] | None = None

        @field_validator("rank_weights")
        @classmethod
        def _known_terms(cls, v: dict[str, float] | None) -> dict[str, float] | None:
            unknown = set(v or {}) - set(RANK_WEIGHTS)
            if unknown:
                raise ValueError(f"unknown terms {sorted(unknown)}; known: {sorted(RANK_WEIGHTS)}")
            return v

    def __init__(self, config: GeometricEvidenceBuilder.Options | None = None, /, **options: Any):
        c = configure(GeometricEvidenceBuilder.Options, config, options)
        self.thresholds = rel.RelationThresholds(
            contact_gap=c.contact_gap, near_gap=c.near_gap, beside_gap=c.beside_gap, wall_gap=c.wall_gap
        )
        self.color_views = int(c.color_views)
        self.room_margin = float(c.room_margin)
        self.similarity = _resolve(c.label_similarity)
        unknown = set(c.rank_weights or {}) - set(RANK_WEIGHTS)
        if unknown:
            raise ValueError(f"rank_weights: unknown terms {sorted(unknown)}; known: {sorted(RANK_WEIGHTS)}")
        self.weights = {**RANK_WEIGHTS, **(c.rank_weights or {})}
        self.points: Mapping[str, np.ndarray] | None = None  # candidate key -> (N, 3), optional
        self._floors: tuple[tuple, FloorEstimator] | None = None  # per-scene cache

    # ------------------------------------------------------------ stage
    def build(
        self,
        scene: Scene,
        request: FinderRequest,
        plan: SearchPlan,
        primaries: list[Candidate],
        supports: dict[str, list[Candidate]],
        loop_index: int,
        config: FinderConfig,
        points: Mapping[str, np.ndarray] | None = None,
    ) -> LoopContext:
        """Cards for ``primaries`` (best ``rank_score`` first) and the loop's support summaries."""
        pts = points if points is not None else self.points
        summary = {s.name: len(supports.get(s.name, [])) for s in plan.supports}
        cards, notes = [], []
        ref = plan.ranking.reference if plan.ranking is not None else None
        for s in plan.supports:
            if (s.relation is not None or s.name == ref) and not supports.get(s.name) and not self._memory(request, s):
                what = s.relation.type if s.relation is not None else "distance"
                notes.append(f"support '{s.name}' not detected: {what} evidence unavailable")
        if plan.primary.attributes.other:  # parts, texture, "made of oak": counted as unknown, never against
            notes.append(f"unverifiable: {', '.join(plan.primary.attributes.other)} (unknown evidence)")
        all_bottoms = [c.bbox_min[2] for c in primaries] + [c.bbox_min[2] for cs in supports.values() for c in cs]
        supports = self.named_supports(supports)
        with section("evidence.color"):
            supports = self.coloured_supports(scene, plan, supports, pts)
        rooms = footprint_rooms(scene, [*primaries, *(c for cs in supports.values() for c in cs)])
        for cand in primaries:
            card = self.card(scene, request, plan, cand, supports, pts, min(all_bottoms, default=None), rooms)
            cards.append(card)
            for r in card.support_relations:
                notes.append(self._summary(card.candidate_key, r))
        if plan.ranking is not None:
            with section("evidence.ranking"):
                cards, ranked_notes = self.rank(scene, request, plan, cards, primaries, supports)
            notes.extend(ranked_notes)
        if plan.group is not None:  # "one of the twin lamps": each card's group (``finder.evidence.groups``)
            cards = grp.group_cards(plan.group, cards, {c.key: c for c in primaries}, plan.primary.name)
            notes.extend(f"{c.candidate_key}: {c.group.reason}" for c in cards if c.group is not None)
        cards.sort(key=lambda c: (-c.rank_score, c.candidate_key))
        return LoopContext(
            loop_index=loop_index,
            query=request.query,
            primary=plan.primary.name,
            cards=cards,
            support_detection_summary=summary,
            relation_summaries=notes,
            room_info=room_info(scene),
        )

    @staticmethod
    def named_supports(supports: dict[str, list[Candidate]]) -> dict[str, list[Candidate]]:
        """A landmark is measured against the candidates whose label names its category (or a
        kind of it) when there are any: a detector prompted with "mug" also returns the cups
        beside it, and "next to the mug" is not next to a cup. A detector whose labels are its
        prompts (every candidate named "mug") keeps all of them, and so does a landmark whose
        word is no category of ours."""
        out = dict(supports)
        for name, cands in supports.items():
            cat = V.canonical(name)
            if cat is None:
                continue
            named = [c for c in cands if V.canonical(c.label) == cat or kind_of(c.label, cat)]
            out[name] = named or cands
        return out

    def coloured_supports(
        self,
        scene: Scene,
        plan: SearchPlan,
        supports: dict[str, list[Candidate]],
        points: Mapping[str, np.ndarray] | None,
    ) -> dict[str, list[Candidate]]:
        """A landmark named with a colour ("next to the black nightstand") is measured against the
        landmark candidates whose colour does not contradict it; when every one does, against all
        of them (a colour is a pixel estimate under shading: weak evidence, never the only one)."""
        wanted: dict[str, set[str]] = {}
        for s in plan.supports:
            wanted.setdefault(s.name, set()).add(s.attributes.color or "")
        out = dict(supports)
        for name, colours in wanted.items():
            if len(colours) != 1 or not next(iter(colours)) or not supports.get(name):
                continue  # no colour, or two landmarks of one name with different colours
            want = next(iter(colours))
            keep = []
            for c in supports[name]:
                have, _ = candidate_color(scene, c, list(c.representative_views)[: self.color_views], points)
                if colour_level(have, want) != "mismatch":
                    keep.append(c)
            out[name] = keep or supports[name]
        return out

    def rank(
        self,
        scene: Scene,
        request: FinderRequest,
        plan: SearchPlan,
        cards: list[EvidenceCard],
        primaries: list[Candidate],
        supports: dict[str, list[Candidate]],
    ) -> tuple[list[EvidenceCard], list[str]]:
        """Cards ranked by the plan's superlative / comparative / ordinal (``finder.evidence.ranking``)."""
        spec = plan.ranking
        assert spec is not None
        refs: list[Candidate] = []
        if spec.reference:
            target = next((s for s in plan.supports if s.name == spec.reference), None)
            refs = supports.get(spec.reference, [])
            if not refs and target is not None:
                refs = self._memory(request, target)
        poses = {f: scene.frame(f).pose for c in primaries for f in set(c.frame_indices) if scene.has_frame(f)}
        names = [plan.primary.name, *plan.primary.any_of]  # a choice question ranks every category it offers
        colour = plan.primary.attributes.color
        ranked = rk.rank_cards(spec, cards, {c.key: c for c in primaries}, refs, poses, target=names, colour=colour)
        ranked = _choice_complete(ranked, plan)
        ranked = [c.model_copy(update={"rank_score": self.rank_score(c, plan)}) for c in ranked]
        notes = [f"{c.candidate_key}: {c.ranking.reason}" for c in ranked if c.ranking is not None]
        return ranked, notes

    # ------------------------------------------------------------ one card
    def card(
        self,
        scene: Scene,
        request: FinderRequest,
        plan: SearchPlan,
        cand: Candidate,
        supports: dict[str, list[Candidate]],
        points: Mapping[str, np.ndarray] | None = None,
        lowest: float | None = None,
        rooms: dict[str, str | None] | None = None,
    ) -> EvidenceCard:
        with section("evidence.rooms"):  # room binding, floor height, walls
            binding = bind_room(scene, cand, plan.scope_plan, self.room_margin)
            floor_z = self.floor_z(scene, cand, binding, cand.bbox_min[2] if lowest is None else lowest)
            wd = wall_distance(cand, walls(scene, binding.floor))
        views = list(cand.representative_views)
        with section("evidence.color"):
            color, rgb = candidate_color(scene, cand, views[: self.color_views], points)
        with section("evidence.relations"):
            relations = self.relations(scene, request, plan, cand, supports, wd, binding.floor, rooms)
        card = EvidenceCard(
            candidate_key=cand.key,
            label=cand.label,
            centroid=cand.centroid,
            size=tuple(max(0.0, float(x)) for x in cand.extent),
            height=max(0.0, cand.bbox_min[2] - floor_z),
            wall_distance=wd,
            color_name=color,
            color_rgb=rgb,
            detection_score=cand.score,
            label_similarity=label_similarity(self.similarity, cand.label, plan.primary),
            n_views=cand.n_views,
            n_sightings=cand.n_sightings,
            label_votes=dict(cand.label_votes),
            support_relations=relations,
            room_binding=binding,
            views=views,
            quantities=rk.box_quantities(cand, floor_z),
            **seen_times(scene, cand),
        )
        return card.model_copy(update={"rank_score": self.rank_score(card, plan)})

    def floor_z(self, scene: Scene, cand: Candidate, binding: RoomBinding, lowest: float) -> float:
        """Floor height under the candidate: the room's ``z_range`` floor when known, else
        estimated from depth (``FloorEstimator``), else the lowest candidate bottom of the loop."""
        room = next((r for r in scene.rooms if r.name == binding.room), None)
        if room is not None and room.z_range is not None:
            return float(room.z_range[0])
        owner = getattr(scene, "origin", scene)  # a live scene's snapshots of one size share it
        key = (id(owner), scene.name, len(scene))
        if self._floors is None or self._floors[0] != key:
            self._floors = (key, FloorEstimator(scene))
        return self._floors[1].floor_under(cand, lowest)

    def relations(
        self,
        scene: Scene,
        request: FinderRequest,
        plan: SearchPlan,
        cand: Candidate,
        supports: dict[str, list[Candidate]],
        wd: float | None,
        floor: int | None = None,
        rooms: dict[str, str | None] | None = None,
    ) -> list[SupportRelationEvidence]:
        """One measurement per support target with a relation (and the primary's own against_wall /
        in_corner / in_middle), dispatched on the relation's family (``language.relations``):
        structural from walls or the room's footprint (against_wall to an object landmark, "on the
        same wall as the window": from walls and that landmark's candidates), group (between) from
        two landmarks, the others pairwise. ``rooms``: the candidates'
        footprint rooms (``footprint_rooms``), computed when not given."""
        if rooms is None:
            rooms = footprint_rooms(scene, [cand, *(c for cs in supports.values() for c in cs)])
        out: list[SupportRelationEvidence] = []
        own = plan.primary.relation
        if own is not None and R.family(own.type) == "structural":
            name = own.reference or R.relation(own.type).structure or ""
            ev = self._structural(scene, cand, own.type, name, wd, floor)
            if own.negated:  # "the chair that is not against the wall"
                ok = None if ev.satisfied is None else not ev.satisfied
                ev = ev.model_copy(update={"satisfied": ok, "negated": True})
            out.append(ev)
        pose = None  # left_of / right_of are read in the candidate's best view
        if cand.representative_views and scene.has_frame(cand.representative_views[0]):
            pose = scene.frame(cand.representative_views[0]).pose
        done_pairs: set[frozenset[str]] = set()
        for s in plan.supports:
            if s.relation is None:
                continue
            family = R.family(s.relation.type)
            if family == "structural" and s.relation.type == "against_wall" and R.structure_relation(s.name) is None:
                out.append(self._same_wall(request, scene, cand, s, supports.get(s.name, []), floor))
                continue  # "on the same wall as the window": the wall of an object landmark
            if family == "structural":
                out.append(self._structural(scene, cand, s.relation.type, s.name, wd, floor))
                continue
            cands = supports.get(s.name, [])
            source: LandmarkSource = "detected"
            if not cands:
                cands, source = self._memory(request, s), "memory"
            if family == "room":  # "in the same room as the piano"
                out.append(self._same_room(scene, cand, s, cands, source, rooms))
                continue
            if family == "group":
                framed = self._between(request, plan, cand, s, cands, supports, source, done_pairs)
                if framed is not None:
                    out.append(framed)
                continue
            ev = self._pairwise(cand, s, cands, source, rooms, pose)
            out.append(self._two_hop(plan, cand, s, cands, supports, ev, pose) if s.relation.of else ev)
        return either_place(plan, out)

    def _two_hop(
        self,
        plan: SearchPlan,
        cand: Candidate,
        s: TargetSpec,
        cands: list[Candidate],
        supports: dict[str, list[Candidate]],
        one: SupportRelationEvidence,
        pose: np.ndarray | None,
    ) -> SupportRelationEvidence:
        """A relative clause on another landmark, read both ways (``finder.evidence.chains``)."""
        assert s.relation is not None
        host = next((h for h in plan.supports if h.name == s.relation.of and h.relation is not None), None)
        if host is None or host.relation is None or host.relation.negated or host.relation.type not in rel.PAIRWISE:
            return one
        found, unknown = chains.hosts(host.relation.type, cand, supports.get(host.name, []), self.thresholds, pose)
        two = chains.two_hop(s.relation.type, s.relation.negated, found, cands, self.thresholds)
        return chains.combine(one, two, unknown, unmarked=s.relation.unmarked)

    def _structural(
        self, scene: Scene, cand: Candidate, kind: str, name: str, wd: float | None, floor: int | None
    ) -> SupportRelationEvidence:
        """against_wall (wall distance), in_corner (two walls near the footprint) or in_middle
        (the room's footprint)."""
        if kind == "in_middle":
            return self._middle(scene, cand, name)
        return self._wall(name, wd) if kind == "against_wall" else self._corner(scene, cand, name, floor)

    def _same_wall(
        self, request: FinderRequest, scene: Scene, cand: Candidate, s: TargetSpec, cands: list[Candidate], floor
    ) -> SupportRelationEvidence:
        """against_wall to an object landmark: the wall it is on (``rel.best_same_wall``)."""
        source: LandmarkSource = "detected"
        if not cands:
            cands, source = [c for c in self._memory(request, s) if c.bbox_min != c.bbox_max], "recalled"
        found = rel.best_same_wall(cand, cands, walls(scene, floor), self.thresholds) if cands else None
        if found is None or found[1][0] is None and not found[1][2]:
            return SupportRelationEvidence(
                support_target=s.name, relation="against_wall", satisfied=None, source="unavailable"
            )
        sup, (ok, dist, metrics) = found
        return SupportRelationEvidence(
            support_target=s.name,
            relation="against_wall",
            satisfied=ok,
            distance=dist,
            support_candidate_key=sup.key,
            source=source,
            metrics=metrics,
        )

    @staticmethod
    def _same_room(
        scene: Scene,
        cand: Candidate,
        s: TargetSpec,
        cands: list[Candidate],
        source: LandmarkSource,
        rooms: dict[str, str | None],
    ) -> SupportRelationEvidence:
        """same_room: a landmark candidate in the candidate's room (``rel.same_room``)."""
        assert s.relation is not None
        missing = [c for c in cands if c.key not in rooms]
        if missing:  # remembered landmarks: not among the loop's candidates
            rooms = {**rooms, **footprint_rooms(scene, missing)}
        nearest, (ok, dist, metrics) = rel.same_room(cand, cands, rooms)
        if s.relation.negated and ok is not None:
            ok = not ok
        return SupportRelationEvidence(
            support_target=s.name,
            relation="same_room",
            satisfied=ok,
            negated=s.relation.negated,
            distance=dist,
            support_candidate_key=nearest.key if nearest is not None else None,
            source=source if metrics else "unavailable",
            metrics=metrics,
        )

    def _middle(self, scene: Scene, cand: Candidate, name: str) -> SupportRelationEvidence:
        """in_middle against the footprint of the room the candidate is bound to (``rel.middle``)."""
        room = bind_room(scene, cand, ScopePlan(), self.room_margin).room
        found = next((r for r in usable_rooms(scene) if r.name == room), None)
        ok, dist, metrics = rel.middle(cand, found.footprint() if found is not None else None, self.thresholds)
        source = "geometry" if ok is not None or metrics else "unavailable"
        return SupportRelationEvidence(
            support_target=name, relation="in_middle", satisfied=ok, distance=dist, source=source, metrics=metrics
        )

    def _between(
        self,
        request: FinderRequest,
        plan: SearchPlan,
        cand: Candidate,
        s: TargetSpec,
        cands: list[Candidate],
        supports: dict[str, list[Candidate]],
        source: LandmarkSource,
        done_pairs: set[frozenset[str]],
    ) -> SupportRelationEvidence | None:
        """between the support's candidates and its partner's; None when the pair was measured."""
        partner = self._partner(plan, s)
        pair = frozenset((s.name, partner.name))
        if pair in done_pairs and partner.name != s.name:
            return None
        done_pairs.add(pair)
        other = cands if partner.name == s.name else (supports.get(partner.name) or self._memory(request, partner))
        between = rel.best_between(cand, cands, other, self.thresholds) if cands and other else None
        if between is None:
            return SupportRelationEvidence(
                support_target=s.name, relation="between", satisfied=None, source="unavailable"
            )
        (a, b), (ok, dist, metrics) = between
        return SupportRelationEvidence(
            support_target=s.name,
            relation="between",
            satisfied=ok,
            distance=dist,
            support_candidate_key=f"{a.key}|{b.key}",
            source=source,
            metrics=metrics,
        )

    def _pairwise(
        self,
        cand: Candidate,
        s: TargetSpec,
        cands: list[Candidate],
        source: LandmarkSource,
        rooms: dict[str, str | None],
        pose: np.ndarray | None,
    ) -> SupportRelationEvidence:
        """A relation to one landmark, against its best candidate (``rel.best_pairwise``); a count
        ("with two chairs") counts the candidates that satisfy it (``exact_count``)."""
        assert s.relation is not None
        t, kind, negated = self.thresholds, s.relation.type, s.relation.negated
        proximity = R.family(kind) == "proximity"
        across = False  # proximity: the landmarks in the target's room, if any (a wall is between the others)
        if proximity and cands and source == "detected":
            shared = [same_room(rooms, cand, c) for c in cands]
            if any(r is not False for r in shared):  # in its room, or in none we can tell
                cands = [c for c, r in zip(cands, shared) if r is not False]
            else:
                across = True
        found = rel.best_pairwise(kind, cand, cands, t, pose, negated) if cands else None
        if found is None:
            return SupportRelationEvidence(
                support_target=s.name, relation=kind, satisfied=None, negated=negated, source="unavailable"
            )
        sup, (ok, dist, metrics) = found
        if across and ok is True and not negated:
            ok, metrics = None, {**metrics, "other_room": 1.0}  # near it, but behind a wall: unsure
        if source == "memory" and sup.bbox_min != sup.bbox_max:
            source = "recalled"  # a resolved object's measured box: the relation is measured
        elif source == "memory" and not proximity:
            ok = None  # a remembered point has no extent: contact relations cannot be measured
        if s.relation.count is not None and ok is not None:
            yes, unsure = rel.count_satisfying(kind, cand, cands, t, pose)
            metrics = {**metrics, "count_satisfying": float(yes), "count_wanted": float(s.relation.count)}
            ok = exact_count(yes, unsure, s.relation.count)
        return SupportRelationEvidence(
            support_target=s.name,
            relation=kind,
            satisfied=ok,
            negated=negated,
            distance=dist,
            support_candidate_key=sup.key,
            source=source,
            metrics=metrics,
        )

    def _corner(self, scene: Scene, cand: Candidate, name: str, floor: int | None) -> SupportRelationEvidence:
        ok, dist, metrics = rel.corner(cand, walls(scene, floor), self.thresholds)
        source = "geometry" if metrics else "unavailable"  # measured, maybe too close to call
        return SupportRelationEvidence(
            support_target=name, relation="in_corner", satisfied=ok, distance=dist, source=source, metrics=metrics
        )

    def _wall(self, name: str, wd: float | None) -> SupportRelationEvidence:
        ok, dist, metrics = rel.against_wall(wd, self.thresholds)
        source = "geometry" if ok is not None else "unavailable"
        return SupportRelationEvidence(
            support_target=name, relation="against_wall", satisfied=ok, distance=dist, source=source, metrics=metrics
        )

    @staticmethod
    def _partner(plan: SearchPlan, s: TargetSpec) -> TargetSpec:
        """The other end of "between": the named reference, another "between" support, or the
        same target (between two chairs)."""
        by_name = {t.name: t for t in plan.supports}
        ref = s.relation.reference if s.relation is not None else None
        if ref is not None and ref in by_name and ref != s.name:
            return by_name[ref]
        for t in plan.supports:
            if t.name != s.name and t.relation is not None and t.relation.type == "between":
                return t
        return s

    @staticmethod
    def _memory(request: FinderRequest, s: TargetSpec) -> list[Candidate]:
        """Remembered positions of a support target (memory hints, resolved objects) as point
        candidates, so relation evidence can fall back to session memory."""
        names = {s.name.lower(), *(p.lower() for p in s.phrases)}
        found: list[tuple[str, Vec3 | None, float, Vec3 | None, Vec3 | None]] = [
            (h.label, h.position, h.confidence, None, None) for h in request.memory_hints
        ]
        # a resolved object keeps the box the loop measured: contact relations to it can be measured
        found += [(o.name, o.position, 1.0, o.bbox_min, o.bbox_max) for o in request.resolved_objects]
        out = []
        for i, (label, pos, conf, lo, hi) in enumerate(found):
            if pos is not None and label.lower() in names:
                out.append(
                    Candidate(
                        key=f"memory:{s.name}:{i}",
                        target=s.name,
                        role="support",
                        label=label,
                        centroid=pos,
                        bbox_min=lo if lo is not None and hi is not None else pos,
                        bbox_max=hi if lo is not None and hi is not None else pos,
                        n_points=0,
                        n_views=0,
                        score=conf,
                    )
                )
        return out

    # ------------------------------------------------------------ ranking
    def rank_score(self, card: EvidenceCard, plan: SearchPlan) -> float:
        """The documented combination of the module docstring, in [0, 1]."""
        vals = []
        for r in card.support_relations:
            measured = r.source in ("detected", "geometry", "recalled") and r.satisfied is not None
            held = chains.reading_weight(r)  # a relative clause borne out by one reading only: less
            vals.append(held if r.satisfied is True else (0.0 if measured else 0.5 + 0.4 * count_progress(r)))
        relation = sum(vals) / len(vals) if vals else 0.5
        rb, sp = card.room_binding, plan.scope_plan
        if sp.hard_scopes:
            room = {True: 1.0, False: 0.0, None: 0.5}[rb.in_hard_scope]
        elif sp.soft_scopes:
            room = 1.0 if rb.in_soft_scope else 0.5
        else:
            room = 0.5
        a = plan.primary.attributes
        color = _COLOR_TERM[V.colour_fit(card.color_name, a.color, a.not_color)] if a.color or a.not_color else 0.5
        terms = {
            "detection": card.detection_score,
            "label": card.label_similarity,
            "relation": relation,
            "room": room,
            "color": color,
            "views": min(card.n_views, 5) / 5,
        }
        if plan.ranking is not None:
            at = rk.wanted(plan.ranking, card.ranking)
            terms["ranking"] = 0.5 if at is None else float(at)
        total = sum(self.weights[k] for k in terms) or 1.0
        return float(sum(self.weights[k] * v for k, v in terms.items()) / total)

    @staticmethod
    def _summary(key: str, r: SupportRelationEvidence) -> str:
        verdict = {True: "satisfied", False: "not satisfied", None: "unknown"}[r.satisfied]
        neg = "not " if r.negated else ""
        bits = [f"{key}: {neg}{r.relation} {r.support_target} {verdict}", f"source {r.source}"]
        if r.support_candidate_key:
            bits.append(f"vs {r.support_candidate_key}")
        if r.distance is not None:
            bits.append(f"distance {r.distance:.2f} m")
        return ", ".join(bits)
