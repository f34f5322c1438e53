"""Ground truth of the spatial query set ("spatial", version 2): language forms beyond the basic set.

Each query of this set is tagged with its language form (``Query.form``) and its valid set is
computed here from the scene's ground truth (GT boxes, rooms, the support graph and the
visibility quality control computes); the wording comes from :mod:`finder.world.queries.spatial_wording`.

*Scope.* A form ranks or filters the instances of one category within a scope: a room, named
by the wording ("in the kitchen"; the query is then ``split="simple"`` and carries the room
prior), or the whole scene without a room word (``split="hard"``) - the latter only when the
category occurs in one room, so a room-free wording never compares objects across rooms.

Forms and their definitions (thresholds are :class:`SpatialConfig` fields):

- ``superlative``: largest/biggest/smallest (box volume), tallest/shortest (vertical extent),
  longest (longer horizontal side), highest (box top) / lowest (box bottom) over every
  instance in scope. Needs >= 2 instances, all visible (QC visibility: ``min_views``), and a
  decisive margin between the first two: relative difference >= ``rel_margin`` (25 %) for
  volume, extent and length, >= ``height_margin`` (0.05 m) for top/bottom heights. Volume and
  length use axis-aligned boxes, which only furniture (placed at right angles) has tight;
  small objects lie at any yaw, so for them only the rotation-free measures (vertical extent,
  top, bottom) are used.
- ``comparative``: the same with exactly two instances in scope ("the smaller of the two
  mugs"), or "of the two X, the one closer to / farther from the Y" by box gap to Y.
- ``nearest_farthest``: instances ranked by box gap (the shortest distance between the two
  axis-aligned boxes, 0 when they touch) to a landmark Y unique in scope; the first two must
  differ by >= ``distance_margin`` (0.4 m).
- ``between``: X's centre in the corridor between the centres of A and B (in the floor plane,
  projection parameter ``s`` in ``between_s`` = (0.15, 0.85), lateral offset <
  ``between_offset`` = 0.5 m, A-B span within ``between_span``), exactly one instance inside,
  and every other instance clearly outside (not within the looser ``between_clear_s`` /
  ``between_clear_offset`` corridor: such a wording is too close to call and dropped).
- ``negation``: "the X that is not on / next to the Y": valid set = the instances in scope
  that do not stand in the relation to any Y of their room, provided at least one other
  instance does. "on" is the support graph; "next to" is the scene graph's ``next_to``
  (box gap < ``beside_gap`` with vertical overlap), and "not next to" needs a gap of at least
  ``clear_gap`` (0.6 m) - an instance in between drops the wording.
- ``multi_sentence``: a description in two sentences ("This is a white cabinet. It is under
  the window, to the left of the sink."), built from the predicates (``qc.Predicate``
  clauses) the hard queries use; valid set = their grounding.
- ``synonym``: the target named by a word finder.language.vocab does not know (a synonym or hypernym of
  :data:`~finder.world.queries.spatial_wording.SYNONYM_WORDS`) that denotes only the target's
  category in this scene; valid set = the grounding of the room or relation predicate.
- ``under_overlap``: "the X under the Y" with the tolerant definition of
  :func:`under_state`: at least ``under_below`` (70 %) of X's height lies below Y's top and
  the footprints overlap by at least ``under_footprint`` (30 %) of X's footprint; X resting
  on or inside Y does not count. An instance within ``under_band`` of either threshold is too
  close to call and drops the wording.
- ``lateral`` (version 2): "the leftmost / rightmost X", left and right being the viewer's
  (camera x of the recording's frames). The *views* of a scope are the frames showing at
  least two of its instances (``lateral_view_pixels``); the winner must be first in every
  view by at least ``lateral_margin`` (0.3 m) of camera x to every other instance, share at
  least ``lateral_together`` views with each of them, and agree with the image order where
  both are in view; else "order_changes", "margin", "not_seen_together", "view_disagrees".
- ``ordinal`` (version 2): "the second / third X from the Y" - ranked by box gap to a
  landmark unique in scope, ``distance_margin`` to the ranks before and after, more instances
  than the ordinal - and "the second X from the left" (the lateral order at that position).
- ``count`` (version 2): "the X with N Ys on it" (support graph) / "... next to it" (next_to,
  furniture X): exactly N >= ``count_min`` Ys, none unclear, and every other instance's
  count clearly different ("not_unique", "borderline" with the negation form's bands).
  The three are defined in full in :mod:`finder.world.queries.spatial_order`.

Wordings that are too close to call are dropped and counted per form and reason, as the basic
generator counts its drops. Everything is deterministic from the scene seed: the forms of
version 1 (:data:`SHARED_STREAM`) draw from one random stream in :data:`FORMS` order, every
later form from a stream of its own, so a new form leaves the earlier forms' queries (and
their ids, numbered in form order) byte-identical.
"""

from __future__ import annotations

import random
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from finder.scene.model import GTObject, Scene
from finder.world.queries import spatial_order as so
from finder.world.queries import spatial_wording as sw
from finder.world.queries.basic import Query
from finder.world.queries.phrasing import Lexicon, hard_candidates, object_type
from finder.world.queries.qc import Predicate, QCConfig, Ref, SceneGraph, check_query, ground, visibility_stats

SPATIAL_SET = "spatial"
SPATIAL_SET_VERSION = 2  # bump when the spatial generator writes other queries for the same scene
FORMS = (
    "superlative",
    "comparative",
    "nearest_farthest",
    "between",
    "negation",
    "multi_sentence",
    "synonym",
    "under_overlap",
    "lateral",
    "ordinal",
    "count",
)
# forms drawing from the writer's shared random stream, in this order (version 1's forms: their
# queries stay byte-identical); every later form draws from a stream of its own
SHARED_STREAM = FORMS[:8]
MEASURES: dict[str, tuple[str, ...]] = {
    "volume": ("max", "min"),
    "height": ("max", "min"),
    "length": ("max",),
    "top": ("max",),
    "bottom": ("min",),
}
ROTATION_FREE = ("height", "top", "bottom")


class SpatialConfig(BaseModel):
    """Margins and tolerances of the spatial forms (see the module docstring)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    max_valid: int = Field(2, ge=1, description="largest valid set of a set-valued form")
    rel_margin: float = 0.25  # superlative/comparative: relative gap between the first two
    height_margin: float = 0.05  # metres, for top/bottom heights
    distance_margin: float = 0.4  # metres of box gap between the first and the second
    between_s: tuple[float, float] = (0.15, 0.85)
    between_offset: float = 0.5
    between_clear_s: tuple[float, float] = (0.05, 0.95)
    between_clear_offset: float = 0.8
    between_span: tuple[float, float] = (0.5, 4.0)
    under_below: float = 0.7
    under_footprint: float = 0.3
    under_band: float = 0.1
    clear_gap: float = 0.6  # negation: "not next to" needs at least this box gap
    max_landmarks: int = 4  # landmarks tried per scope (nearest, comparative)
    lateral_margin: float = 0.3  # lateral/ordinal: metres of viewer-frame x to each neighbour, in every view
    lateral_view_pixels: int = 60  # pixels (at QC's ref resolution) that make a frame a view of an instance
    lateral_together: int = 2  # views the lateral winner must share with every other instance
    ordinals: tuple[int, ...] = (2, 3)  # ordinal positions worded ("second", "third")
    count_min: int = 2  # count: the smallest number worded ("with two mugs on it")


class SpatialSet(BaseModel):
    """What :func:`generate_spatial_set` returns."""

    queries: list[Query]
    drops: dict[str, dict[str, int]] = Field(default_factory=dict)  # form -> reason -> count
    available: dict[str, int] = Field(default_factory=dict)  # form -> passing wordings before the quota


# ---------------------------------------------------------------- geometry


def _box(o: GTObject) -> tuple[np.ndarray, np.ndarray]:
    return np.asarray(o.bbox_min, float), np.asarray(o.bbox_max, float)


def measure(o: GTObject, name: str) -> float:
    """``volume`` (m^3), ``height`` (vertical extent), ``length`` (longer horizontal side),
    ``top`` / ``bottom`` (box top / bottom height) of an object's GT box."""
    lo, hi = _box(o)
    ext = hi - lo
    values = {
        "volume": float(np.prod(ext)),
        "height": float(ext[2]),
        "length": float(max(ext[0], ext[1])),
        "top": float(hi[2]),
        "bottom": float(lo[2]),
    }
    return values[name]


def measures_for(objs: Sequence[GTObject]) -> tuple[str, ...]:
    """Measures whose boxes are trustworthy: all for furniture (right-angle placement),
    the rotation-free ones when a small object (any yaw) is among ``objs``."""
    return tuple(MEASURES) if all(o.kind == "furniture" for o in objs) else ROTATION_FREE


def ranking(values: dict[int, float], order: str) -> list[tuple[int, float]]:
    """``(id, value)`` best first (``order`` "max" or "min"; ties by id)."""
    sign = -1.0 if order == "max" else 1.0
    return sorted(values.items(), key=lambda p: (sign * p[1], p[0]))


def decisive(best: float, second: float, name: str, cfg: SpatialConfig) -> bool:
    """First and second of a ranking differ enough to call (absolute for heights, else relative)."""
    diff = abs(best - second)
    if name in ("top", "bottom"):
        return diff >= cfg.height_margin
    big = max(abs(best), abs(second))
    return big > 0 and diff / big >= cfg.rel_margin


def extreme(
    objs: dict[int, GTObject], ids: Sequence[int], name: str, order: str, cfg: SpatialConfig
) -> tuple[int | None, str | None, list[tuple[int, float]]]:
    """``(winner, None, ranking)`` or ``(None, reason, ranking)`` for a superlative over ``ids``."""
    if len(ids) < 2:
        return None, "too_few_instances", []
    r = ranking({i: measure(objs[i], name) for i in ids}, order)
    if not decisive(r[0][1], r[1][1], name, cfg):
        return None, "margin", r
    return r[0][0], None, r


def by_distance(
    g: SceneGraph, ids: Sequence[int], landmark: int, order: str, cfg: SpatialConfig
) -> tuple[int | None, str | None, list[tuple[int, float]]]:
    """Instances ranked by box gap to ``landmark`` (``order`` "near" or "far"); the first two
    must differ by ``distance_margin``."""
    if len(ids) < 2:
        return None, "too_few_instances", []
    r = ranking({i: g.gap(i, landmark) for i in ids}, "min" if order == "near" else "max")
    if abs(r[0][1] - r[1][1]) < cfg.distance_margin:
        return None, "margin", r
    return r[0][0], None, r


def corridor(g: SceneGraph, t: int, a: int, b: int) -> tuple[float, float, float]:
    """``(s, offset, span)``: projection parameter of t's centre on the a->b centre segment,
    its lateral distance from that line, and the segment's length (floor plane)."""
    c = [np.asarray(g.objects[i].centroid, float)[:2] for i in (t, a, b)]
    ab, r = c[2] - c[1], c[0] - c[1]
    span = float(np.linalg.norm(ab))
    if span < 1e-9:
        return 0.0, float(np.linalg.norm(r)), 0.0
    s = float(np.dot(r, ab) / span**2)
    off = abs(float(ab[0] * r[1] - ab[1] * r[0])) / span
    return s, off, span


def between_valid(
    g: SceneGraph, ids: Sequence[int], a: int, b: int, cfg: SpatialConfig
) -> tuple[list[int], str | None]:
    """The one instance of ``ids`` between ``a`` and ``b``, or a drop reason ("not_unique",
    "borderline", "span"); ``([], None)`` when none is between them."""
    lo_span, hi_span = cfg.between_span
    inside, loose = [], []
    for i in ids:
        s, off, span = corridor(g, i, a, b)
        if not lo_span <= span <= hi_span:
            return [], "span"
        if cfg.between_s[0] < s < cfg.between_s[1] and off < cfg.between_offset:
            inside.append(i)
        elif cfg.between_clear_s[0] < s < cfg.between_clear_s[1] and off < cfg.between_clear_offset:
            loose.append(i)
    if not inside:
        return [], None
    if len(inside) > 1:
        return [], "not_unique"
    if loose:
        return [], "borderline"
    return inside, None


def _relation_state(g: SceneGraph, i: int, relation: str, ycat: str, cfg: SpatialConfig) -> str:
    """``"yes"``, ``"no"`` or ``"borderline"``: does instance ``i`` stand ``relation`` to a ``ycat`` of its room?"""
    o = g.objects[i]
    ys = [j for j, y in g.objects.items() if y.category == ycat and y.room == o.room and j != i]
    if relation == "on":
        sup = g.objects.get(o.support) if o.support is not None else None
        if sup is not None and sup.category == ycat:
            return "yes" if o.support_relation == "on" else "borderline"  # in / under it: unclear
        return "no"
    if any(j in g.adj["next_to"].get(i, ()) for j in ys):
        return "yes"
    return "borderline" if any(g.gap(i, j) < cfg.clear_gap for j in ys) else "no"


def negation_sets(
    g: SceneGraph, ids: Sequence[int], relation: str, ycat: str, cfg: SpatialConfig
) -> tuple[list[int], list[int], str | None]:
    """``(valid, satisfied, reason)`` of "the X that is not <relation> the <ycat>" over ``ids``:
    valid are the instances that clearly do not stand in the relation, satisfied those that do."""
    states = {i: _relation_state(g, i, relation, ycat, cfg) for i in ids}
    valid = sorted(i for i, s in states.items() if s == "no")
    sat = sorted(i for i, s in states.items() if s == "yes")
    if any(s == "borderline" for s in states.values()):
        return valid, sat, "borderline"
    if not sat:
        return valid, sat, "negation_idle"
    if not valid:
        return valid, sat, "no_valid"
    return valid, sat, None


def under_fractions(x: GTObject, y: GTObject) -> tuple[float, float]:
    """``(below, footprint)``: share of x's height below y's box top, and share of x's
    footprint that overlaps y's footprint."""
    xlo, xhi = _box(x)
    ylo, yhi = _box(y)
    h = max(float(xhi[2] - xlo[2]), 1e-6)
    below = float(np.clip((yhi[2] - xlo[2]) / h, 0.0, 1.0))
    w = max(0.0, min(xhi[0], yhi[0]) - max(xlo[0], ylo[0]))
    d = max(0.0, min(xhi[1], yhi[1]) - max(xlo[1], ylo[1]))
    area = max(float((xhi[0] - xlo[0]) * (xhi[1] - xlo[1])), 1e-9)
    return below, float(w * d) / area


def under_state(x: GTObject, y: GTObject, cfg: SpatialConfig) -> str:
    """Tolerant "x under y" (``"yes"`` / ``"no"`` / ``"borderline"``): X's box may overlap Y's
    vertically (a chair tucked under a table, a stool under a counter) as long as at least
    ``under_below`` of X's height is below Y's top and the footprints overlap by at least
    ``under_footprint`` of X's footprint. X on or inside Y (support graph) is not under it."""
    if x.support == y.id and x.support_relation in ("on", "inside"):
        return "no"
    below, fp = under_fractions(x, y)
    if below >= cfg.under_below and fp >= cfg.under_footprint:
        return "yes"
    if below < cfg.under_below - cfg.under_band or fp < cfg.under_footprint - cfg.under_band:
        return "no"
    return "borderline"


def under_valid(
    g: SceneGraph, ids: Sequence[int], ycat: str, cfg: SpatialConfig
) -> tuple[list[int], dict[int, list[int]], str | None]:
    """``(valid, anchors, reason)`` of "the X under the <ycat>": instances under some ``ycat``
    of their room (``anchors[i]``: those Ys); reason "borderline" when one is too close to call."""
    valid, anchors, borderline = [], {}, False
    for i in ids:
        x = g.objects[i]
        ys = [y for y in g.objects.values() if y.category == ycat and y.room == x.room and y.id != i]
        states = {y.id: under_state(x, y, cfg) for y in ys}
        yes = sorted(j for j, s in states.items() if s == "yes")
        if yes:
            valid.append(i)
            anchors[i] = yes
        elif "borderline" in states.values():
            borderline = True
    return sorted(valid), anchors, ("borderline" if borderline and valid else None)


# ---------------------------------------------------------------- generation


@dataclass
class Item:
    """One grounded wording of a form, before it becomes a :class:`Query`."""

    form: str
    target: int
    valid: list[int]
    text: str
    relation: str | list[str]
    room: str | None = None  # the room the wording names (None: room-free)
    support: list[int] = field(default_factory=list)
    detail: dict[str, Any] = field(default_factory=dict)
    pred: Predicate | None = None


def _r(x: float) -> float:
    return round(float(x), 4)


def _ranking_detail(r: list[tuple[int, float]]) -> dict[str, Any]:
    """A ranking and the margin between its first two, as a query's ``form_detail`` records them."""
    return {"ranking": [[i, _r(v)] for i, v in r], "margin": _r(abs(r[0][1] - r[1][1]))}


class _SpatialWriter:
    """Scene graph, visibility, lexicon and drop counts while writing one scene's spatial queries."""

    def __init__(self, scene: Scene, seed: int, qc: QCConfig, cfg: SpatialConfig):
        self.scene, self.qc, self.cfg = scene, qc, cfg
        self.rng = random.Random(f"spatial:{seed}:{scene.name}")  # str seeds are stable across runs
        self.g = SceneGraph(scene, qc)
        self.vis = visibility_stats(scene, qc)
        self.avis = visibility_stats(scene, qc, base_pixels=qc.anchor_min_pixels)
        self.lex = Lexicon(scene, self.g)
        self.views: so.Views | None = None  # per-frame poses and objects seen (order forms), on first use
        self.drops: dict[str, dict[str, int]] = {f: {} for f in FORMS}
        self.by_cat: dict[str, list[int]] = {}
        for i in sorted(self.g.objects):
            o = self.g.objects[i]
            if o.kind in ("furniture", "object"):
                self.by_cat.setdefault(o.category, []).append(i)

    # -- small facts
    def drop(self, form: str, reason: str) -> None:
        self.drops[form][reason] = self.drops[form].get(reason, 0) + 1

    def seen(self, i: int) -> bool:
        v = self.vis.get(i)
        return v is not None and v.n_views >= self.qc.min_views

    def anchor_seen(self, i: int) -> bool:
        v = self.avis.get(i)
        return v is not None and v.n_views >= self.qc.anchor_min_views

    def noun(self, cat: str) -> str | None:
        return self.lex.noun(cat, self.rng, hard=True)

    def scope_phrase(self, room: str | None) -> str:
        return self.lex.room_phrase.get(room, "") if room else ""

    def scopes(self, cat: str) -> list[tuple[str, str | None, list[int]]]:
        """``(room of the instances, room named or None, ids)`` per room holding ``cat``; a
        category in one room is scoped to the whole scene half of the time (no room word)."""
        rooms: dict[str, list[int]] = {}
        for i in self.by_cat.get(cat, []):
            rooms.setdefault(self.g.objects[i].room or "", []).append(i)
        if len(rooms) == 1:
            (room, ids), *_ = rooms.items()
            named = room if room in self.lex.room_phrase and self.rng.random() < 0.5 else None
            return [(room, named, ids)]
        return [(r, r, ids) for r, ids in sorted(rooms.items()) if r in self.lex.room_phrase]

    def unique_in_scope(self, cat: str, room: str, named: str | None) -> bool:
        ids = self.by_cat.get(cat, [])
        return len([i for i in ids if named is None or self.g.objects[i].room == room]) == 1

    def landmarks(self, room: str, named: str | None, target_cat: str, furniture: bool) -> list[int]:
        """Objects of ``room`` whose category is unique in scope, seen, nameable and not ``target_cat``
        (furniture only for a furniture target), in a seeded order."""
        out = [
            i
            for i, o in sorted(self.g.objects.items())
            if o.room == room
            and o.kind in ("furniture", "object")
            and o.category != target_cat
            and (o.kind == "furniture" or not furniture)
            and self.unique_in_scope(o.category, room, named)
            and self.anchor_seen(i)
        ]
        self.rng.shuffle(out)
        return out

    def first_seen(self, valid: Sequence[int]) -> int | None:
        return next((i for i in valid if self.seen(i)), None)

    # -- ranking forms
    def superlative(self) -> list[Item]:
        items: list[Item] = []
        for cat in sorted(self.by_cat):
            for room, named, ids in self.scopes(cat):
                if len(ids) < 2:
                    continue
                items += self._extremes("superlative", cat, room, named, ids)
        return items

    def comparative(self) -> list[Item]:
        items: list[Item] = []
        for cat in sorted(self.by_cat):
            for room, named, ids in self.scopes(cat):
                if len(ids) != 2:
                    continue
                items += self._extremes("comparative", cat, room, named, ids)
                items += self._closer(cat, room, named, ids)
        return items

    def _ranked_scope(self, form: str, cat: str, ids: Sequence[int]) -> str | None:
        """The noun of ``cat`` when every instance in scope is visible, else None (drop counted)."""
        if not all(self.seen(i) for i in ids):
            self.drop(form, "scope_not_visible")
            return None
        noun = self.noun(cat)
        if noun is None:
            self.drop(form, "no_noun")
        return noun

    def _extremes(self, form: str, cat: str, room: str, named: str | None, ids: list[int]) -> list[Item]:
        noun = self._ranked_scope(form, cat, ids)
        if noun is None:
            return []
        objs = [self.g.objects[i] for i in ids]
        items = []
        for name in measures_for(objs):
            for order in MEASURES[name]:
                winner, reason, r = extreme(self.g.objects, ids, name, order, self.cfg)
                if winner is None:
                    self.drop(form, reason or "margin")
                    continue
                text_fn = sw.superlative_text if form == "superlative" else sw.comparative_text
                text = text_fn(name, order, noun, self.scope_phrase(named), self.rng)
                detail = {"kind": f"{name}:{order}", "measure": name, "order": order, **_ranking_detail(r)}
                items.append(self._item(form, winner, [winner], text, named, detail, form))
        return items

    def _closer(self, cat: str, room: str, named: str | None, ids: list[int]) -> list[Item]:
        noun = self._ranked_scope("comparative", cat, ids) if len(ids) == 2 else None
        if noun is None:
            return []
        furniture = self.g.objects[ids[0]].kind == "furniture"
        items = []
        for y, ynoun, order, winner, r in self._by_landmark("comparative", cat, room, named, ids, furniture):
            text = sw.comparative_landmark_text(order, noun, ynoun, self.scope_phrase(named), self.rng)
            detail = {"kind": f"landmark:{order}", "landmark_id": y, "measure": "box_gap", **_ranking_detail(r)}
            items.append(self._item("comparative", winner, [winner], text, named, detail, "comparative", [y]))
        return items

    def _by_landmark(
        self, form: str, cat: str, room: str, named: str | None, ids: Sequence[int], furniture: bool
    ) -> Iterator[tuple[int, str, str, int, list[tuple[int, float]]]]:
        """``(landmark, its noun, order, winner, ranking)`` per landmark of the scope (up to
        ``max_landmarks``) with a noun, a random order ("near" / "far") and a decisive ranking of
        ``ids`` by box gap to it (else the drop is counted)."""
        for y in self.landmarks(room, named, cat, furniture)[: self.cfg.max_landmarks]:
            ynoun = self.noun(self.g.objects[y].category)
            if ynoun is None:
                continue
            order = self.rng.choice(["near", "far"])
            winner, reason, r = by_distance(self.g, ids, y, order, self.cfg)
            if winner is None:
                self.drop(form, reason or "margin")
                continue
            yield y, ynoun, order, winner, r

    def nearest_farthest(self) -> list[Item]:
        items: list[Item] = []
        form = "nearest_farthest"
        for cat in sorted(self.by_cat):
            for room, named, ids in self.scopes(cat):
                if len(ids) < 2:
                    continue
                noun = self._ranked_scope(form, cat, ids)
                if noun is None:
                    continue
                furniture = all(self.g.objects[i].kind == "furniture" for i in ids)
                for y, ynoun, order, winner, r in self._by_landmark(form, cat, room, named, ids, furniture):
                    near = r[0][1] < self.qc.near_gap
                    text = sw.nearest_text(order, noun, ynoun, self.scope_phrase(named), self.rng, near)
                    detail = {"kind": order, "landmark_id": y, "measure": "box_gap", **_ranking_detail(r)}
                    rel = "nearest" if order == "near" else "farthest"
                    items.append(self._item(form, winner, [winner], text, named, detail, rel, [y]))
        return items

    # -- set forms
    def between(self) -> list[Item]:
        items: list[Item] = []
        for cat in sorted(self.by_cat):
            for room, named, ids in self.scopes(cat):
                if len(ids) < 2:
                    continue
                furniture = all(self.g.objects[i].kind == "furniture" for i in ids)
                marks = sorted(self.landmarks(room, named, cat, furniture))
                for k, a in enumerate(marks):
                    for b in marks[k + 1 :]:
                        items += self._between_pair(cat, named, ids, a, b)
        return items

    def _between_pair(self, cat: str, named: str | None, ids: list[int], a: int, b: int) -> list[Item]:
        valid, reason = between_valid(self.g, ids, a, b, self.cfg)
        if reason in ("not_unique", "borderline"):
            self.drop("between", reason)
        if not valid:
            return []
        if not self.seen(valid[0]):
            self.drop("between", "target_not_visible")
            return []
        nouns = [self.noun(cat), self.noun(self.g.objects[a].category), self.noun(self.g.objects[b].category)]
        if any(n is None for n in nouns):
            self.drop("between", "no_noun")
            return []
        n, an, bn = (str(x) for x in nouns)
        if self.rng.random() < 0.5:
            a, b, an, bn = b, a, bn, an
        s, off, _ = corridor(self.g, valid[0], a, b)
        text = sw.between_text(n, an, bn, self.scope_phrase(named), self.rng)
        detail = {"anchor_ids": [a, b], "s": _r(s), "offset": _r(off)}
        return [self._item("between", valid[0], valid, text, named, detail, "between", [a, b])]

    def negation(self) -> list[Item]:
        items: list[Item] = []
        for cat in sorted(self.by_cat):
            for _room, named, ids in self.scopes(cat):
                if len(ids) < 2:
                    continue
                for relation, ycat in self._negation_options(ids):
                    items += self._negation(cat, named, ids, relation, ycat)
        return items

    def _set_target(
        self,
        form: str,
        valid: list[int],
        reason: str | None,
        cat: str,
        ycat: str,
        anchors: dict[int, list[int]] | None = None,
    ) -> tuple[int, str, str] | None:
        """``(target, noun, landmark noun)`` of a set form with valid set ``valid``, or None with the
        drop counted: ``reason`` already, an ambiguous set (over ``max_valid``), no visible
        instance, none of the target's ``anchors`` visible (when given), or no noun."""
        if reason is None and len(valid) > self.cfg.max_valid:
            reason = "ambiguous"
        target = self.first_seen(valid) if reason is None else None
        if reason is None and target is None:
            reason = "target_not_visible"
        if target is not None and anchors is not None and not any(self.anchor_seen(y) for y in anchors[target]):
            reason = "anchor_not_visible"
        noun, ynoun = self.noun(cat), self.noun(ycat)
        if reason is None and (noun is None or ynoun is None):
            reason = "no_noun"
        if reason is not None:
            self.drop(form, reason)
            return None
        assert target is not None and noun is not None and ynoun is not None
        return target, noun, ynoun

    def _negation_options(self, ids: Sequence[int]) -> list[tuple[str, str]]:
        """(relation, landmark category) pairs that hold for at least one instance."""
        opts: set[tuple[str, str]] = set()
        for i in ids:
            o = self.g.objects[i]
            if o.support in self.g.objects and o.support_relation == "on":
                opts.add(("on", self.g.objects[o.support].category))
            opts |= {("next_to", self.g.objects[j].category) for j in self.g.adj["next_to"].get(i, ())}
        cats = {self.g.objects[i].category for i in ids}
        return sorted(op for op in opts if op[1] not in cats)

    def _negation(self, cat: str, named: str | None, ids: list[int], relation: str, ycat: str) -> list[Item]:
        valid, sat, reason = negation_sets(self.g, ids, relation, ycat, self.cfg)
        picked = self._set_target("negation", valid, reason, cat, ycat)
        if picked is None:
            return []
        target, noun, ynoun = picked
        pair = len(valid) == 1 and len(sat) == 1 and len(ids) == 2
        text = sw.negation_text(relation, noun, ynoun, self.scope_phrase(named), self.rng, pair)
        support = self._related(sat, relation, ycat)
        detail = {"relation": relation, "landmark_category": ycat, "satisfied_ids": sat}
        return [self._item("negation", target, valid, text, named, detail, ["negation", relation], support)]

    def _related(self, ids: Sequence[int], relation: str, ycat: str) -> list[int]:
        out: set[int] = set()
        for i in ids:
            o = self.g.objects[i]
            if relation == "on" and o.support is not None:
                out.add(o.support)
            else:
                out |= {j for j in self.g.adj["next_to"].get(i, ()) if self.g.objects[j].category == ycat}
        return sorted(out)

    def under_overlap(self) -> list[Item]:
        items: list[Item] = []
        for cat in sorted(self.by_cat):
            for room, named, ids in self.scopes(cat):
                ycats = sorted(
                    {
                        o.category
                        for o in self.g.objects.values()
                        if o.room == room and o.kind == "furniture" and o.category != cat
                    }
                )
                for ycat in ycats:
                    items += self._under(cat, named, ids, ycat)
        return items

    def _under(self, cat: str, named: str | None, ids: list[int], ycat: str) -> list[Item]:
        valid, anchors, reason = under_valid(self.g, ids, ycat, self.cfg)
        if not valid and reason is None:
            return []
        picked = self._set_target("under_overlap", valid, reason, cat, ycat, anchors)
        if picked is None:
            return []
        target, noun, ynoun = picked
        y = anchors[target][0]
        below, fp = under_fractions(self.g.objects[target], self.g.objects[y])
        text = sw.under_text(noun, ynoun, self.scope_phrase(named), self.rng)
        detail = {"landmark_category": ycat, "below": _r(below), "footprint": _r(fp)}
        return [self._item("under_overlap", target, valid, text, named, detail, "under", [y])]

    # -- order and count forms (finder.world.queries.spatial_order)
    def lateral(self) -> list[Item]:
        return so.lateral_items(self)

    def ordinal(self) -> list[Item]:
        return so.ordinal_items(self)

    def count(self) -> list[Item]:
        return so.count_items(self)

    # -- predicate forms
    def _passing_preds(self, t: int) -> tuple[list[tuple[Predicate, list[int], list[int]]], list[str]]:
        """Hard predicates with at least one clause that pass QC for ``t`` (and the failure reasons)."""
        passing, reasons = [], []
        for cand in hard_candidates(t, self.g, self.lex, self.rng):
            if not cand.pred.clauses:
                continue
            reason, valid, support = check_query(cand.pred, t, "hard", self.g, self.vis, self.avis)
            if reason is None:
                passing.append((cand.pred, valid, support))
            else:
                reasons.append(reason)
        return passing, reasons

    def _anchor_np(self, ref: Ref) -> str | None:
        noun = self.noun(ref.category)
        if noun is None:
            return None
        return " ".join([*(v for k, v in sorted(ref.attributes.items()) if k == "color"), noun])

    def _clauses_text(self, pred: Predicate) -> list[str] | None:
        out = []
        for c in pred.clauses:
            nps = [self._anchor_np(r) for r in c.anchors]
            if any(n is None for n in nps):
                return None
            out.append(sw.clause_text(c.relation, [str(n) for n in nps], self.rng))
        return out

    @staticmethod
    def _target_np(pred: Predicate, noun: str) -> str:
        a = pred.target.attributes
        return " ".join([x for x in (a.get("size"), a.get("color")) if x] + [noun])

    def multi_sentence(self) -> list[Item]:
        items: list[Item] = []
        for t in self._visible_targets():
            passing, reasons = self._passing_preds(t)
            if not passing:
                self.drop("multi_sentence", max(sorted(set(reasons)), key=reasons.count) if reasons else "no_wording")
                continue
            passing.sort(key=lambda p: (-len(p[0].clauses), len(p[1])))
            pred, valid, support = passing[0] if self.rng.random() < 0.5 else self.rng.choice(passing)
            o = self.g.objects[t]
            if self.rng.random() < 0.4 and o.room in self.lex.room_phrase:  # "There is a ... in the kitchen."
                pred = pred.model_copy(update={"room": o.room})
                valid = ground(pred, self.g)
            noun, clauses = self.noun(o.category), self._clauses_text(pred)
            if noun is None or clauses is None:
                self.drop("multi_sentence", "no_noun")
                continue
            text = sw.multi_sentence_text(
                self._target_np(pred, noun),
                noun,
                clauses,
                self.scope_phrase(pred.room),
                self.rng,
                o.kind == "furniture",
            )
            rel = [c.relation for c in pred.clauses]
            detail = {"clauses": len(pred.clauses)}
            items.append(Item("multi_sentence", t, valid, text, rel, pred.room, support, detail, pred))
        return items

    def synonym(self) -> list[Item]:
        items: list[Item] = []
        cats = set(self.by_cat)
        for t in self._visible_targets():
            o = self.g.objects[t]
            words = sw.usable_synonyms(o.category, cats)
            if not words:
                continue
            options = self._synonym_preds(t)
            if not options:
                self.drop("synonym", "no_wording")
                continue
            pred, valid, support = self.rng.choice(options)
            clauses = self._clauses_text(pred)
            if clauses is None:
                self.drop("synonym", "no_noun")
                continue
            word = self.rng.choice(words)
            text = sw.noun_phrase_text(self._target_np(pred, word), clauses, self.scope_phrase(pred.room), self.rng)
            rel = (["room"] if pred.room else []) + [c.relation for c in pred.clauses] or ["attribute"]
            detail = {"word": word, "hypernym": len(sw.SYNONYM_WORDS[word]) > 2}
            items.append(Item("synonym", t, valid, text, rel, pred.room, support, detail, pred))
        return items

    def _synonym_preds(self, t: int) -> list[tuple[Predicate, list[int], list[int]]]:
        """The room predicate (if it passes QC as a simple query) and the passing hard predicates."""
        o = self.g.objects[t]
        out = []
        if o.room in self.lex.room_phrase:
            pred = Predicate(target=Ref(category=o.category), room=o.room)
            reason, valid, support = check_query(pred, t, "simple", self.g, self.vis, self.avis)
            if reason is None and len(valid) <= self.cfg.max_valid:
                out.append((pred, valid, support))
        out += self._passing_preds(t)[0]
        return out

    def _visible_targets(self) -> list[int]:
        return [i for ids in self.by_cat.values() for i in ids if self.seen(i)]

    # -- assembly
    def _item(
        self,
        form: str,
        target: int,
        valid: list[int],
        text: str,
        named: str | None,
        detail: dict[str, Any],
        relation: str | list[str],
        support: Sequence[int] = (),
    ) -> Item:
        rel: str | list[str] = (
            (["room", *([relation] if isinstance(relation, str) else relation)]) if named else relation
        )
        return Item(form, target, sorted(valid), text, rel, named, list(support), detail)

    def pick(self, items: list[Item], n: int) -> list[Item]:
        """Up to ``n`` items, categories and kinds balanced, at most one per (target, kind)."""
        pool = list(items)
        self.rng.shuffle(pool)
        used_cat: dict[str, int] = {}
        used_kind: dict[str, int] = {}
        seen: set[tuple[int, str]] = set()
        out: list[Item] = []
        while pool and len(out) < n:
            pool = [it for it in pool if (it.target, str(it.detail.get("kind", ""))) not in seen]
            if not pool:
                break
            best = min(
                range(len(pool)),
                key=lambda k: (
                    used_cat.get(self.g.objects[pool[k].target].category, 0),
                    used_kind.get(str(pool[k].detail.get("kind", "")), 0),
                    k,
                ),
            )
            it = pool.pop(best)
            cat, kind = self.g.objects[it.target].category, str(it.detail.get("kind", ""))
            used_cat[cat] = used_cat.get(cat, 0) + 1
            used_kind[kind] = used_kind.get(kind, 0) + 1
            seen.add((it.target, kind))
            out.append(it)
        return out

    def to_query(self, n: int, it: Item) -> Query:
        o = self.g.objects[it.target]
        v = self.vis[it.target]
        multi_floor = len(set(self.g.room_floor.values())) > 1
        pred = it.pred or Predicate(target=Ref(category=o.category), room=it.room)
        return Query(
            id=f"{self.scene.name}-sp{n:04d}",
            scene=self.scene.name,
            query=it.text,
            split="simple" if it.room else "hard",
            target_id=it.target,
            valid_ids=it.valid,
            category=o.category,
            relation=it.relation,
            support_ids=it.support,
            room=it.room,
            floor=self.g.floor_of(o) if it.room and multi_floor else None,
            object_type=object_type(o),
            n_views=v.n_views,
            max_pixels=v.max_pixels,
            best_frames=list(v.best_frames),
            predicate=pred,
            form=it.form,
            form_detail=it.detail,
        )


def generate_spatial_set(
    scene: Scene,
    seed: int = 0,
    n_per_form: int = 12,
    qc: QCConfig | None = None,
    cfg: SpatialConfig | None = None,
) -> SpatialSet:
    """Up to ``n_per_form`` queries of every form of :data:`FORMS` for ``scene``, with drop counts."""
    w = _SpatialWriter(scene, seed, qc or QCConfig(), cfg or SpatialConfig())
    shared = w.rng
    queries: list[Query] = []
    available: dict[str, int] = {}
    for form in FORMS:
        w.rng = shared if form in SHARED_STREAM else random.Random(f"spatial:{seed}:{scene.name}:{form}")
        items = getattr(w, form)()
        available[form] = len(items)
        for it in w.pick(items, n_per_form):
            queries.append(w.to_query(len(queries), it))
    drops = {f: dict(sorted(d.items())) for f, d in w.drops.items() if d}
    return SpatialSet(queries=queries, drops=drops, available=available)
