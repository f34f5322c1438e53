"""Ground truth of the spatial set's order and count forms: ``lateral``, ``ordinal``, ``count``.

These forms were added to the spatial set in its version 2; :mod:`finder.world.queries.spatial` calls
the ``*_items`` functions below from its writer (same scopes, visibility rules, drop counting
and ``form_detail`` conventions as the other forms) and each form draws from a random stream
of its own, so adding them left the earlier forms' queries unchanged. Wordings live in
:mod:`finder.world.queries.spatial_wording`; thresholds are :class:`~finder.world.queries.spatial.SpatialConfig`
fields.

*Viewer frame.* "Left" and "right" are the viewer's, as the planner reads them
(``finder.plan.grammar``): the camera of a recording frame that shows the objects, camera x
growing to the right (``finder.evidence.ranking`` ranks "leftmost" by the candidates'
centroids in the camera frame of the one frame that shows most of them). Which frame that is
depends on the views the loop happens to use, so the ground truth asks the order to hold in
*every* frame a viewer could use: the *views* of a scope are the frames of the recording that
show at least two of its instances (GT instance masks, at least ``lateral_view_pixels`` pixels
at QC's reference resolution - the anchor threshold, lower than the target's, so that a
glimpse counts as a view). In each view every instance's GT centroid is put in that camera's
frame (instances out of that view too, as the loop does with the candidates it ranks).

- ``lateral``: "the leftmost / rightmost X" (``order`` "min" / "max" of camera x). Needs >= 2
  instances in scope, all visible (QC ``min_views``), at least one view, the same instance
  first in every view, and in every view a gap of at least ``lateral_margin`` (0.3 m) of
  camera x between it and every other instance. Besides, wherever the winner and another
  instance are both in view, their order across the image (the column a person sees) must be
  the camera-x order too (a near object can sit further left in the image than a far one
  that is further left in metres). Drop reasons: ``too_few_instances``,
  ``scope_not_visible``, ``no_common_view``, ``order_changes`` (another instance first in some
  view), ``margin`` (first everywhere, but closer than the margin in some view),
  ``view_disagrees`` (the image order differs), ``not_seen_together`` (the winner shares
  fewer than ``lateral_together`` (2) views with some other instance: its order against that
  one would be extrapolated from views showing only one of them, which no viewer sees - and
  which the loop's ranking does not trust either).
- ``ordinal``: "the second / third X from the Y" (``kind`` ``distance:k``): instances ranked by
  box gap to a landmark Y unique in scope (the landmarks of ``nearest_farthest``); the one at
  position k (k in ``ordinals``) must differ from positions k-1 and k+1 by at least
  ``distance_margin`` (0.4 m) each, and the scope must hold more than k instances ("the second
  of two" is "the farther one"), all visible. "the second X from the left / right"
  (``kind`` ``lateral:min:k`` / ``lateral:max:k``): the lateral order above at position k,
  the same instance at position k in every view with ``lateral_margin`` to both neighbours.
- ``count``: "the X with N Ys on it" (``relation`` "on": the support graph, Y resting on X;
  a Y held by X another way - inside it, under it - is too close to call) or, for furniture X,
  "the X with N Ys next to it" (``relation`` "next_to": the scene graph's next_to, and a Y at a
  box gap below ``clear_gap`` that is not next to X too close to call) - the per-Y readings of
  the negation form. The target stands in the relation to exactly N >= ``count_min`` Ys of
  its room, none too close to call; every other instance in scope must have a clearly
  different count: its range [clear count, clear + unclear] must not contain N (reasons
  ``not_unique`` when another instance has N too, ``borderline`` when it might have). Only Y
  categories different from X's, the target and its Ys visible.

Everything is deterministic from the scene seed.
"""

from __future__ import annotations

import random
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from finder import geometry as geo
from finder.scene.model import Scene
from finder.world.queries import spatial_wording as sw
from finder.world.queries.qc import QCConfig, SceneGraph, instance_pixel_counts


class OrderConfig(Protocol):
    """The :class:`~finder.world.queries.spatial.SpatialConfig` fields these forms read."""

    @property
    def lateral_margin(self) -> float: ...
    @property
    def lateral_view_pixels(self) -> int: ...
    @property
    def lateral_together(self) -> int: ...
    @property
    def distance_margin(self) -> float: ...
    @property
    def clear_gap(self) -> float: ...
    @property
    def count_min(self) -> int: ...
    @property
    def ordinals(self) -> tuple[int, ...]: ...
    @property
    def max_landmarks(self) -> int: ...


class Writer(Protocol):
    """What the ``*_items`` functions use of the spatial writer (``finder.world.queries.spatial``, which
    imports this module: the writer is typed here structurally, not imported)."""

    scene: Scene
    qc: QCConfig
    g: SceneGraph
    rng: random.Random
    by_cat: dict[str, list[int]]
    views: Views | None

    @property
    def cfg(self) -> OrderConfig: ...
    def scopes(self, cat: str) -> list[tuple[str, str | None, list[int]]]: ...
    def _ranked_scope(self, form: str, cat: str, ids: Sequence[int]) -> str | None: ...
    def drop(self, form: str, reason: str) -> None: ...
    def landmarks(self, room: str, named: str | None, target_cat: str, furniture: bool) -> list[int]: ...
    def noun(self, cat: str) -> str | None: ...
    def scope_phrase(self, room: str | None) -> str: ...
    def seen(self, i: int) -> bool: ...
    def anchor_seen(self, i: int) -> bool: ...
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
    ) -> Any: ...


# ---------------------------------------------------------------- views


@dataclass(frozen=True)
class Views:
    """Camera-to-world pose and the objects seen, per frame of the recording."""

    poses: Mapping[int, np.ndarray]
    seen: Mapping[int, frozenset[int]]

    def common(self, ids: Sequence[int], at_least: int = 2) -> list[int]:
        """Frames that show at least ``at_least`` of ``ids`` (sorted)."""
        want = set(ids)
        return sorted(f for f, s in self.seen.items() if len(want & s) >= at_least)


def scene_views(scene: Scene, qc: QCConfig, base_pixels: int) -> Views:
    """The :class:`Views` of ``scene``: an object is seen in a frame with at least
    ``base_pixels`` pixels of its instance mask (at QC's reference resolution)."""
    k = scene.color_intrinsics
    thr = qc.pixel_threshold(k.width, k.height, base_pixels)
    seen: dict[int, set[int]] = {}
    for obj_id, counts in instance_pixel_counts(scene).items():
        for f, px in counts:
            if px >= thr:
                seen.setdefault(f, set()).add(obj_id)
    poses = {f: np.asarray(scene.frame(f).pose, float) for f in seen if scene.has_frame(f)}
    return Views(poses, {f: frozenset(s) for f, s in seen.items() if f in poses})


def _camera(points: np.ndarray, pose: np.ndarray) -> np.ndarray:
    return geo.world_to_camera(points, pose)


def lateral_position(
    centroids: Mapping[int, Sequence[float]],
    ids: Sequence[int],
    views: Views,
    order: str,
    index: int,
    cfg: OrderConfig,
) -> tuple[int | None, str | None, dict[str, Any]]:
    """``(winner, None, detail)`` or ``(None, reason, detail)``: the instance of ``ids`` at
    position ``index`` (1 = the extreme) of the lateral order (``order`` "min": from the left,
    "max": from the right) in every view of ``ids`` (module docstring)."""
    if len(ids) < max(2, index):
        return None, "too_few_instances", {}
    frames = views.common(ids)
    if not frames:
        return None, "no_common_view", {}
    pts = np.array([centroids[i] for i in ids], float)
    sign = 1.0 if order == "min" else -1.0
    winners: set[int] = set()
    margin, disagrees = np.inf, False
    for f in frames:
        cam = _camera(pts, views.poses[f])
        x = sign * cam[:, 0]
        ranked = np.argsort(x, kind="stable")
        k = int(ranked[index - 1])
        winners.add(ids[k])
        gaps = [abs(x[k] - x[int(ranked[j])]) for j in (index - 2, index) if 0 <= j < len(ids)]
        margin = min(margin, *gaps)
        in_view = [j for j, i in enumerate(ids) if i in views.seen[f]]
        disagrees = disagrees or (k in in_view and not _image_agrees(cam, x, k, in_view))
    detail = {"views": len(frames), "margin": round(float(margin), 4)}
    if len(winners) > 1:
        return None, "order_changes", detail
    if margin < cfg.lateral_margin:
        return None, "margin", detail
    if disagrees:
        return None, "view_disagrees", detail
    winner = winners.pop()
    together = min(sum(winner in views.seen[f] and j in views.seen[f] for f in frames) for j in ids if j != winner)
    detail["together"] = together
    if together < cfg.lateral_together:
        return None, "not_seen_together", detail
    return winner, None, detail


def _image_agrees(cam: np.ndarray, x: np.ndarray, k: int, in_view: list[int]) -> bool:
    """In one view showing instance ``k``: its image column lies on the same side of every
    other instance in view as its camera x (``x``: camera x, signed by the order)."""
    if cam[k, 2] <= 1e-6:
        return True
    u = x / np.maximum(cam[:, 2], 1e-6)  # column direction, in the same sign as x
    return all(cam[j, 2] <= 1e-6 or (u[j] - u[k]) * (x[j] - x[k]) > 0 for j in in_view if j != k)


def ordinal_by_distance(
    g: SceneGraph, ids: Sequence[int], landmark: int, index: int, cfg: OrderConfig
) -> tuple[int | None, str | None, list[tuple[int, float]]]:
    """The instance at position ``index`` of ``ids`` ranked by box gap to ``landmark`` (nearest
    first), with ``distance_margin`` to both neighbours; more than ``index`` instances needed."""
    if len(ids) <= index:
        return None, "too_few_instances", []
    r = sorted(((i, g.gap(i, landmark)) for i in ids), key=lambda p: (p[1], p[0]))
    k = index - 1
    if min(r[k][1] - r[k - 1][1], r[k + 1][1] - r[k][1]) < cfg.distance_margin:
        return None, "margin", r
    return r[k][0], None, r


def count_state(g: SceneGraph, i: int, y: int, relation: str, cfg: OrderConfig) -> str:
    """``"yes"`` / ``"no"`` / ``"borderline"``: does object ``y`` stand ``relation`` to ``i``
    ("on": y rests on i; "next_to": y is next to i)? The readings of the negation form."""
    o = g.objects[y]
    if relation == "on":
        if o.support != i:
            return "no"
        return "yes" if o.support_relation == "on" else "borderline"
    if y in g.adj["next_to"].get(i, ()):
        return "yes"
    held = o.support == i or g.objects[i].support == y
    return "borderline" if held or g.gap(i, y) < cfg.clear_gap else "no"


def count_ranges(
    g: SceneGraph, ids: Sequence[int], ycat: str, relation: str, cfg: OrderConfig
) -> dict[int, tuple[int, int, list[int]]]:
    """Per instance: (Ys clearly in the relation, Ys too close to call, the former's ids), over
    the ``ycat`` objects of its room."""
    out = {}
    for i in ids:
        room = g.objects[i].room
        ys = [j for j, o in sorted(g.objects.items()) if o.category == ycat and o.room == room and j != i]
        states = {j: count_state(g, i, j, relation, cfg) for j in ys}
        yes = [j for j, s in states.items() if s == "yes"]
        out[i] = (len(yes), sum(s == "borderline" for s in states.values()), yes)
    return out


def count_target(
    ranges: Mapping[int, tuple[int, int, list[int]]], target: int, cfg: OrderConfig
) -> tuple[int | None, str | None]:
    """``(N, None)`` when ``target`` has exactly N >= ``count_min`` Ys (none unclear) and every
    other instance a clearly different count, else ``(None, reason)``; reason None means the
    target has no count to word (fewer than ``count_min``)."""
    n, unclear, _ = ranges[target]
    if n < cfg.count_min:
        return None, None
    if unclear:
        return None, "borderline"
    for i, (m, u, _) in ranges.items():
        if i == target:
            continue
        if m == n and not u:
            return None, "not_unique"
        if m <= n <= m + u:
            return None, "borderline"
    return n, None


# ---------------------------------------------------------------- generation


def _views(w: Writer) -> Views:
    if w.views is None:
        w.views = scene_views(w.scene, w.qc, w.cfg.lateral_view_pixels)
    return w.views


def _centroids(w: Writer) -> dict[int, tuple[float, ...]]:
    return {i: tuple(o.centroid) for i, o in w.g.objects.items()}


def _ranking_detail(r: Sequence[tuple[int, float]], k: int) -> dict[str, Any]:
    near = [abs(r[k][1] - r[j][1]) for j in (k - 1, k + 1) if 0 <= j < len(r)]
    return {"ranking": [[i, round(float(v), 4)] for i, v in r], "margin": round(float(min(near)), 4)}


def lateral_items(w: Writer) -> list[Any]:
    """``lateral`` wordings: the leftmost / rightmost instance of each scope."""
    form, items = "lateral", []
    for cat in sorted(w.by_cat):
        for _room, named, ids in w.scopes(cat):
            if len(ids) < 2:
                continue
            noun = w._ranked_scope(form, cat, ids)
            if noun is None:
                continue
            for order in ("min", "max"):
                winner, reason, detail = lateral_position(_centroids(w), ids, _views(w), order, 1, w.cfg)
                if winner is None:
                    w.drop(form, reason or "margin")
                    continue
                text = sw.lateral_text(order, noun, w.scope_phrase(named), w.rng)
                detail = {"kind": f"lateral:{order}", "order": order, **detail}
                items.append(w._item(form, winner, [winner], text, named, detail, "lateral"))
    return items


def ordinal_items(w: Writer) -> list[Any]:
    """``ordinal`` wordings: "the second X from the Y" and "the second X from the left"."""
    form, items = "ordinal", []
    for cat in sorted(w.by_cat):
        for room, named, ids in w.scopes(cat):
            if len(ids) < 3:
                continue
            noun = w._ranked_scope(form, cat, ids)
            if noun is None:
                continue
            for k in w.cfg.ordinals:
                if len(ids) <= k:
                    continue
                items += _ordinal_lateral(w, cat, named, ids, noun, k)
                items += _ordinal_distance(w, cat, room, named, ids, noun, k)
    return items


def _ordinal_lateral(w: Writer, cat: str, named: str | None, ids: list[int], noun: str, k: int) -> list[Any]:
    items = []
    for order in ("min", "max"):
        winner, reason, detail = lateral_position(_centroids(w), ids, _views(w), order, k, w.cfg)
        if winner is None:
            w.drop("ordinal", reason or "margin")
            continue
        text = sw.ordinal_side_text(k, order, noun, w.scope_phrase(named), w.rng)
        detail = {"kind": f"lateral:{order}:{k}", "index": k, "order": order, **detail}
        items.append(w._item("ordinal", winner, [winner], text, named, detail, "ordinal"))
    return items


def _ordinal_distance(
    w: Writer, cat: str, room: str, named: str | None, ids: list[int], noun: str, k: int
) -> list[Any]:
    furniture = all(w.g.objects[i].kind == "furniture" for i in ids)
    items = []
    for y in w.landmarks(room, named, cat, furniture)[: w.cfg.max_landmarks]:
        ynoun = w.noun(w.g.objects[y].category)
        if ynoun is None:
            continue
        winner, reason, r = ordinal_by_distance(w.g, ids, y, k, w.cfg)
        if winner is None:
            w.drop("ordinal", reason or "margin")
            continue
        text = sw.ordinal_text(k, noun, ynoun, w.scope_phrase(named), w.rng)
        detail = {
            "kind": f"distance:{k}",
            "index": k,
            "landmark_id": y,
            "measure": "box_gap",
            **_ranking_detail(r, k - 1),
        }
        items.append(w._item("ordinal", winner, [winner], text, named, detail, "ordinal", [y]))
    return items


def count_items(w: Writer) -> list[Any]:
    """``count`` wordings: the one instance of a scope with N Ys on it (or next to it)."""
    items: list[Any] = []
    for cat in sorted(w.by_cat):
        for room, named, ids in w.scopes(cat):
            if len(ids) < 2:
                continue
            furniture = all(w.g.objects[i].kind == "furniture" for i in ids)
            for relation in ("on", "next_to") if furniture else ("on",):
                for ycat in _count_categories(w, room, cat, ids, relation):
                    items += _count(w, cat, named, ids, ycat, relation)
    return items


def _count_categories(w: Writer, room: str, cat: str, ids: list[int], relation: str) -> list[str]:
    """Categories of the room (not ``cat``) with at least ``count_min`` objects in ``relation``
    to some instance of ``ids``."""
    cats = sorted({o.category for o in w.g.objects.values() if o.room == room and o.kind in ("furniture", "object")})
    out = []
    for ycat in cats:
        if ycat == cat:
            continue
        ranges = count_ranges(w.g, ids, ycat, relation, w.cfg)
        if any(n >= w.cfg.count_min for n, _, _ in ranges.values()):
            out.append(ycat)
    return out


def _count(w: Writer, cat: str, named: str | None, ids: list[int], ycat: str, relation: str) -> list[Any]:
    ranges = count_ranges(w.g, ids, ycat, relation, w.cfg)
    items = []
    for t in ids:
        n, reason = count_target(ranges, t, w.cfg)
        if n is None:
            if reason is not None:
                w.drop("count", reason)
            continue
        ys = ranges[t][2]
        if not w.seen(t):
            w.drop("count", "target_not_visible")
            continue
        if not all(w.anchor_seen(y) for y in ys):
            w.drop("count", "anchor_not_visible")
            continue
        noun, ynoun = w.noun(cat), w.noun(ycat)
        if noun is None or ynoun is None:
            w.drop("count", "no_noun")
            continue
        text = sw.count_text(relation, n, noun, ynoun, w.scope_phrase(named), w.rng)
        detail = {
            "kind": f"{relation}:{ycat}",
            "relation": relation,
            "landmark_category": ycat,
            "count": n,
            "counts": [[i, m, u] for i, (m, u, _) in sorted(ranges.items())],
            "others_more": any(m > n for i, (m, _, _) in ranges.items() if i != t),
        }
        items.append(w._item("count", t, [t], text, named, detail, ["count", relation], ys))
    return items
