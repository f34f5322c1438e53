"""Quality control for generated queries: visibility from instance masks, and grounding.

Two checks from the paper's dataset construction (Appendix B, Table 7):

- *visibility*: the target must be seen in enough frames with enough pixels
  (``visibility_stats`` reads every instance mask once, with ``np.bincount``);
- *groundability*: a query's wording is a :class:`Predicate` (target noun +
  attributes + relations + optional room/floor scope). :func:`ground` evaluates
  it over **all** objects of the scene graph; the set it returns *is* the query's
  valid set. A wording whose set is empty, too large, or split across rooms is
  dropped, never kept.

Relations come from the scene graph (``support``/``support_relation`` for on,
inside, under) and from box geometry (gaps for near/beside/next_to, distance to
wall segments for against_wall, a corridor test for between).
"""

from __future__ import annotations

import hashlib
import json
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from finder.language.relations import by_family
from finder.scene.model import GTObject, Scene

SUPPORT_RELATIONS = ("on", "inside", "under")
PROXIMITY_RELATIONS = by_family("proximity")  # near, beside, next_to (``finder.language.relations``)


class QCConfig(BaseModel):
    """Thresholds of the visibility and grounding checks (and the relation geometry)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    min_views: int = Field(2, ge=1, description="frames in which the target must be visible")
    min_pixels: int = Field(150, ge=1, description="pixels per view, at ref_resolution")
    ref_resolution: tuple[int, int] = (640, 480)
    anchor_min_views: int = Field(1, ge=0, description="views needed by each support/anchor object")
    anchor_min_pixels: int = Field(60, ge=1)
    max_valid_hard: int = Field(2, ge=1, description="largest valid set a hard wording may denote")
    max_valid_simple: int = Field(4, ge=1, description="largest valid set within a simple query's scope")
    hard_same_room: bool = True  # a hard valid set split across rooms is unintended ambiguity
    near_gap: float = 0.6  # metres between boxes
    beside_gap: float = 0.3
    wall_gap: float = 0.2  # footprint to wall centre line
    between_max_offset: float = 0.6  # target centre to the anchor-anchor segment
    between_max_span: float = 4.0

    def pixel_threshold(self, width: int, height: int, base: int | None = None) -> int:
        """``min_pixels`` scaled from ``ref_resolution`` to a ``width`` x ``height`` image."""
        rw, rh = self.ref_resolution
        return max(1, int(round((base or self.min_pixels) * (width * height) / (rw * rh))))


# ---------------------------------------------------------------- visibility


@dataclass(frozen=True)
class Visibility:
    n_views: int  # frames with at least the pixel threshold
    max_pixels: int
    best_frames: tuple[int, ...]  # frame indices, most pixels first


def _frames_signature(scene: Scene) -> str:
    h = hashlib.sha1()
    meta = Path(scene.root) / "scene.json"
    if meta.is_file():  # a regenerated scene in the same folder invalidates the cache
        h.update(meta.read_bytes())
    for f in scene.frames:
        h.update(f"{f.index}:{f.instance_path.name if f.instance_path else '-'};".encode())
    return h.hexdigest()


def instance_pixel_counts(scene: Scene, *, cache: bool = True) -> dict[int, list[tuple[int, int]]]:
    """Per object id, ``[(frame index, pixels), ...]`` over all frames with instance masks.

    Reads each mask once, bypassing the scene's image cache (a full pass would only
    evict everything else). Cached as ``visibility.json`` in the scene folder.
    """
    from finder.scene.imageio import read_instance

    sig = _frames_signature(scene)
    path = Path(scene.root) / "visibility.json"
    if cache and path.is_file():
        try:
            data = json.loads(path.read_text())
            if data.get("signature") == sig:
                return {int(k): [tuple(p) for p in v] for k, v in data["counts"].items()}
        except (OSError, ValueError, KeyError):
            pass  # a stale or broken cache is recomputed
    counts: dict[int, list[tuple[int, int]]] = {}
    for f in scene.frames:
        if f.instance_path is None:
            continue
        ids = read_instance(f.instance_path).ravel()
        bc = np.bincount(ids[ids > 0])
        for obj_id in np.flatnonzero(bc):
            counts.setdefault(int(obj_id), []).append((f.index, int(bc[obj_id])))
    if cache and Path(scene.root).is_dir():
        try:
            path.write_text(json.dumps({"signature": sig, "counts": {str(k): v for k, v in counts.items()}}))
        except OSError:
            pass  # read-only scene folders are fine, just slower next time
    return counts


def visibility_stats(
    scene: Scene, qc: QCConfig | None = None, *, cache: bool = True, base_pixels: int | None = None, top: int = 5
) -> dict[int, Visibility]:
    """``{obj_id: Visibility}`` with views counted at ``qc``'s pixel threshold for this resolution."""
    qc = qc or QCConfig()
    k = scene.color_intrinsics
    thr = qc.pixel_threshold(k.width, k.height, base_pixels)
    out = {}
    for obj_id, seen in instance_pixel_counts(scene, cache=cache).items():
        ranked = sorted(seen, key=lambda p: (-p[1], p[0]))
        out[obj_id] = Visibility(
            n_views=sum(1 for _, px in seen if px >= thr),
            max_pixels=ranked[0][1] if ranked else 0,
            best_frames=tuple(i for i, _ in ranked[:top]),
        )
    return out


# ---------------------------------------------------------------- the wording as a predicate


class Ref(BaseModel):
    """A noun phrase: canonical category plus attributes it states (colour, size)."""

    model_config = ConfigDict(extra="forbid")
    category: str
    attributes: dict[str, str] = Field(default_factory=dict)


class Clause(BaseModel):
    """One relation of the wording: ``relation`` to any object matching ``anchors``."""

    model_config = ConfigDict(extra="forbid")
    relation: str  # on | inside | under | near | beside | next_to | against_wall | between
    anchors: list[Ref] = Field(default_factory=list)


class Predicate(BaseModel):
    """What a query's text says, in machine-checkable form."""

    model_config = ConfigDict(extra="forbid")
    target: Ref
    clauses: list[Clause] = Field(default_factory=list)
    room: str | None = None  # scope of a simple query
    floor: int | None = None


def room_category(name: str, category: str | None = None) -> str:
    """``Room.category`` or the name without a trailing ``_N`` ("kitchen_2" -> "kitchen")."""
    return (category or re.sub(r"[_\s]*\d+$", "", name)).replace("_", " ")


class SceneGraph:
    """Objects of a scene with the relations the query wording may use."""

    def __init__(self, scene: Scene, qc: QCConfig | None = None):
        self.scene, self.qc = scene, qc or QCConfig()
        self.objects: dict[int, GTObject] = {o.id: o for o in scene.objects if o.kind != "structure"}
        self.room_floor = {r.name: r.floor for r in scene.rooms}
        self.room_cat = {r.name: room_category(r.name, r.category) for r in scene.rooms}
        self._lo = {i: np.asarray(o.bbox_min, float) for i, o in self.objects.items()}
        self._hi = {i: np.asarray(o.bbox_max, float) for i, o in self.objects.items()}
        self.walls = self._walls()
        self.adj = self._relations()
        self._wall_cache: dict[int, bool] = {}

    # -- basic facts
    def floor_of(self, o: GTObject) -> int:
        return self.room_floor.get(o.room, 0) if o.room else 0

    def gap(self, a: int, b: int) -> float:
        d = np.maximum(0.0, np.maximum(self._lo[a] - self._hi[b], self._lo[b] - self._hi[a]))
        return float(np.linalg.norm(d))

    def _walls(self) -> dict[int, list[tuple[np.ndarray, np.ndarray]]]:
        walls: dict[int, list] = {}
        for w in self.scene.walls or []:
            walls.setdefault(int(w.floor or 0), []).append((np.asarray(w.a, float), np.asarray(w.b, float)))
        if not walls:  # fall back to room outlines
            for r in self.scene.rooms:
                try:
                    poly = r.footprint()
                except Exception:
                    continue
                for i in range(len(poly)):
                    walls.setdefault(r.floor, []).append((poly[i], poly[(i + 1) % len(poly)]))
        return walls

    def _relations(self) -> dict[str, dict[int, set[int]]]:
        """``adj[relation][target] = anchors`` for support and proximity relations."""
        adj: dict[str, dict[int, set[int]]] = {r: {} for r in SUPPORT_RELATIONS + PROXIMITY_RELATIONS}
        for o in self.objects.values():
            if o.support in self.objects and o.support_relation in SUPPORT_RELATIONS:
                adj[o.support_relation].setdefault(o.id, set()).add(o.support)
        by_room: dict[str | None, list[int]] = {}
        for o in self.objects.values():
            by_room.setdefault(o.room, []).append(o.id)
        for ids in by_room.values():
            for i, a in enumerate(ids):
                for b in ids[i + 1 :]:
                    oa, ob = self.objects[a], self.objects[b]
                    if oa.support == b or ob.support == a:
                        continue  # a mug on a desk is "on" it, not "next to" it
                    g = self.gap(a, b)
                    if g >= self.qc.near_gap:
                        continue
                    pairs = [("near", a, b), ("near", b, a)]
                    z_overlap = min(self._hi[a][2], self._hi[b][2]) > max(self._lo[a][2], self._lo[b][2])
                    if g < self.qc.beside_gap and z_overlap:
                        pairs += [(r, x, y) for r in ("beside", "next_to") for x, y in ((a, b), (b, a))]
                    for r, x, y in pairs:
                        adj[r].setdefault(x, set()).add(y)
        return adj

    def against_wall(self, obj_id: int) -> bool:
        """Floor-standing and with its footprint within ``wall_gap`` of a wall segment."""
        if obj_id not in self._wall_cache:
            o = self.objects[obj_id]
            ok = o.support_relation == "against_wall"
            if not ok and o.support is None:
                lo, hi = self._lo[obj_id][:2], self._hi[obj_id][:2]
                ok = any(
                    _rect_segment_distance(lo, hi, a, b) < self.qc.wall_gap
                    for a, b in self.walls.get(self.floor_of(o), [])
                )
            self._wall_cache[obj_id] = ok
        return self._wall_cache[obj_id]

    def between(self, t: int, a: int, b: int) -> bool:
        """Target centre lies in the corridor between two anchors of its room."""
        if len({t, a, b}) < 3 or not (self.objects[t].room == self.objects[a].room == self.objects[b].room):
            return False
        c = [np.asarray(self.objects[i].centroid, float)[:2] for i in (t, a, b)]
        ab = c[2] - c[1]
        span = float(np.linalg.norm(ab))
        if span < 1e-6 or span > self.qc.between_max_span:
            return False
        s = float(np.dot(c[0] - c[1], ab) / span**2)
        r = c[0] - c[1]
        off = abs(float(ab[0] * r[1] - ab[1] * r[0])) / span
        return 0.15 < s < 0.85 and off < self.qc.between_max_offset

    # -- matching
    def matches(self, obj_id: int, ref: Ref) -> bool:
        o = self.objects[obj_id]
        return o.category == ref.category and all(o.attributes.get(k) == v for k, v in ref.attributes.items())

    def in_scope(self, o: GTObject, pred: Predicate) -> bool:
        if pred.room is not None and o.room != pred.room:
            return False
        return pred.floor is None or self.floor_of(o) == pred.floor

    def witnesses(self, t: int, clause: Clause) -> list[tuple[int, ...]]:
        """Anchor ids (tuples, pairs for ``between``) that make ``clause`` true for ``t``."""
        rel = clause.relation
        if rel == "against_wall":
            return [()] if self.against_wall(t) else []
        if rel == "between":
            if len(clause.anchors) != 2:
                return []
            near = sorted(
                self.adj["near"].get(t, set())
                | {
                    i
                    for i in self.objects
                    if i != t and self.objects[i].room == self.objects[t].room and self.gap(t, i) < 1.5
                }
            )
            A = [i for i in near if self.matches(i, clause.anchors[0])]
            B = [i for i in near if self.matches(i, clause.anchors[1])]
            return [(a, b) for a in A for b in B if self.between(t, a, b)]
        if rel not in self.adj:
            return []
        return [(a,) for a in sorted(self.adj[rel].get(t, ())) if self.matches(a, clause.anchors[0])]


def ground(pred: Predicate, graph: SceneGraph) -> list[int]:
    """Ids of every object the wording describes (within its scope), sorted."""
    out = []
    for i, o in graph.objects.items():
        if (
            graph.matches(i, pred.target)
            and graph.in_scope(o, pred)
            and all(graph.witnesses(i, c) for c in pred.clauses)
        ):
            out.append(i)
    return sorted(out)


def check_query(
    pred: Predicate,
    target_id: int,
    split: str,
    graph: SceneGraph,
    vis: dict[int, Visibility],
    anchor_vis: dict[int, Visibility] | None = None,
) -> tuple[str | None, list[int], list[int]]:
    """Run all checks; returns ``(drop reason or None, valid_ids, support_ids)``."""
    qc = graph.qc
    v = vis.get(target_id)
    if v is None or v.n_views < qc.min_views:
        return "target_not_visible", [], []
    valid = ground(pred, graph)
    if target_id not in valid:
        return "ungroundable", valid, []
    support: list[int] = []
    av = anchor_vis if anchor_vis is not None else vis
    for c in pred.clauses:
        seen = [
            w
            for w in graph.witnesses(target_id, c)
            if all(av.get(a) and av[a].n_views >= qc.anchor_min_views for a in w)
        ]
        if not seen:
            return "anchor_not_visible", valid, []
        support.extend(a for a in seen[0] if a not in support)
    if split == "hard":
        if len(valid) > qc.max_valid_hard:
            return "ambiguous", valid, support
        if qc.hard_same_room and len({graph.objects[i].room for i in valid}) > 1:
            return "ambiguous_across_rooms", valid, support
    elif len(valid) > qc.max_valid_simple:
        return "ambiguous", valid, support
    return None, valid, support


def _rect_segment_distance(lo: np.ndarray, hi: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """Distance between an axis-aligned rectangle and a segment in the plane (0 if they cross)."""
    # Liang-Barsky clip: does the segment enter the rectangle?
    d, t0, t1 = b - a, 0.0, 1.0
    for p, q in ((-d[0], a[0] - lo[0]), (d[0], hi[0] - a[0]), (-d[1], a[1] - lo[1]), (d[1], hi[1] - a[1])):
        if abs(p) < 1e-12:
            if q < 0:
                break
        else:
            t = q / p
            t0, t1 = (max(t0, t), t1) if p < 0 else (t0, min(t1, t))
    else:
        if t0 <= t1:
            return 0.0

    # otherwise the closest pair involves an endpoint or a corner (both shapes are convex)
    def pt_rect(p: np.ndarray) -> float:
        return float(np.linalg.norm(np.maximum(0.0, np.maximum(lo - p, p - hi))))

    def pt_seg(p: np.ndarray) -> float:
        L = float(np.dot(d, d))
        s = 0.0 if L < 1e-12 else min(1.0, max(0.0, float(np.dot(p - a, d)) / L))
        return float(np.linalg.norm(p - (a + s * d)))

    corners = [lo, hi, np.array([lo[0], hi[1]]), np.array([hi[0], lo[1]])]
    return min([pt_rect(a), pt_rect(b)] + [pt_seg(c) for c in corners])
