"""Procedural apartment layout: rectangular rooms, doorways, walls and windows, on 1-2 floors.

Each floor is a rectangle cut into rooms by a treemap split: the room list is ordered at
random and recursively halved by area, each cut along the longer side, so rooms get about
their type's target area and stay reasonably square. Rooms sharing a long enough wall are
adjacent; a random spanning tree of adjacencies (plus maybe one loop) becomes doorways, so
every room is reachable. Geometry here is 2-D plus heights; meshes are built from it by
``structure_parts``.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from finder.world.scenes.catalog import MAT_PLAIN, MAT_WINDOW, ROOM_ORDER, ROOM_TYPES
from finder.world.scenes.meshes import Part, slab

FLOOR_HEIGHT = 3.0  # vertical offset between floors (m)
CEILING = 2.6  # room height (m)
WALL_T = 0.05  # paint-layer thickness of each room's wall (two rooms share a 10 cm wall)
DOOR_H = 2.1
DOOR_MARGIN = 0.3  # door edge to room corner
PUBLIC = ("living room", "kitchen", "dining room", "hallway")


@dataclass
class Door:
    rooms: tuple[str, str]
    floor: int
    axis: str  # "x": the wall runs along x (a horizontal line y = const); "y": along y
    line: float  # the wall's constant coordinate
    lo: float  # doorway interval along the wall
    hi: float

    @property
    def center(self) -> np.ndarray:
        m = (self.lo + self.hi) / 2
        return np.array([m, self.line]) if self.axis == "x" else np.array([self.line, m])


@dataclass
class RoomPlan:
    name: str
    category: str
    floor: int
    rect: tuple[float, float, float, float]  # x0, y0, x1, y1 (wall centre lines)
    z0: float
    wall_rgb: tuple[int, int, int]
    floor_rgb: tuple[int, int, int]
    floor_mat: int
    doors: list[Door] = field(default_factory=list)
    windows: list[tuple[str, float, float]] = field(default_factory=list)  # side, lo, hi

    @property
    def interior(self) -> tuple[float, float, float, float]:
        x0, y0, x1, y1 = self.rect
        return x0 + WALL_T, y0 + WALL_T, x1 - WALL_T, y1 - WALL_T

    @property
    def area(self) -> float:
        x0, y0, x1, y1 = self.rect
        return (x1 - x0) * (y1 - y0)

    def polygon(self) -> list[tuple[float, float]]:
        x0, y0, x1, y1 = self.rect
        return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]

    def door_front(self, door: Door, depth: float = 0.8) -> np.ndarray:
        """A point ``depth`` metres into this room in front of ``door`` (clamped to the room)."""
        x0, y0, x1, y1 = self.rect
        c = door.center.copy()
        k = 0 if door.axis == "y" else 1  # coordinate that crosses the wall
        mid = ((x0 + x1) / 2, (y0 + y1) / 2)[k]
        half = ((x1 - x0) / 2, (y1 - y0) / 2)[k]
        c[k] = door.line + np.sign(mid - door.line) * min(depth, half)
        return c


@dataclass
class Apartment:
    rooms: list[RoomPlan]
    doors: list[Door]
    outline: dict[int, tuple[float, float, float, float]]  # floor -> outer rectangle

    def room(self, name: str) -> RoomPlan:
        return next(r for r in self.rooms if r.name == name)

    def floors(self) -> dict[str, float]:
        return {str(f): f * FLOOR_HEIGHT for f in sorted(self.outline)}


def _room_types(n: int, floors: int) -> list[list[str]]:
    types = [ROOM_ORDER[i % len(ROOM_ORDER)] for i in range(n)]
    if floors == 1:
        return [types]
    ground = [t for t in types if t in PUBLIC]
    upper = [t for t in types if t not in PUBLIC]
    if not upper:  # both floors need a room
        upper.append(ground.pop())
    return [ground, upper]


def _treemap(rect, items, rng):
    if len(items) == 1:
        return [(rect, items[0][0])]
    areas = np.array([a for _, a in items])
    cum = np.cumsum(areas) / areas.sum()
    k = int(np.argmin(np.abs(cum[:-1] - 0.5))) + 1
    x0, y0, x1, y1 = rect
    if x1 - x0 >= y1 - y0:
        c = round((x0 + cum[k - 1] * (x1 - x0)) / 0.05) * 0.05
        a, b = (x0, y0, c, y1), (c, y0, x1, y1)
    else:
        c = round((y0 + cum[k - 1] * (y1 - y0)) / 0.05) * 0.05
        a, b = (x0, y0, x1, c), (x0, c, x1, y1)
    return _treemap(a, items[:k], rng) + _treemap(b, items[k:], rng)


def _shared(a, b):
    """(axis, line, lo, hi) of the wall two room rects share, or None."""
    ax0, ay0, ax1, ay1 = a
    bx0, by0, bx1, by1 = b
    for line, ok in ((ax1, abs(ax1 - bx0) < 1e-6), (ax0, abs(ax0 - bx1) < 1e-6)):
        if ok:
            lo, hi = max(ay0, by0), min(ay1, by1)
            if hi - lo > 0:
                return "y", line, lo, hi
    for line, ok in ((ay1, abs(ay1 - by0) < 1e-6), (ay0, abs(ay0 - by1) < 1e-6)):
        if ok:
            lo, hi = max(ax0, bx0), min(ax1, bx1)
            if hi - lo > 0:
                return "x", line, lo, hi
    return None


def _floor_plan(types: list[str], floor: int, rng: np.random.Generator):
    """Rects and door edges for one floor; retries orders until rooms are usable and connected."""
    best = None
    for _attempt in range(60):
        order = [types[i] for i in rng.permutation(len(types))]
        items = [(t, ROOM_TYPES[t].area * rng.uniform(0.85, 1.2)) for t in order]
        total = sum(a for _, a in items)
        aspect = rng.uniform(1.1, 1.6)
        W = round(np.sqrt(total * aspect) / 0.05) * 0.05
        H = round(total / W / 0.05) * 0.05
        cells = _treemap((0.0, 0.0, W, H), items, rng)
        bad = 0.0
        for (x0, y0, x1, y1), t in cells:
            short, long_ = sorted((x1 - x0, y1 - y0))
            bad += max(0.0, 1.9 - short) * 10 + max(0.0, long_ / short - (4.0 if t == "hallway" else 2.4))
        edges = []
        for i in range(len(cells)):
            for j in range(i + 1, len(cells)):
                s = _shared(cells[i][0], cells[j][0])
                if s and s[3] - s[2] >= 0.9 + 2 * DOOR_MARGIN:
                    edges.append((i, j, s))
        comp = list(range(len(cells)))

        def find(i):
            while comp[i] != i:
                i = comp[i]
            return i

        for i, j, _ in edges:
            comp[find(i)] = find(j)
        bad += 100.0 * (len({find(i) for i in range(len(cells))}) - 1)
        if best is None or bad < best[0]:
            best = (bad, cells, edges, (0.0, 0.0, W, H))
        if bad == 0.0:
            break
    assert best is not None  # the loop runs at least once
    return best[1], best[2], best[3]


def generate_apartment(n_rooms: int, floors: int, rng: np.random.Generator) -> Apartment:
    """A random apartment of ``n_rooms`` rooms on ``floors`` floors (see module docstring)."""
    rooms: list[RoomPlan] = []
    doors: list[Door] = []
    outline = {}
    names = Counter(t for fl in _room_types(n_rooms, floors) for t in fl)
    seen: Counter = Counter()
    for floor, types in enumerate(_room_types(n_rooms, floors)):
        cells, edges, outer = _floor_plan(types, floor, rng)
        outline[floor] = outer
        base = len(rooms)
        for rect, t in cells:
            seen[t] += 1
            slug = t.replace(" ", "_")
            name = slug if names[t] == 1 else f"{slug}_{seen[t]}"
            rt = ROOM_TYPES[t]
            wall = rt.walls[int(rng.integers(len(rt.walls)))]
            rooms.append(
                RoomPlan(
                    name,
                    t,
                    floor,
                    tuple(round(v, 3) for v in rect),
                    floor * FLOOR_HEIGHT,
                    wall,
                    rt.floor_rgb,
                    rt.floor_mat,
                )
            )
        # random spanning tree (Kruskal on random weights); bathrooms stay leaves when possible
        comp = list(range(len(cells)))

        def find(i):
            while comp[i] != i:
                i = comp[i]
            return i

        # doors prefer to open onto a hallway or the living room, as in real flats
        hub = ("hallway", "living room")
        weights = [
            rng.uniform()
            + 2.0 * (cells[i][1] == "bathroom")
            + 2.0 * (cells[j][1] == "bathroom")
            + 1.0 * (cells[i][1] not in hub and cells[j][1] not in hub)
            for i, j, _ in edges
        ]
        chosen = []
        for e in np.argsort(weights, kind="stable"):
            i, j, s = edges[e]
            if find(i) != find(j):
                comp[find(i)] = find(j)
                chosen.append(e)
        extra = [
            e
            for e in range(len(edges))
            if e not in chosen and "bathroom" not in (cells[edges[e][0]][1], cells[edges[e][1]][1])
        ]
        if extra and len(cells) >= 4 and rng.uniform() < 0.5:
            chosen.append(extra[int(rng.integers(len(extra)))])
        for e in sorted(chosen):
            i, j, (axis, line, lo, hi) = edges[e]
            width = min(rng.uniform(0.85, 0.95), hi - lo - 2 * DOOR_MARGIN)
            a0 = lo + DOOR_MARGIN + width / 2
            c = rng.uniform(a0, max(a0, hi - DOOR_MARGIN - width / 2))
            d = Door(
                (rooms[base + i].name, rooms[base + j].name),
                floor,
                axis,
                line,
                round(c - width / 2, 3),
                round(c + width / 2, 3),
            )
            doors.append(d)
            rooms[base + i].doors.append(d)
            rooms[base + j].doors.append(d)
    for r in rooms:
        _add_windows(r, outline[r.floor], rng)
    return Apartment(rooms, doors, outline)


def _sides(rect):
    """The four walls of a rect as (side, axis, line, lo, hi)."""
    x0, y0, x1, y1 = rect
    return [
        ("south", "x", y0, x0, x1),
        ("north", "x", y1, x0, x1),
        ("west", "y", x0, y0, y1),
        ("east", "y", x1, y0, y1),
    ]


def _add_windows(room: RoomPlan, outer, rng) -> None:
    ox0, oy0, ox1, oy1 = outer
    for side, _axis, line, lo, hi in _sides(room.rect):
        exterior = (
            abs(line - (oy0 if side == "south" else oy1 if side == "north" else ox0 if side == "west" else ox1)) < 1e-6
        )
        if exterior and hi - lo >= 1.8 and (room.category != "bathroom" or rng.uniform() < 0.5):
            w = min(1.4, hi - lo - 1.0) if room.category != "bathroom" else 0.6
            c = rng.uniform(lo + 0.5 + w / 2, max(lo + 0.5 + w / 2, hi - 0.5 - w / 2))
            room.windows.append((side, round(c - w / 2, 3), round(c + w / 2, 3)))


def _gaps(lo, hi, cuts):
    """Pieces of [lo, hi] left after removing the (sorted) intervals ``cuts``."""
    out, cur = [], lo
    for a, b in sorted(cuts):
        if a > cur:
            out.append((cur, a))
        cur = max(cur, b)
    if hi > cur:
        out.append((cur, hi))
    return out


def _wall_slab(axis: str, u0, v0, z0, u1, v1, z1, rgb, mat=MAT_PLAIN) -> Part:
    """A slab given in wall coordinates (u along the wall, v across it)."""
    if axis == "x":
        return slab(u0, v0, z0, u1, v1, z1, rgb, mat)
    return slab(v0, u0, z0, v1, u1, z1, rgb, mat)


def structure_parts(apt: Apartment) -> list[list[Part]]:
    """Per room (in ``apt.rooms`` order): floor, ceiling, painted walls with doorway gaps and
    lintels, windows; door frames go with the first room of their door."""
    per_room: list[list[Part]] = []
    trim = (236, 234, 228)
    index = {r.name: i for i, r in enumerate(apt.rooms)}
    for r in apt.rooms:
        parts: list[Part] = []
        per_room.append(parts)
        x0, y0, x1, y1 = r.rect
        z0, z1 = r.z0, r.z0 + CEILING
        parts.append(slab(x0, y0, z0 - 0.05, x1, y1, z0, r.floor_rgb, r.floor_mat))
        parts.append(slab(x0, y0, z1, x1, y1, z1 + 0.05, (242, 242, 240)))
        for side, axis, line, lo, hi in _sides(r.rect):
            inward = 1.0 if side in ("south", "west") else -1.0
            a, b = sorted((line, line + inward * WALL_T))
            cuts = [(d.lo, d.hi) for d in r.doors if d.axis == axis and abs(d.line - line) < 1e-6]
            for s0, s1 in _gaps(lo, hi, cuts):
                parts.append(_wall_slab(axis, s0, a, z0, s1, b, z1, r.wall_rgb))
            for s0, s1 in cuts:
                parts.append(_wall_slab(axis, s0, a, z0 + DOOR_H, s1, b, z1, r.wall_rgb))
            for wside, w0, w1 in r.windows:
                if wside != side:
                    continue
                f0, f1 = sorted((line + inward * WALL_T, line + inward * (WALL_T + 0.004)))
                g0, g1 = sorted((line + inward * WALL_T, line + inward * (WALL_T + 0.03)))
                for p in (
                    (w0, f0, z0 + 0.9, w1, f1, z0 + 2.1, (180, 210, 235), MAT_WINDOW),
                    (w0 - 0.05, g0, z0 + 0.85, w1 + 0.05, g1, z0 + 0.9, trim, MAT_PLAIN),
                    (w0 - 0.05, g0, z0 + 2.1, w1 + 0.05, g1, z0 + 2.15, trim, MAT_PLAIN),
                    (w0 - 0.05, g0, z0 + 0.9, w0, g1, z0 + 2.1, trim, MAT_PLAIN),
                    (w1, g0, z0 + 0.9, w1 + 0.05, g1, z0 + 2.1, trim, MAT_PLAIN),
                    ((w0 + w1) / 2 - 0.02, g0, z0 + 0.9, (w0 + w1) / 2 + 0.02, g1, z0 + 2.1, trim, MAT_PLAIN),
                ):
                    parts.append(_wall_slab(axis, *p))
    for d in apt.doors:  # door frames: two posts and a header through the whole wall
        parts = per_room[index[d.rooms[0]]]
        z0 = d.floor * FLOOR_HEIGHT
        a, b = d.line - WALL_T - 0.01, d.line + WALL_T + 0.01
        for u0, u1, za, zb in (
            (d.lo, d.lo + 0.05, z0, z0 + DOOR_H),
            (d.hi - 0.05, d.hi, z0, z0 + DOOR_H),
            (d.lo, d.hi, z0 + DOOR_H - 0.05, z0 + DOOR_H),
        ):
            parts.append(_wall_slab(d.axis, u0, a, za, u1, b, zb, trim))
    return per_room


def wall_segments(apt: Apartment) -> list[dict]:
    """Physical wall pieces for ``metadata["walls"]``: full-height pieces between doorways, plus lintels."""
    out = []
    for floor in sorted(apt.outline):
        z0, z1 = floor * FLOOR_HEIGHT, floor * FLOOR_HEIGHT + CEILING
        lines: dict[tuple[str, float], list[tuple[float, float]]] = {}
        for r in apt.rooms:
            if r.floor == floor:
                for _, axis, line, lo, hi in _sides(r.rect):
                    lines.setdefault((axis, round(line, 3)), []).append((lo, hi))
        for (axis, line), ivs in sorted(lines.items()):
            merged: list[tuple[float, float]] = []
            for lo, hi in sorted(ivs):
                if merged and lo <= merged[-1][1] + 1e-6:
                    merged[-1] = (merged[-1][0], max(merged[-1][1], hi))
                else:
                    merged.append((lo, hi))
            cuts = [
                (d.lo, d.hi) for d in apt.doors if d.floor == floor and d.axis == axis and abs(d.line - line) < 1e-6
            ]
            pieces = [
                (s, za, zb)
                for lo, hi in merged
                for s, za, zb in [((a, b), z0, z1) for a, b in _gaps(lo, hi, cuts)]
                + [((a, b), z0 + DOOR_H, z1) for a, b in cuts if lo <= a and b <= hi]
            ]
            for (a, b), za, zb in pieces:
                pa, pb = ([a, line], [b, line]) if axis == "x" else ([line, a], [line, b])
                out.append(
                    {
                        "a": [round(v, 3) for v in pa],
                        "b": [round(v, 3) for v in pb],
                        "floor": floor,
                        "z0": round(za, 3),
                        "z1": round(zb, 3),
                    }
                )
    return out
