"""Room binding, walls and floor height of candidates (the judge's "room_info / pose facts")."""

from __future__ import annotations

import re
from collections import Counter
from typing import TYPE_CHECKING

import numpy as np

from finder import geometry as geo
from finder.errors import FinderError
from finder.language.floors import scope_storey
from finder.state import Candidate, RoomBinding, Scope, ScopePlan

if TYPE_CHECKING:
    from finder.scene import Room, Scene


def usable_rooms(scene: Scene) -> list[Room]:
    """Rooms with a footprint (a polygon or a box); others cannot bind candidates."""
    out = []
    for r in scene.rooms:
        try:
            r.footprint()
        except FinderError:
            continue
        out.append(r)
    return out


def walls(scene: Scene, floor: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Wall segments a (M, 2), b (M, 2) of a storey (all storeys when ``floor`` is None).

    ``scene.walls`` (``scene.json``: ``[{"a": [x, y], "b": [x, y], "floor": 0}, ...]``) is used
    when present: it is drawn from the real walls, with door openings. Otherwise room
    footprint edges stand in for walls (edges across open doorways then count as walls),
    the same fallback as the world generator's query checker.
    """
    a, b = [], []
    for w in scene.walls or []:  # a malformed wall record was ignored, not fatal, when the scene loaded
        if floor is None or w.floor is None or w.floor == floor:
            a.append(np.asarray(w.a, float)[:2])
            b.append(np.asarray(w.b, float)[:2])
    if not a:
        for r in usable_rooms(scene):
            if floor is None or r.floor == floor:
                ea, eb = geo.polygon_edges(r.footprint())
                a.extend(ea)
                b.extend(eb)
    if not a:
        return np.zeros((0, 2)), np.zeros((0, 2))
    return np.array(a), np.array(b)


def wall_distance(cand: Candidate, segs: tuple[np.ndarray, np.ndarray]) -> float | None:
    """Distance from the candidate's box footprint to the nearest wall; None without walls."""
    a, b = segs
    if not len(a):
        return None
    return float(geo.rect_segment_distance(cand.bbox_min, cand.bbox_max, a, b).min())


class FloorEstimator:
    """Floor height under a candidate when the room has no ``z_range``.

    Per sampled frame, the 2nd percentile of the heights of its depth points (most views
    see some floor); a candidate's floor is the lower quartile of those values over frames
    whose camera is within ``storey`` metres of the candidate's bottom (the same storey),
    never above the candidate's own bottom.
    """

    def __init__(self, scene: Scene, n_frames: int = 24, stride: int = 8, storey: float = 2.5):
        self.storey = storey
        idx = scene.frame_indices
        pick = (
            [idx[int(i)] for i in np.unique(np.linspace(0, len(idx) - 1, min(n_frames, len(idx))).astype(int))]
            if idx
            else []
        )
        cam_z, low_z = [], []
        for f in pick:
            try:
                pts = geo.backproject(scene.depth(f), scene.depth_intrinsics, scene.frame(f).pose, stride=stride)
            except (FinderError, OSError, ValueError):
                continue
            if len(pts) >= 20:
                cam_z.append(scene.frame(f).position[2])
                low_z.append(np.percentile(pts[:, 2], 2))
        self.cam_z, self.low_z = np.array(cam_z), np.array(low_z)

    def floor_under(self, cand: Candidate, fallback: float) -> float:
        bottom = cand.bbox_min[2]
        sel = np.abs(self.cam_z - bottom) < self.storey if len(self.cam_z) else np.zeros(0, bool)
        z = float(np.percentile(self.low_z[sel], 25)) if sel.any() else fallback
        return min(z, bottom)


def _norm(s: str) -> str:
    return re.sub(r"[^a-z0-9]+", "_", s.lower()).strip("_")


def parse_floor(name: str) -> int | None:
    """Storey number named by a floor scope: "1", "floor_1", "floor 2" (numbers as the scenes
    number storeys), "ground", "first floor" -> 0 (one reading: ``language.floors.scope_storey``)."""
    return scope_storey(name)


def scope_matches(scope: Scope, room: str | None, category: str | None, floor: int | None) -> bool | None:
    """Whether a candidate in ``room`` (of ``category``) on ``floor`` lies in ``scope``; None: unknown."""
    if scope.kind == "floor":
        want = parse_floor(scope.name)
        if floor is None or want is None:
            return None
        return want == floor
    if room is None:
        return None
    s = _norm(scope.name)
    names = {_norm(room), re.sub(r"_\d+$", "", _norm(room))}
    if category:
        names.add(_norm(category))
    return s in names


def _in_scopes(scopes: list[Scope], room, category, floor, all_kinds: bool) -> bool | None:
    """Hard scopes: every kind must match one of its scopes (AND over kinds, OR within).
    Soft scopes: any match. None when the facts needed are unknown."""
    if not scopes:
        return None
    kinds: dict[str, list[bool | None]] = {}
    for sc in scopes:
        kinds.setdefault(sc.kind, []).append(scope_matches(sc, room, category, floor))
    per_kind = [True if True in v else (None if None in v else False) for v in kinds.values()]
    if not all_kinds:
        return True if True in per_kind else (None if None in per_kind else False)
    if False in per_kind:
        return False
    return None if None in per_kind else True


def bind_room(scene: Scene, cand: Candidate, scope_plan: ScopePlan, margin: float = 0.3) -> RoomBinding:
    """Room of the candidate's centroid (room geometry), or the majority room label of its frames
    when the scene has no room footprints; scope membership from the plan's ScopePlan."""
    rooms = usable_rooms(scene)
    room_name: str | None = None
    category: str | None = None
    floor: int | None = None
    if rooms:
        room_name = geo.room_of(np.array([cand.centroid]), rooms, max_distance=margin)[0]
        if room_name is not None:
            r = next(r for r in rooms if r.name == room_name)
            category, floor = r.category, r.floor
    else:
        frames = [scene.frame(f) for f in cand.frame_indices if scene.has_frame(f)]
        labels = Counter(f.room for f in frames if f.room)
        floors = Counter(f.floor for f in frames if f.floor is not None)
        room_name = min(labels, key=lambda k: (-labels[k], k)) if labels else None
        floor = min(floors, key=lambda k: (-floors[k], k)) if floors else None
    if floor is None and room_name is not None:
        floor = next((r.floor for r in scene.rooms if r.name == room_name), None)
    return RoomBinding(
        room=room_name,
        floor=floor,
        in_hard_scope=_in_scopes(scope_plan.hard_scopes, room_name, category, floor, True),
        in_soft_scope=_in_scopes(scope_plan.soft_scopes, room_name, category, floor, False),
    )


def footprint_rooms(scene: Scene, cands: list[Candidate], margin: float = 0.1) -> dict[str, str | None]:
    """The room of the scene's footprints each candidate's centroid lies in (``margin`` metres
    of tolerance: a mirror on the wall), by candidate key, None for one in no room; empty
    without footprints. One batched test for all candidates of a loop."""
    rooms = usable_rooms(scene)
    if not rooms or not cands:
        return {}
    names = geo.room_of(np.array([c.centroid for c in cands]), rooms, max_distance=margin)
    return {c.key: n for c, n in zip(cands, names)}


def same_room(rooms: dict[str, str | None], a: Candidate, b: Candidate) -> bool | None:
    """Whether two candidates lie in one room (``rooms`` from ``footprint_rooms``); None when
    either lies in none, or the scene has no footprints."""
    ra, rb = rooms.get(a.key), rooms.get(b.key)
    return None if ra is None or rb is None else ra == rb


def room_info(scene: Scene) -> list[str]:
    """One line per room: name, category, floor and height range (the judge's room_info)."""
    out = []
    for r in scene.rooms:
        parts = [f"floor {r.floor}"]
        if r.category:
            parts.insert(0, r.category)
        if r.z_range:
            parts.append(f"z {r.z_range[0]:.2f}-{r.z_range[1]:.2f} m")
        out.append(f"{r.name} ({', '.join(parts)})")
    return out
