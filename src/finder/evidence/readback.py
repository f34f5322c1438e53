"""Reading a description back over a fixed set of candidates (the check of ``describe``).

A description ("the white chair by the desk", "the larger one", "the mug closest to the sink")
is read by Finder's own reader (the rule planner: the same ``SearchPlan`` a query becomes), its
landmarks are detected on the frames that show the candidates (the episode's detector, each
phrase once per pool), and the evidence builder makes cards for the candidates of the pool only.
A candidate is *selected* when every fact the description states is measured true of it: no
explicit contradiction (``finder.verify`` reads the same facts: category, colour, relation,
ranking, group, wall, room), each landmark relation satisfied, a stated colour matching
strongly, a ranking decided at the wanted position, a stated room holding it; *excluded* when a
fact is measured false of it (an explicit contradiction). A description tells its candidate
apart when it selects it and excludes every other one (:meth:`Pool.tells_apart`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from finder.errors import FinderError
from finder.evidence import groups as grp
from finder.language import vocab as V
from finder.language.kinds import kind_of
from finder.stages import PhraseQuery, local_frames
from finder.state import Candidate, EvidenceCard, FinderRequest, LoopState, SearchPlan

if TYPE_CHECKING:
    from finder.config import FinderConfig
    from finder.scene import Scene

LANDMARK_RADIUS = 1.5  # metres around a candidate that its landmarks are looked for in
AROUND_FRAMES = 6  # frames per candidate viewing its neighbourhood, beside its own, for landmarks
LANDMARK_LOOP = 90  # loop index of the landmark candidates' keys (apart from the episode's)
WALL_NEAR = 0.30  # metres: "against the wall" is false beyond this box gap (``verify.facts`` WALL_PARTIAL)


@dataclass
class Reading:
    """What one description selects and excludes in the pool."""

    text: str
    plan: SearchPlan | None  # None: the reader found no object in it (or a room the scene lacks)
    cards: list[EvidenceCard] = field(default_factory=list)
    selected: list[str] = field(default_factory=list)  # candidate keys it is true of
    excluded: list[str] = field(default_factory=list)  # candidate keys it is measured false of
    why: str = ""


def rests_on(cand: Candidate, lm: Candidate) -> bool:
    """``cand`` rests on ``lm``: its bottom near the landmark's top, their footprints overlapping."""
    overlap = all(cand.bbox_min[i] < lm.bbox_max[i] and lm.bbox_min[i] < cand.bbox_max[i] for i in (0, 1))
    return overlap and abs(cand.bbox_min[2] - lm.bbox_max[2]) < 0.1


def measured_false(card: EvidenceCard, plan: SearchPlan) -> list[str]:
    """The facts of ``plan`` measured false of ``card`` (the explicit contradictions the judge
    reads, ``finder.verify.facts.find_contradictions``, from the evidence alone): another
    category, a colour that does not match, a relation measured as violated, a ranking decided
    against it, a group it is not in, away from the wall of "against the wall", outside the room."""
    out: list[str] = []
    have, want_cat = V.canonical(card.label), V.canonical(plan.primary.name)
    if have and want_cat and have != want_cat and not kind_of(have, want_cat):
        out.append(f"a {have}, not a {want_cat}")
    a = plan.primary.attributes
    if (a.color or a.not_color) and V.colour_fit(card.color_name, a.color, a.not_color) == "mismatch":
        out.append(f"colour {card.color_name} is not {a.color}" if a.color else f"colour {card.color_name}")
    for r in card.support_relations:
        if r.satisfied is False and r.source in ("detected", "geometry", "recalled"):
            out.append(f"{'' if r.negated else 'not '}{r.relation} {r.support_target}")
    rk, spec = card.ranking, plan.ranking
    if spec is not None and rk is not None and rk.position is not None and rk.position != spec.index and rk.decisive:
        out.append(f"not the '{spec.word}' one ({rk.reason})")
    group = grp.group_contradiction(plan.group, card.group)
    if group:
        out.append(group)
    rel = plan.primary.relation
    if rel is not None and rel.type == "against_wall" and not rel.negated:
        if card.wall_distance is not None and card.wall_distance > WALL_NEAR:
            out.append(f"{card.wall_distance:.2f} m from the nearest wall")
    if card.room_binding.in_hard_scope is False:
        out.append(f"in {card.room_binding.room or 'another room'}")
    return out


def true_of(card: EvidenceCard, plan: SearchPlan) -> bool:
    """Every fact the plan states is measured true of ``card`` (no contradiction checked here)."""
    a = plan.primary.attributes
    if (a.color or a.not_color) and V.colour_fit(card.color_name, a.color, a.not_color) != "strong":
        return False
    if any(r.satisfied is not True for r in card.support_relations):
        return False
    if plan.scope_plan.hard_scopes and card.room_binding.in_hard_scope is not True:
        return False
    if plan.ranking is not None:
        r = card.ranking
        if r is None or r.position != plan.ranking.index or r.decisive is not True:
            return False
    if plan.group is not None and plan.group.strict and not (card.group is not None and card.group.satisfied):
        return False
    return True


class Pool:
    """A fixed set of candidates that descriptions are read over (module docstring).

    ``detector``: the episode's detector (any ``Detector``); ``builder``: a candidate builder
    whose ``build_with_points`` lifts the landmarks' detections; ``evidence``: an evidence
    builder; ``points``: the candidates' points (colour), when the episode still has them.
    """

    def __init__(
        self,
        scene: Scene,
        config: FinderConfig,
        candidates: Sequence[Candidate],
        *,
        detector: Any,
        builder: Any,
        evidence: Any,
        points: Mapping[str, np.ndarray] | None = None,
        planner: Callable[..., SearchPlan] | None = None,
    ):
        self.scene, self.config = scene, config
        self.candidates = list(candidates)
        self.detector, self.builder, self.evidence = detector, builder, evidence
        self.points: dict[str, np.ndarray] = dict(points or {})
        self._planner = planner
        self._landmarks: dict[str, list[Candidate]] = {}
        self._readings: dict[str, Reading] = {}
        self.frames = sorted({f for c in self.candidates for f in (c.frame_indices or c.representative_views)})
        self._around: list[int] | None = None

    @property
    def around(self) -> list[int]:
        """The frames landmarks are detected on: the candidates' own, and up to ``AROUND_FRAMES``
        per candidate that view its neighbourhood (``LANDMARK_RADIUS`` metres; ``stages.local_frames``)."""
        if self._around is None:
            near: list[int] = []
            if self.candidates:
                pts = np.array([c.centroid for c in self.candidates], dtype=float)
                budget = AROUND_FRAMES * len(self.candidates)
                near = local_frames(self.scene, pts, LANDMARK_RADIUS, budget, exclude=self.frames)
            self._around = sorted({*self.frames, *near})
        return self._around

    @property
    def keys(self) -> list[str]:
        return [c.key for c in self.candidates]

    # ------------------------------------------------------------ reader and landmarks
    def plan(self, text: str) -> SearchPlan:
        if self._planner is None:
            from finder.plan.rule_planner import RulePlanner

            planner = RulePlanner()
            self._planner = lambda req: planner.plan(req, LoopState(request=req), self.scene, self.config)
        return self._planner(FinderRequest(query=text))

    def restore_points(self) -> None:
        """The candidates' points lifted again from their own detections (the phrases that found
        them, on their frames), so a later reading samples colour as the episode did: each
        candidate takes the points of the rebuilt one nearest its centroid (within the config's
        ``merge_distance``)."""
        queries = {(c.target, p): PhraseQuery(c.target, c.role, p) for c in self.candidates for p in c.phrases[:2]}
        if not queries or not self.frames:
            return
        dets = self.detector.detect(self.scene, self.frames, [q for _, q in sorted(queries.items())])
        rebuilt, pts = self.builder.build_with_points(self.scene, dets, self.config, LANDMARK_LOOP + 1)
        for c in self.candidates:
            gaps = [(float(np.linalg.norm(np.subtract(r.centroid, c.centroid))), r.key) for r in rebuilt]
            gap, key = min(gaps, default=(np.inf, ""))
            if gap <= self.config.merge_distance:
                self.points[c.key] = pts[key]

    def prefetch(self, names: Sequence[str]) -> None:
        """Detect the landmarks ``names`` (each its own phrase) in one detector call."""
        todo = [n for n in dict.fromkeys(names) if n not in self._landmarks]
        if not todo:
            return
        queries = [PhraseQuery(n, "support", n) for n in todo]
        dets = self.detector.detect(self.scene, self.around, queries) if self.around else []
        cands, pts = self.builder.build_with_points(self.scene, dets, self.config, LANDMARK_LOOP)
        for n in todo:
            self._landmarks[n] = [c for c in cands if c.target == n]
        self.points.update(pts)

    def landmarks(self, name: str, phrases: Sequence[str] = ()) -> list[Candidate]:
        """The candidates of landmark ``name`` detected on the frames showing the pool (cached)."""
        if name not in self._landmarks:
            queries = [PhraseQuery(name, "support", p) for p in dict.fromkeys([*phrases, name])][:2]
            dets = self.detector.detect(self.scene, self.around, queries) if self.around else []
            cands, pts = self.builder.build_with_points(self.scene, dets, self.config, LANDMARK_LOOP)
            self._landmarks[name] = cands
            self.points.update(pts)
        return self._landmarks[name]

    # ------------------------------------------------------------ reading
    def read(self, text: str) -> Reading:
        """Read ``text`` over the pool (cached per text)."""
        if text not in self._readings:
            self._readings[text] = self._read(text)
        return self._readings[text]

    def _read(self, text: str) -> Reading:
        try:
            plan = self.plan(text)
        except FinderError as e:
            return Reading(text, None, why=e.message)
        supports = {s.name: self.landmarks(s.name, s.phrases) for s in plan.supports}
        request = FinderRequest(query=text)
        ctx = self.evidence.build(
            self.scene, request, plan, self.candidates, supports, 0, self.config, points=self.points
        )
        selected, excluded = [], []
        for card in ctx.cards:
            if measured_false(card, plan):
                excluded.append(card.candidate_key)
            elif true_of(card, plan):
                selected.append(card.candidate_key)
        order = {k: i for i, k in enumerate(self.keys)}
        return Reading(
            text,
            plan,
            cards=sorted(ctx.cards, key=lambda c: order.get(c.candidate_key, 0)),
            selected=sorted(selected, key=order.__getitem__),
            excluded=sorted(excluded, key=order.__getitem__),
        )

    def tells_apart(self, text: str, key: str) -> bool:
        """``text`` selects ``key`` and excludes every other candidate of the pool."""
        r = self.read(text)
        return r.selected == [key] and set(r.excluded) == set(self.keys) - {key}

    def card(self, key: str, text: str) -> EvidenceCard | None:
        return next((c for c in self.read(text).cards if c.candidate_key == key), None)
