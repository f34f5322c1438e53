"""Support relations measured in 3D between a primary candidate and support candidates.

Each measurement returns ``(satisfied, distance, metrics)`` from axis boxes (and centroids),
so it works on any ``Candidate``. The thresholds mirror the synthetic world's definitions
(``finder.world.queries.qc``: near < 0.6 m box gap, beside < 0.3 m with height overlap, against a
wall < 0.2 m) with slack, because boxes of partially observed objects are smaller than
the objects, which makes measured gaps larger than true ones.

Every pairwise measurement also records the pair's common quantities (``pair_metrics``):
``box_gap`` and ``centroid_distance`` (m), ``vertical_overlap`` (m, negative when the
vertical ranges miss each other), ``footprint_overlap`` (fraction of the primary's floor
footprint over the support's) and, when a view is known, the bearing of the primary from
the support in that camera (``camera_dx`` right, ``camera_dz`` away from the viewer, m).

Definitions that are tolerant on purpose (real boxes overlap, real scans are partial):

- under: the primary is mostly below the support's top - at least ``under_fraction`` (70 %)
  of its height lies below that top - and over the support's footprint (30 % of its own
  footprint or of the support's, or its centre inside: a sink under a wall mirror, whose thin
  footprint lies over the sink's). A drawer unit whose box reaches a little into the desk's
  box above it still counts; a mug standing on the desk (its whole height above the top)
  never does.
- in_front_of / behind: in the viewer's frame (the camera of the primary's best view, the
  frame of the recording a person would look at): the primary is nearer to (farther from)
  that camera than the support by ``lateral_margin``, within ``near_gap`` * 1.5 of it, and
  not beside it by more than its own half width plus the support's (``camera_dx``).
- between: the primary's centre projects inside the corridor between the two supports'
  centres (``between_range`` of its length) and lies within ``between_offset`` of the line;
  up to 1.5 times that offset (+ 0.1 m) it is too close to call, not a violation.
- holds: the support is on the primary or inside it (``on`` / ``inside`` with the roles
  swapped), as in "the shelf with three books on it"; a count counts such supports.
- a support candidate that is the primary candidate itself (``same_object``: box IoU of 0.5 or
  more) never counts as its landmark.
- in_corner (primary-only, from walls): two walls whose directions differ by more than 45°
  both within ``corner_gap`` (0.5 m) of the primary's footprint; the distance is the farther
  wall of the best such pair, and one just past the gap (``inconclusive_factor``,
  ``inconclusive_margin``: a partial box falls short of the corner) is too close to call.
- in_middle (primary-only, from the room's footprint: the polygon of the room the primary is
  bound to, or its box; its edges are the room's walls): the centre of the primary's footprint
  lies inside that polygon and at least ``middle_gap`` (1.0 m) from every edge, or, in a room
  too small for that, ``middle_share`` (0.75) of the room's largest clearance (its inradius: half
  the short side of a rectangle), whichever is less. The middle is the open floor away from every
  wall, not the one centre point: a coffee table 1.2 m out from the sofa's wall of a large living
  room is in its middle. The footprint's centre is tested, not its box, so a large rug centred in
  the room is in its middle. A clearance between ``middle_floor`` (0.6) of the needed one and
  the needed one is too close to call (None); less, or a centre outside its room's polygon (the
  notch of an L-shaped room), is not in the middle (False). Without a room footprint: unknown.
  The viewer plays no part. (The synthetic world's ground truth, ``world.queries.forms_geometry``:
  "yes" at 1.0 m or more, "no" at 0.6 m or less.)
- against_wall with an object landmark ("on the same wall as the window", "along the wall with
  the window", from walls): the primary's footprint within ``wall_gap`` of a wall, and the
  landmark's box within ``same_wall_gap`` (0.4 m: a window or door is set in the wall, a picture
  hangs on it) of a wall on the same line as one of the primary's walls: directions within
  ``same_wall_angle`` (15°) and the wall's midpoint within ``wall_gap`` of that line, so a wall
  split by a doorway is one wall. Each gap just past its limit is too close to call (None).
- same_room ("in the same room as the piano", "in the room with the bed"): one of the landmark's
  candidates, other than the primary itself, lies in the room the primary's footprint is bound
  to (``evidence.rooms.footprint_rooms``); every one of them in another room is False; a
  candidate or landmark in no known room (a scene without room footprints) is unknown.
- facing / opposite / across from: from axis boxes alone, orientation unknown: the two boxes
  stand apart across open floor along one horizontal axis (x or y), a gap along it within
  ``facing_gap`` (0.3-4 m), and their extents along the other horizontal axis overlap by at
  least ``facing_overlap`` (30 %) of the narrower one ("the sofa across from the tv"). Nothing
  is required of their orientation or of the floor between them. Closer than the gap's lower
  end they stand side by side, not across (False); a gap past its upper end but within
  ``inconclusive_factor`` times it plus ``inconclusive_margin`` (as for every distance relation),
  or an overlap short of the share, is too close to call (None). Of the two readings of facing,
  this is the line between the two faces (the boxes' sides across the gap), not the object's
  front: axis boxes carry no front. "across the room from", "on the other side of the room
  from" are its words too (``language.relations``).

Which function measures which relation is the relation table's (``finder.language.relations``:
``RelationDef.measure`` names a function of ``MEASURES``); ``PAIRWISE`` holds the relations of
the pairwise families, built from that table.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from finder import geometry as geo
from finder.language import relations as R
from finder.state import Candidate, RelationType

Measurement = tuple[bool | None, float | None, dict[str, float]]


@dataclass(frozen=True)
class RelationThresholds:
    """Metres (and ratios) that decide each relation."""

    contact_gap: float = 0.10  # on: primary bottom within this of the support top
    penetration: float = 0.05  # on/above: how far the bottom may sink into the support (noise)
    xy_support: float = 0.5  # on/above/under: primary footprint fraction over the support
    near_gap: float = 0.75
    beside_gap: float = 0.4
    wall_gap: float = 0.25
    inside_fraction: float = 0.7
    lateral_margin: float = 0.05  # left_of/right_of: camera-x separation of the centroids
    between_offset: float = 0.6
    between_range: tuple[float, float] = (0.1, 0.9)
    # Candidate boxes come from partial views, so a measurement just past a threshold is
    # "too close to call" (None), not a violation: only beyond limit * factor + margin
    # does a distance relation count as contradicted.
    inconclusive_factor: float = 1.5
    inconclusive_margin: float = 0.1
    z_tolerance: float = 0.1  # beside/next_to: vertical ranges may miss each other by this (rugs)
    under_fraction: float = 0.7  # under: share of the primary's height below the support's top
    under_footprint: float = 0.3  # under: share of the primary's footprint over the support
    corner_gap: float = 0.5  # in_corner: both walls this close to the primary's footprint
    facing_gap: tuple[float, float] = (0.3, 4.0)  # facing: floor gap between the boxes along one axis
    facing_overlap: float = 0.3  # facing: overlap on the other axis, share of the narrower extent
    middle_gap: float = 1.0  # in_middle: the footprint centre this far from every wall (m) ...
    middle_share: float = 0.75  # ... or this share of the room's largest clearance, whichever is less
    middle_floor: float = 0.6  # in_middle: a clearance down to this share of the needed one is too close to call
    same_wall_gap: float = 0.4  # against_wall to a landmark: the landmark's box this close to the wall's line
    same_wall_angle: float = 15.0  # against_wall to a landmark: degrees within which two walls are one line

    def verdict(self, within: bool, distance: float, limit: float) -> bool | None:
        if within:
            return True
        return None if distance < limit * self.inconclusive_factor + self.inconclusive_margin else False


def _box(c: Candidate) -> tuple[np.ndarray, np.ndarray]:
    return np.asarray(c.bbox_min, float), np.asarray(c.bbox_max, float)


def _xy_support(plo, phi, slo, shi) -> tuple[float, bool]:
    """Footprint overlap fraction, and whether the primary's centre lies over the support."""
    frac = geo.xy_overlap(plo, phi, slo, shi)
    c = (plo[:2] + phi[:2]) / 2
    return frac, bool(np.all(c >= slo[:2]) and np.all(c <= shi[:2]))


def on(p: Candidate, s: Candidate, t: RelationThresholds) -> Measurement:
    """Primary rests on the support: its bottom meets the support's top, footprint over it.

    Shelves and cabinets hold objects inside their box, below its top; a primary whose
    bottom lies inside the support's height range (not at its foot) and over its footprint
    also counts ("book on the shelf").
    """
    plo, phi = _box(p)
    slo, shi = _box(s)
    gap = float(plo[2] - shi[2])
    frac, centred = _xy_support(plo, phi, slo, shi)
    over = frac >= t.xy_support or centred
    contact = -t.penetration <= gap <= t.contact_gap
    shelf = slo[2] + 0.15 <= plo[2] < shi[2] - t.penetration
    dist = abs(gap) if over else geo.box_distance(plo, phi, slo, shi)
    ok: bool | None = bool(over and (contact or shelf))
    if not ok and over:
        ok = t.verdict(False, max(gap - t.contact_gap, -t.penetration - gap, 0.0), t.contact_gap)
    return (
        ok,
        dist,
        {
            "vertical_gap": gap,
            "xy_overlap": frac,
            "centre_over_support": float(centred),
            "on_shelf_level": float(shelf and over),
        },
    )


def above(p: Candidate, s: Candidate, t: RelationThresholds) -> Measurement:
    plo, phi = _box(p)
    slo, shi = _box(s)
    gap = float(plo[2] - shi[2])
    frac, centred = _xy_support(plo, phi, slo, shi)
    ok = bool((frac > 0 or centred) and gap >= -t.penetration)
    return ok, max(gap, 0.0), {"vertical_gap": gap, "xy_overlap": frac}


def under(p: Candidate, s: Candidate, t: RelationThresholds) -> Measurement:
    """Primary mostly below the support's top and over its footprint (module docstring).

    A table's box reaches the floor through its legs, so "below the support's bottom"
    would never hold; "below its top" is what under means for furniture.
    """
    plo, phi = _box(p)
    slo, shi = _box(s)
    clearance = float(shi[2] - phi[2])  # positive: primary top below support top
    tall = max(float(phi[2] - plo[2]), 1e-6)
    below = float(np.clip((shi[2] - plo[2]) / tall, 0.0, 1.0))  # share of the primary below the top
    frac, centred = _xy_support(plo, phi, slo, shi)
    frac = max(frac, geo.xy_overlap(slo, shi, plo, phi))  # a wall mirror above the sink: its footprint
    over = frac >= t.under_footprint or centred
    ok: bool | None = bool(over and below >= t.under_fraction)
    if not ok and over and below >= t.under_fraction - 0.2:
        ok = None  # just past the tolerance: a partial box, too close to call
    return (
        ok,
        max(0.0, -clearance),
        {
            "clearance": clearance,
            "below_fraction": below,
            "xy_overlap": frac,
            "below_bottom": float(phi[2] <= slo[2]),
        },
    )


def depth_order(side: str, camera_pose: np.ndarray | None):
    """in_front_of / behind in the viewer's frame (module docstring)."""

    def measure(p: Candidate, s: Candidate, t: RelationThresholds) -> Measurement:
        plo, phi = _box(p)
        slo, shi = _box(s)
        gap = geo.box_distance(plo, phi, slo, shi)
        if camera_pose is None:
            return None, gap, {"box_gap": gap}
        cam = geo.world_to_camera(np.array([p.centroid, s.centroid]), camera_pose)
        dx, dz = float(cam[0, 0] - cam[1, 0]), float(cam[0, 2] - cam[1, 2])
        half = 0.5 * (float(np.max(phi[:2] - plo[:2])) + float(np.max(shi[:2] - slo[:2])))
        ordered = dz < -t.lateral_margin if side == "in_front_of" else dz > t.lateral_margin
        close = gap < t.near_gap * 1.5
        ok = t.verdict(bool(ordered and close and abs(dx) <= half + t.lateral_margin), gap, t.near_gap * 1.5)
        if not ordered:
            ok = False
        return ok, gap, {"box_gap": gap, "camera_dx": dx, "camera_dz": dz}

    return measure


def _proximity(limit: Callable[[RelationThresholds], float], need_z: bool):
    def measure(p: Candidate, s: Candidate, t: RelationThresholds) -> Measurement:
        plo, phi = _box(p)
        slo, shi = _box(s)
        d = geo.box_distance(plo, phi, slo, shi)
        z_overlap = float(min(phi[2], shi[2]) - max(plo[2], slo[2]))
        z_ok = z_overlap > -t.z_tolerance or not need_z
        ok = t.verdict(bool(d < limit(t) and z_ok), d if z_ok else max(d, -z_overlap), limit(t))
        return (
            ok,
            d,
            {
                "box_gap": d,
                "z_overlap": z_overlap,
                "centroid_distance": float(np.linalg.norm(np.subtract(p.centroid, s.centroid))),
            },
        )

    return measure


def near(p: Candidate, s: Candidate, t: RelationThresholds) -> Measurement:
    """Box gap under ``near_gap``, at any height."""
    return _proximity(lambda t: t.near_gap, False)(p, s, t)


def beside(p: Candidate, s: Candidate, t: RelationThresholds) -> Measurement:
    """beside / next_to: box gap under ``beside_gap``, vertical ranges meeting (``z_tolerance``)."""
    return _proximity(lambda t: t.beside_gap, True)(p, s, t)


def inside(p: Candidate, s: Candidate, t: RelationThresholds) -> Measurement:
    plo, phi = _box(p)
    slo, shi = _box(s)
    inter = np.prod(np.maximum(0.0, np.minimum(phi, shi) - np.maximum(plo, slo)))
    vol = np.prod(np.maximum(phi - plo, 1e-6))
    frac = float(min(1.0, inter / vol))
    return bool(frac >= t.inside_fraction), geo.box_distance(plo, phi, slo, shi), {"contained_fraction": frac}


def holds(p: Candidate, s: Candidate, t: RelationThresholds) -> Measurement:
    """Primary holds the support: the support is on it or inside it ("the shelf with three books
    on it"); the inverse of ``on`` and ``inside``, measured as those."""
    ok_on, dist_on, m_on = on(s, p, t)
    ok_in, dist_in, m_in = inside(s, p, t)
    ok = True if (ok_on or ok_in) else (None if ok_on is None or ok_in is None else False)
    dists = [d for d in (dist_on, dist_in) if d is not None]
    return ok, min(dists) if dists else None, {**m_on, **m_in}


def lateral(side: str, camera_pose: np.ndarray | None):
    """left_of / right_of in the image of ``camera_pose`` (the primary's best view)."""

    def measure(p: Candidate, s: Candidate, t: RelationThresholds) -> Measurement:
        d = float(np.linalg.norm(np.subtract(p.centroid, s.centroid)))
        if camera_pose is None:
            return None, d, {"centroid_distance": d}
        cam = geo.world_to_camera(np.array([p.centroid, s.centroid]), camera_pose)
        dx = float(cam[0, 0] - cam[1, 0])  # camera x points right
        ok = bool(dx < -t.lateral_margin if side == "left_of" else dx > t.lateral_margin)
        return ok, d, {"camera_dx": dx, "centroid_distance": d}

    return measure


def facing(p: Candidate, s: Candidate, t: RelationThresholds) -> Measurement:
    """facing / opposite / across from: apart along one horizontal axis, overlapping along the
    other (module docstring); the distance is the gap along that axis."""
    plo, phi = _box(p)
    slo, shi = _box(s)
    gaps = [float(max(slo[a] - phi[a], plo[a] - shi[a])) for a in (0, 1)]
    axis = int(np.argmax(gaps))
    gap, other = gaps[axis], 1 - axis
    narrow = max(min(float(phi[other] - plo[other]), float(shi[other] - slo[other])), 1e-6)
    share = float(min(phi[other], shi[other]) - max(plo[other], slo[other])) / narrow
    metrics = {"facing_gap": gap, "facing_overlap": share, "facing_axis": float(axis)}
    lo, hi = t.facing_gap
    if gap < lo:  # footprints touching or overlapping: side by side, not across
        return False, max(gap, 0.0), metrics
    if share <= 0:  # apart on both axes: diagonal, not across
        return False, gap, metrics
    ok = t.verdict(gap <= hi, gap, hi)
    if ok is True and share < t.facing_overlap:
        ok = None  # overlapping a little: a partial box, too close to call
    return ok, gap, metrics


def between(p: Candidate, a: Candidate, b: Candidate, t: RelationThresholds) -> Measurement:
    """Primary centre in the corridor between two supports (x-y plane)."""
    c = np.asarray(p.centroid, float)[:2]
    ca, cb = np.asarray(a.centroid, float)[:2], np.asarray(b.centroid, float)[:2]
    ab = cb - ca
    span = float(np.linalg.norm(ab))
    if span < 1e-6:
        return False, float(np.linalg.norm(c - ca)), {"span": span}
    s = float(np.dot(c - ca, ab) / span**2)
    off = abs(float(ab[0] * (c - ca)[1] - ab[1] * (c - ca)[0])) / span
    lo, hi = t.between_range
    inside = lo < s < hi
    ok = t.verdict(bool(inside and off < t.between_offset), off, t.between_offset) if inside else False
    return ok, off, {"position": s, "offset": off, "span": span}


def same_object(a: Candidate, b: Candidate, iou: float = 0.5) -> bool:
    """Two candidates of different targets that are one physical object: their boxes' intersection
    over union is at least ``iou`` ("the backpack not next to the bag": the bag phrase also finds
    the backpack itself, which must not count as its own landmark). A book inside a shelf's box
    is not the shelf: the union is the shelf's volume."""
    alo, ahi = _box(a)
    blo, bhi = _box(b)
    inter = float(np.prod(np.maximum(0.0, np.minimum(ahi, bhi) - np.maximum(alo, blo))))
    union = float(np.prod(np.maximum(ahi - alo, 1e-6))) + float(np.prod(np.maximum(bhi - blo, 1e-6))) - inter
    return a.key == b.key or inter >= iou * union


def others(primary: Candidate, supports: list[Candidate]) -> list[Candidate]:
    """The support candidates that are not the primary candidate itself (``same_object``)."""
    return [s for s in supports if not same_object(primary, s)]


def pair_metrics(p: Candidate, s: Candidate, camera_pose: np.ndarray | None = None) -> dict[str, float]:
    """The quantities every pairwise relation card carries (module docstring)."""
    plo, phi = _box(p)
    slo, shi = _box(s)
    out = {
        "box_gap": geo.box_distance(plo, phi, slo, shi),
        "centroid_distance": float(np.linalg.norm(np.subtract(p.centroid, s.centroid))),
        "vertical_overlap": float(min(phi[2], shi[2]) - max(plo[2], slo[2])),
        "footprint_overlap": geo.xy_overlap(plo, phi, slo, shi),
    }
    if camera_pose is not None:
        cam = geo.world_to_camera(np.array([p.centroid, s.centroid]), camera_pose)
        out["camera_dx"] = float(cam[0, 0] - cam[1, 0])
        out["camera_dz"] = float(cam[0, 2] - cam[1, 2])
    return out


def corner(p: Candidate, segs: tuple[np.ndarray, np.ndarray], t: RelationThresholds) -> Measurement:
    """in_corner: two non-parallel walls near the primary's footprint (module docstring)."""
    a, b = segs
    if not len(a):
        return None, None, {}
    d = geo.rect_segment_distance(p.bbox_min, p.bbox_max, a, b)
    dirs = (b - a) / np.maximum(np.linalg.norm(b - a, axis=1, keepdims=True), 1e-9)
    across = np.abs(dirs @ dirs.T) < np.cos(np.radians(45))  # pairs of walls that make a corner
    pair = np.where(across, np.maximum(d[:, None], d[None, :]), np.inf)  # the farther wall of each pair
    gap = float(pair.min()) if pair.size else float("inf")
    ok = t.verdict(gap < t.corner_gap, gap, t.corner_gap) if np.isfinite(gap) else False
    second = float(np.sort(d)[1]) if len(d) > 1 else float("inf")
    return ok, gap, {"nearest_wall": float(d.min()), "second_wall": second, "corner_gap": gap}


def against_wall(wall_distance: float | None, t: RelationThresholds) -> Measurement:
    """against_wall (primary-only, from walls): the footprint within ``wall_gap`` of a wall;
    unknown without walls."""
    if wall_distance is None:
        return None, None, {}
    return wall_distance < t.wall_gap, wall_distance, {"wall_distance": wall_distance}


def _inradius(poly: np.ndarray, samples: int = 49) -> float:
    """The room's largest clearance: the greatest distance from a point inside the polygon to its
    nearest edge (on a ``samples`` x ``samples`` grid over its box; half the short side of a
    rectangle)."""
    lo, hi = poly.min(axis=0), poly.max(axis=0)
    xs, ys = np.meshgrid(np.linspace(lo[0], hi[0], samples), np.linspace(lo[1], hi[1], samples))
    pts = np.column_stack([xs.ravel(), ys.ravel()])
    pts = pts[geo.point_in_polygon(pts, poly)]
    if not len(pts):
        return 0.0
    return float(geo.point_segment_distance(pts, *geo.polygon_edges(poly)).min(axis=1).max())


def middle(p: Candidate, room: np.ndarray | None, t: RelationThresholds) -> Measurement:
    """in_middle (primary-only, from its room's footprint polygon; module docstring). The
    distance is how far the centre falls short of the clearance needed (0 when it has it)."""
    if room is None or len(room) < 3:
        return None, None, {}
    poly = np.asarray(room, float)
    c = (np.asarray(p.bbox_min, float)[:2] + np.asarray(p.bbox_max, float)[:2]) / 2
    clearance = float(geo.point_segment_distance(c, *geo.polygon_edges(poly)).min())
    inside = bool(geo.point_in_polygon(c[None], poly)[0])
    radius = _inradius(poly)
    need = min(t.middle_gap, t.middle_share * radius)
    metrics = {"centre_wall_distance": clearance, "middle_needed": need, "room_inradius": radius}
    ok: bool | None
    if inside and clearance >= need:
        ok = True
    elif inside and clearance >= t.middle_floor * need:
        ok = None  # short of the clearance, not by a wall: a partial box, too close to call
    else:
        ok = False  # by a wall, or outside its room's polygon (the notch of an L-shaped room)
    return ok, max(0.0, need - clearance), metrics


def same_room(
    p: Candidate, supports: list[Candidate], rooms: dict[str, str | None]
) -> tuple[Candidate | None, Measurement]:
    """same_room (module docstring): one of the landmark's candidates (not the primary itself)
    lies in the primary's room (``rooms``: candidate key -> footprint room, ``evidence.rooms``).
    Returns the nearest such landmark (None when none) and the measurement, whose distance is
    the box gap to it."""
    own = rooms.get(p.key)
    lms = others(p, supports)
    placed = [(s, rooms.get(s.key)) for s in lms]
    if own is None or not lms:
        return None, (None, None, {})
    here = [s for s, r in placed if r == own]
    if here:
        nearest = min(here, key=lambda s: geo.box_distance(p.bbox_min, p.bbox_max, s.bbox_min, s.bbox_max))
        gap = geo.box_distance(p.bbox_min, p.bbox_max, nearest.bbox_min, nearest.bbox_max)
        return nearest, (True, gap, {"box_gap": gap, "landmarks_in_room": float(len(here))})
    if any(r is None for _, r in placed):
        return None, (None, None, {"landmarks_in_room": 0.0})  # a landmark in no known room: cannot tell
    return None, (False, None, {"landmarks_in_room": 0.0})


def same_wall(p: Candidate, s: Candidate, segs: tuple[np.ndarray, np.ndarray], t: RelationThresholds) -> Measurement:
    """against_wall with an object landmark: the primary against a wall whose line the landmark is
    on (module docstring); the distance is the larger of the two wall gaps."""
    a, b = segs
    if not len(a):
        return None, None, {}
    dp = geo.rect_segment_distance(p.bbox_min, p.bbox_max, a, b)
    ds = geo.rect_segment_distance(s.bbox_min, s.bbox_max, a, b)
    mine = np.flatnonzero(dp < t.wall_gap)
    mine = mine if len(mine) else np.array([int(np.argmin(dp))])
    u = (b - a) / np.maximum(np.linalg.norm(b - a, axis=1, keepdims=True), 1e-9)
    sin = np.abs(u[mine, 0][:, None] * u[:, 1][None] - u[mine, 1][:, None] * u[:, 0][None])
    mid = (a + b) / 2  # each wall's midpoint, off the line of each of the primary's walls
    off = np.abs(
        u[mine, 0][:, None] * (mid[None, :, 1] - a[mine, 1][:, None])
        - u[mine, 1][:, None] * (mid[None, :, 0] - a[mine, 0][:, None])
    )
    line = ((sin < np.sin(np.radians(t.same_wall_angle))) & (off < t.wall_gap)).any(axis=0)
    d_prim, d_land = float(dp.min()), float(ds[line].min())
    against = t.verdict(d_prim < t.wall_gap, d_prim, t.wall_gap)
    on_line = t.verdict(d_land < t.same_wall_gap, d_land, t.same_wall_gap)
    ok = False if False in (against, on_line) else (True if against and on_line else None)
    return ok, max(d_prim, d_land), {"wall_distance": d_prim, "landmark_wall_distance": d_land}


def best_same_wall(
    primary: Candidate, supports: list[Candidate], segs: tuple[np.ndarray, np.ndarray], t: RelationThresholds
) -> tuple[Candidate, Measurement] | None:
    """The landmark candidate that best bears out "against the same wall as": satisfied first, then nearest."""
    best = None
    for s in others(primary, supports):
        m = same_wall(primary, s, segs, t)
        rank = (m[0] is not True, m[1] if m[1] is not None else np.inf, s.key)
        if best is None or rank < best[0]:
            best = (rank, s, m)
    return None if best is None else (best[1], best[2])


PairMeasure = Callable[[Candidate, Candidate, RelationThresholds], Measurement]
# the measuring functions the relation table names (``RelationDef.measure``); lateral and
# depth_order take the relation and the viewer's camera pose and return the pairwise measure
MEASURES: dict[str, Callable[..., object]] = {
    "on": on,
    "above": above,
    "under": under,
    "inside": inside,
    "holds": holds,
    "near": near,
    "beside": beside,
    "lateral": lateral,
    "depth_order": depth_order,
    "facing": facing,
    "against_wall": against_wall,
    "corner": corner,
    "middle": middle,
    "same_wall": same_wall,
    "same_room": same_room,
    "between": between,
}


def _pairwise(d: R.RelationDef) -> Callable[[np.ndarray | None], PairMeasure]:
    fn = MEASURES[d.measure or ""]
    if d.viewer_frame:
        return lambda pose: fn(d.type, pose)  # type: ignore[return-value]
    return lambda pose: fn  # type: ignore[return-value]


# relation -> (camera pose -> measure), for the pairwise families of the relation table
PAIRWISE: dict[str, Callable[[np.ndarray | None], PairMeasure]] = {
    d.type: _pairwise(d) for d in R.TABLE if d.pairwise and d.measured
}


def best_pairwise(
    relation: RelationType,
    primary: Candidate,
    supports: list[Candidate],
    t: RelationThresholds,
    camera_pose: np.ndarray | None = None,
    negated: bool = False,
) -> tuple[Candidate, Measurement] | None:
    """The support candidate that best bears out ``relation``: satisfied first, then nearest.

    Negated ("not on the shelf"): the relation must hold for NO support candidate, so the
    answer is the support that comes closest to satisfying it, with the verdict inverted
    (satisfied when that one does not satisfy it; unknown stays unknown).
    """
    measure = PAIRWISE[relation](camera_pose)
    best = None
    for s in others(primary, supports):
        ok, dist, metrics = measure(primary, s, t)
        m = (ok, dist, {**pair_metrics(primary, s, camera_pose), **metrics})
        rank = (m[0] is not True, m[1] if m[1] is not None else np.inf, s.key)
        if best is None or rank < best[0]:
            best = (rank, s, m)
    if best is None:
        return None
    sup, (ok, dist, metrics) = best[1], best[2]
    if negated:
        ok = None if ok is None else not ok
    return sup, (ok, dist, metrics)


def count_satisfying(
    relation: RelationType,
    primary: Candidate,
    supports: list[Candidate],
    t: RelationThresholds,
    camera_pose: np.ndarray | None = None,
) -> tuple[int, int]:
    """(support candidates measured as satisfying ``relation``, those too close to call)."""
    measure = PAIRWISE[relation](camera_pose)
    verdicts = [measure(primary, s, t)[0] for s in others(primary, supports)]
    return sum(v is True for v in verdicts), sum(v is None for v in verdicts)


def best_between(
    primary: Candidate, first: list[Candidate], second: list[Candidate], t: RelationThresholds
) -> tuple[tuple[Candidate, Candidate], Measurement] | None:
    """The pair of distinct supports (one from each list) that best frames the primary."""
    best = None
    seconds = others(primary, second)
    for a in others(primary, first):
        for b in seconds:
            if same_object(a, b):
                continue
            m = between(primary, a, b, t)
            rank = (m[0] is not True, m[1], a.key, b.key)
            if best is None or rank < best[0]:
                best = (rank, (a, b), m)
    return None if best is None else (best[1], best[2])
