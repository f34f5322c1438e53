"""Ground-truth geometry of the group and room-relative forms of the "forms" query set.

Pure functions of a :class:`~finder.world.queries.qc.SceneGraph` (GT boxes) and a room's
polygon, so the tests recompute every valid set from the boxes with the same definitions.
Thresholds are :class:`GroupConfig` fields; their meaning:

*Groups* (instances of one category in one scope):

- ``lone``: one instance whose box gap to every other instance is >= ``lone_gap`` (2.0 m),
  while every other instance has another one within ``group_gap`` (1.0 m): the others stand
  together. Needs >= 3 instances and exactly one such instance.
- ``pair``: two instances within ``group_gap`` of each other, every other instance >=
  ``lone_gap`` from both. Needs >= 3 instances (so the pair is a strict subset) and exactly
  one such pair; the valid set is both members.
- ``middle`` (of a row): 3 or 5 instances (an odd count has a middle) whose centres lie within
  ``row_offset`` (0.3 m) of their principal line in the floor plane, consecutive centres
  between ``row_margin`` (0.3 m) and ``row_spacing`` (2.0 m) apart along it; the middle one by
  position along the line is the valid set.

*Room-relative places* (furniture standing on the floor; distances in the floor plane
between the footprint, an axis-aligned rectangle, and the room polygon's edges):

- ``wall``: footprint within ``wall_near`` (0.25 m) of an edge; "no" at >= ``wall_clear``
  (0.5 m); in between is too close to call ("borderline").
- ``corner``: footprint within ``corner_near`` (0.5 m) of two edges that are not parallel
  (|cos| < 0.5); "no" when fewer than two non-parallel edges lie within ``corner_clear`` (0.8 m).
- ``middle``: centroid >= ``middle_far`` (1.0 m) from every edge; "no" when it is within
  ``middle_clear`` (0.6 m) of one.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from pydantic import BaseModel, ConfigDict

from finder.world.queries.qc import SceneGraph, _rect_segment_distance


class GroupConfig(BaseModel):
    """Thresholds of the group and room-relative forms (see the module docstring)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    group_gap: float = 1.0
    lone_gap: float = 2.0
    row_offset: float = 0.3
    row_margin: float = 0.3
    row_spacing: float = 2.0
    wall_near: float = 0.25
    wall_clear: float = 0.5
    corner_near: float = 0.5
    corner_clear: float = 0.8
    middle_far: float = 1.0
    middle_clear: float = 0.6
    max_purpose_valid: int = 3  # largest valid set of a purpose wording
    hop_clear: float = 0.4  # two_hop: a landmark pair is clearly apart beyond near_gap + this


# ---------------------------------------------------------------- groups


def lone_member(g: SceneGraph, ids: Sequence[int], cfg: GroupConfig) -> tuple[int | None, str | None]:
    """``(the lone instance, None)`` or ``(None, reason)``: "too_few", "none", "not_unique",
    "others_apart"."""
    if len(ids) < 3:
        return None, "too_few"
    lone = [i for i in ids if all(g.gap(i, j) >= cfg.lone_gap for j in ids if j != i)]
    if not lone:
        return None, "none"
    if len(lone) > 1:
        return None, "not_unique"
    x = lone[0]
    rest = [i for i in ids if i != x]
    if not all(any(g.gap(i, j) < cfg.group_gap for j in rest if j != i) for i in rest):
        return None, "others_apart"
    return x, None


def pair_members(g: SceneGraph, ids: Sequence[int], cfg: GroupConfig) -> tuple[list[int], str | None]:
    """``([a, b], None)`` for the one pair of ``ids`` (see the module docstring), else ``([], reason)``."""
    if len(ids) < 3:
        return [], "too_few"
    pairs = []
    for k, a in enumerate(ids):
        for b in ids[k + 1 :]:
            if g.gap(a, b) >= cfg.group_gap:
                continue
            if all(g.gap(c, a) >= cfg.lone_gap and g.gap(c, b) >= cfg.lone_gap for c in ids if c not in (a, b)):
                pairs.append(sorted((a, b)))
    if not pairs:
        return [], "none"
    if len(pairs) > 1:
        return [], "not_unique"
    return pairs[0], None


def row_order(g: SceneGraph, ids: Sequence[int], cfg: GroupConfig) -> tuple[list[int], str | None]:
    """``ids`` ordered along their row (``(order, None)``), or ``([], reason)``: "count",
    "not_a_line", "spacing" (see the module docstring)."""
    if len(ids) not in (3, 5):
        return [], "count"
    pts = np.array([g.objects[i].centroid[:2] for i in ids], float)
    c = pts - pts.mean(axis=0)
    _, _, vt = np.linalg.svd(c, full_matrices=False)
    axis = vt[0]
    along = c @ axis
    off = np.abs(c @ np.array([-axis[1], axis[0]]))
    if float(off.max()) > cfg.row_offset:
        return [], "not_a_line"
    order = np.argsort(along)
    steps = np.diff(along[order])
    if float(steps.min()) < cfg.row_margin or float(steps.max()) > cfg.row_spacing:
        return [], "spacing"
    return [ids[k] for k in order], None


# ---------------------------------------------------------------- the room as a landmark


def room_edges(poly: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """The polygon's edges as ``(a, b)`` point pairs."""
    return [(poly[k], poly[(k + 1) % len(poly)]) for k in range(len(poly))]


def _footprint(g: SceneGraph, i: int) -> tuple[np.ndarray, np.ndarray]:
    o = g.objects[i]
    return np.asarray(o.bbox_min, float)[:2], np.asarray(o.bbox_max, float)[:2]


def edge_distances(g: SceneGraph, i: int, edges: Sequence[tuple[np.ndarray, np.ndarray]]) -> list[float]:
    lo, hi = _footprint(g, i)
    return [_rect_segment_distance(lo, hi, a, b) for a, b in edges]


def _non_parallel(edges: Sequence[tuple[np.ndarray, np.ndarray]], near: list[int]) -> bool:
    dirs = []
    for k in near:
        d = edges[k][1] - edges[k][0]
        n = float(np.linalg.norm(d))
        if n > 1e-9:
            dirs.append(d / n)
    return any(abs(float(np.dot(u, v))) < 0.5 for k, u in enumerate(dirs) for v in dirs[k + 1 :])


def _point_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    d = b - a
    L = float(np.dot(d, d))
    s = 0.0 if L < 1e-12 else min(1.0, max(0.0, float(np.dot(p - a, d)) / L))
    return float(np.linalg.norm(p - (a + s * d)))


def place_state(
    g: SceneGraph, i: int, kind: str, edges: Sequence[tuple[np.ndarray, np.ndarray]], cfg: GroupConfig
) -> str:
    """``"yes"``, ``"no"`` or ``"borderline"``: is instance ``i`` in the corner / middle / against
    a wall (``kind``) of the room whose polygon has ``edges``?"""
    if kind == "middle":
        p = np.asarray(g.objects[i].centroid, float)[:2]
        m = min(_point_segment(p, a, b) for a, b in edges)
        return "yes" if m >= cfg.middle_far else "no" if m <= cfg.middle_clear else "borderline"
    d = edge_distances(g, i, edges)
    if kind == "wall":
        m = min(d)
        return "yes" if m <= cfg.wall_near else "no" if m >= cfg.wall_clear else "borderline"
    if _non_parallel(edges, [k for k, x in enumerate(d) if x <= cfg.corner_near]):
        return "yes"
    return "borderline" if _non_parallel(edges, [k for k, x in enumerate(d) if x < cfg.corner_clear]) else "no"
