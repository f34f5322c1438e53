"""Furniture placement by household rules (beds against walls, chairs around tables, ...).

Pieces stand axis-aligned, turned by a multiple of 90 degrees (``k``: 0 faces +y, 1 faces -x,
2 faces -y, 3 faces +x). A placement is accepted when its 3-D box stays inside the room,
overlaps no other piece (rugs excepted), keeps doorways and the space in front of pieces
clear, and - for tall pieces - does not cover a window. Recipes per room type call a few
helpers: ``against_wall``, ``beside``, ``facing``, ``corner``, ``center``, ``around``;
the recipes and ``furnish``, which applies them, live in ``finder.world.scenes.recipes``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from finder.world.scenes.catalog import FURNITURE, color_rgb
from finder.world.scenes.layout import RoomPlan
from finder.world.scenes.meshes import Part, Surface, build_furniture, surface_mat

SIDES = {"south": 0, "north": 2, "west": 3, "east": 1}


def facing(k: int) -> np.ndarray:
    return np.array([-np.sin(k * np.pi / 2), np.cos(k * np.pi / 2)]).round(9)


@dataclass
class Placed:
    """A furniture piece or small object in world coordinates, before it gets its instance id."""

    category: str
    kind: str
    room: str
    color: str
    parts: list[Part]
    surfaces: list[Surface]
    lo: np.ndarray
    hi: np.ndarray
    yaw: float
    attributes: dict[str, str]
    support: Placed | None = None
    relation: str | None = None
    clear: tuple[float, float, float, float] | None = None  # keep-free zone in front (x0, y0, x1, y1)
    k: int = 0
    id: int = 0
    extra: dict = field(default_factory=dict)


def transform(yaw: float, pos) -> np.ndarray:
    T = np.eye(4)
    c, s = np.cos(yaw), np.sin(yaw)
    T[:2, :2] = [[c, -s], [s, c]]
    T[:3, 3] = pos
    return T


def instantiate(parts: list[Part], surfaces: list[Surface], yaw: float, pos) -> tuple:
    """Move local parts/surfaces to the world; returns (parts, surfaces, lo, hi)."""
    T = transform(yaw, pos)
    out = []
    for p in parts:
        m = p.mesh.copy()
        m.apply_transform(T)
        out.append(Part(m, p.rgb, p.mat))
    verts = np.concatenate([p.mesh.vertices for p in out])
    right_angle = abs(round(yaw / (np.pi / 2)) * np.pi / 2 - yaw) < 1e-6
    surf = []
    for s in surfaces:
        x0, y0, x1, y1 = s.rect
        corners = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]]) @ T[:2, :2].T + T[:2, 3]
        if right_angle:
            a, b = corners.min(0), corners.max(0)
        else:  # keep an inscribed square so the surface never leaves its holder
            c, h = corners.mean(0), 0.7 * min(x1 - x0, y1 - y0) / 2
            a, b = c - h, c + h
        surf.append(Surface(s.tag, s.relation, (a[0], a[1], b[0], b[1]), s.z + pos[2], s.clear))
    return out, surf, verts.min(0), verts.max(0)


def _overlap(alo, ahi, blo, bhi, eps=1e-4) -> bool:
    return bool(np.all(alo[: len(blo)] < bhi - eps) and np.all(blo < ahi[: len(blo)] - eps))


class RoomFurnisher:
    """Places furniture in one room; ``items`` collects the accepted pieces."""

    def __init__(self, room: RoomPlan, rng: np.random.Generator):
        self.room, self.rng = room, rng
        self.items: list[Placed] = []
        x0, y0, x1, y1 = room.interior
        self.inner = np.array([x0, y0]), np.array([x1, y1])
        self.blocks = []  # (lo, hi) 3-D keep-outs: doorways (full height) and windows (tall pieces)
        z0 = room.z0
        for d in room.doors:  # the doorway and 0.9 m in front of it stay free
            f, c = room.door_front(d, 0.9), d.center
            half_w = (d.hi - d.lo) / 2 + 0.15
            pad = np.array([half_w, 0.05]) if d.axis == "x" else np.array([0.05, half_w])
            self.blocks.append((np.r_[np.minimum(f, c) - pad, z0], np.r_[np.maximum(f, c) + pad, z0 + 3]))
        for side, w0, w1 in room.windows:
            k = SIDES[side]
            lo2, hi2 = self._wall_band(k, w0, w1, 0.8)
            self.blocks.append((np.r_[lo2, z0 + 1.0], np.r_[hi2, z0 + 2.1]))

    def _wall_band(self, k, a, b, depth):
        (x0, y0), (x1, y1) = self.inner
        if k == 0:
            return np.array([a, y0]), np.array([b, y0 + depth])
        if k == 2:
            return np.array([a, y1 - depth]), np.array([b, y1])
        if k == 3:
            return np.array([x0, a]), np.array([x0 + depth, b])
        return np.array([x1 - depth, a]), np.array([x1, b])

    def dims(self, cat, override=None):
        spec = FURNITURE[cat]
        w, d, h = (self.rng.uniform(*r) for r in (spec.w, spec.d, spec.h))
        if override:
            w, d, h = (o if o is not None else v for o, v in zip(override, (w, d, h)))
        return round(w, 3), round(d, 3), round(h, 3)

    def try_place(self, cat, xy, k, dims, z=0.0, front_clear=0.3, anchor=None, support=None, relation=None, color=None):
        """Place ``cat`` with footprint centre ``xy`` facing ``k`` if the spot is free; else None."""
        w, d, h = dims
        half = np.array([w / 2, d / 2]) if k % 2 == 0 else np.array([d / 2, w / 2])
        xy = np.asarray(xy, dtype=float)
        lo2, hi2 = xy - half, xy + half
        if np.any(lo2 < self.inner[0] - 1e-6) or np.any(hi2 > self.inner[1] + 1e-6):
            return None
        z0 = self.room.z0 + z
        lo, hi = np.r_[lo2, z0], np.r_[hi2, z0 + h]
        rug = cat == "rug"
        for blo, bhi in self.blocks:
            if _overlap(lo, hi, blo, bhi) and not rug:
                return None
        for it in self.items:
            if rug or it.category == "rug" or it is support:
                continue
            if _overlap(lo, hi, it.lo, it.hi):
                return None
            if it.clear and it is not anchor and _overlap(lo2, hi2, np.array(it.clear[:2]), np.array(it.clear[2:])):
                return None
        spec = FURNITURE[cat]
        color = color or spec.colors[int(self.rng.integers(len(spec.colors)))]
        rgb = color_rgb(color, self.rng.uniform(-0.06, 0.06))
        parts, surfaces = build_furniture(cat, w, d, h, rgb, surface_mat(spec.material, color), self.rng)
        yaw = k * np.pi / 2
        wparts, wsurf, vlo, vhi = instantiate(parts, surfaces, yaw, (xy[0], xy[1], z0))
        if vhi[2] - vlo[2] > 1e-3 and not rug:  # the mesh may stick out of the nominal box a little
            lo, hi = np.minimum(lo, vlo), np.maximum(hi, vhi)
        clear = None
        if front_clear > 0 and not rug:
            f = facing(k)
            c0 = xy + f * (half * np.abs(f)).sum()
            span = half * (1 - np.abs(f))
            a, b = c0 - span, c0 + span + f * front_clear
            clear = tuple(np.minimum(a, b)) + tuple(np.maximum(a, b))
        attrs = {"color": color, "material": spec.material, "size": spec.size}
        p = Placed(
            cat,
            "furniture",
            self.room.name,
            color,
            wparts,
            wsurf,
            lo,
            hi,
            yaw,
            attrs,
            support=support,
            relation=relation,
            clear=clear,
            k=k,
        )
        self.items.append(p)
        return p

    # ------------------------------------------------------------ helpers used by recipes
    def wall_pos(self, k, along, d, gap=0.005):
        (x0, y0), (x1, y1) = self.inner
        return {
            0: (along, y0 + d / 2 + gap),
            2: (along, y1 - d / 2 - gap),
            3: (x0 + d / 2 + gap, along),
            1: (x1 - d / 2 - gap, along),
        }[k]

    def against_wall(
        self, cat, ks=None, dims=None, z=0.0, front_clear=0.4, tries=40, along=None, relation="against_wall", color=None
    ):
        (x0, y0), (x1, y1) = self.inner
        dims = dims or self.dims(cat)
        w, d, _ = dims
        ks = list(ks) if ks is not None else [0, 1, 2, 3]
        for t in range(tries):
            k = ks[int(self.rng.integers(len(ks)))]
            lo, hi = (x0, x1) if k % 2 == 0 else (y0, y1)
            if hi - lo < w:
                continue
            a = along if along is not None and t < tries // 2 else self.rng.uniform(lo + w / 2, hi - w / 2)
            p = self.try_place(cat, self.wall_pos(k, a, d), k, dims, z, front_clear, relation=relation, color=color)
            if p:
                return p
        return None

    def beside(self, anchor, cat, which=None, gap=0.04, dims=None, color=None):
        if anchor is None:
            return None
        dims = dims or self.dims(cat)
        w, d, _ = dims
        f = facing(anchor.k)
        r = np.array([f[1], -f[0]])  # the piece's right-hand side direction
        aw = (anchor.hi[:2] - anchor.lo[:2]) @ np.abs(r)
        back = (anchor.lo[:2] + anchor.hi[:2]) / 2 - f * ((anchor.hi[:2] - anchor.lo[:2]) @ np.abs(f)) / 2
        for s in [which] if which else list(self.rng.permutation([-1, 1])):
            xy = back + f * d / 2 + r * s * (aw / 2 + gap + w / 2)
            p = self.try_place(cat, xy, anchor.k, dims, front_clear=0.3, relation="against_wall", color=color)
            if p:
                return p
        return None

    def facing_piece(self, anchor, cat, gap, turn=True, dims=None, front_clear=0.0, offset=0.0):
        """A piece in front of ``anchor`` (coffee table before a sofa, chair before a desk)."""
        if anchor is None:
            return None
        dims = dims or self.dims(cat)
        f = facing(anchor.k)
        r = np.array([f[1], -f[0]])
        front = (anchor.lo[:2] + anchor.hi[:2]) / 2 + f * ((anchor.hi[:2] - anchor.lo[:2]) @ np.abs(f)) / 2
        k = (anchor.k + 2) % 4 if turn else anchor.k
        return self.try_place(
            cat, front + f * (gap + dims[1] / 2) + r * offset, k, dims, front_clear=front_clear, anchor=anchor
        )

    def corner(self, cat, dims=None):
        (x0, y0), (x1, y1) = self.inner
        dims = dims or self.dims(cat)
        w, d, _ = dims
        m = max(w, d) / 2 + 0.02
        for i in self.rng.permutation(4):
            xy = [(x0 + m, y0 + m), (x1 - m, y0 + m), (x1 - m, y1 - m), (x0 + m, y1 - m)][i]
            p = self.try_place(cat, xy, int(self.rng.integers(4)), dims, front_clear=0.0)
            if p:
                return p
        return None

    def center(self, cat, dims=None, jitter=0.3, front_clear=0.0):
        (x0, y0), (x1, y1) = self.inner
        dims = dims or self.dims(cat)
        k = 0 if (x1 - x0) >= (y1 - y0) else 1
        for _ in range(20):
            xy = np.array([(x0 + x1) / 2, (y0 + y1) / 2]) + self.rng.uniform(-jitter, jitter, 2)
            p = self.try_place(cat, xy, k, dims, front_clear=front_clear)
            if p:
                return p
        return None

    def around(self, table, cat, n):
        """Up to ``n`` chairs around a table, each facing it, tucked slightly under its edge."""
        if table is None:
            return []
        c = (table.lo[:2] + table.hi[:2]) / 2
        half = (table.hi[:2] - table.lo[:2]) / 2
        long_axis = 0 if half[0] >= half[1] else 1
        dims = self.dims(cat)
        across = 1 - long_axis
        slots = []  # (offset from the table centre, direction the chair faces)
        per_side = max(1, int((2 * half[long_axis]) // 0.6))
        for side in (-1, 1):
            for i in range(per_side):
                off, face = np.zeros(2), np.zeros(2)
                off[long_axis] = ((i + 0.5) / per_side * 2 - 1) * (half[long_axis] - 0.3 if per_side > 1 else 0)
                off[across] = side * (half[across] + dims[1] / 2 - 0.08)
                face[across] = -side
                slots.append((off, face))
        for side in (-1, 1):  # the ends
            off, face = np.zeros(2), np.zeros(2)
            off[long_axis] = side * (half[long_axis] + dims[1] / 2 - 0.08)
            face[long_axis] = -side
            slots.append((off, face))
        out, color = [], None
        for off, face in slots:
            if len(out) >= n:
                break
            k = {(0, 1): 0, (-1, 0): 1, (0, -1): 2, (1, 0): 3}[(int(face[0]), int(face[1]))]
            p = self.try_place(cat, c + off, k, dims, front_clear=0.0, anchor=table, support=table, color=color)
            if p:
                p.support, p.relation = None, None  # chairs stand on the floor, next to the table
                color = p.color  # a set of chairs shares one colour
                out.append(p)
        return out


__all__ = ["Placed", "RoomFurnisher", "instantiate", "transform", "facing"]
