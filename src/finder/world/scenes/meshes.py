"""Mesh primitives and furniture shapes, each a list of coloured parts plus support surfaces.

Local frame of a piece: x across (width ``w``), y depth with the *front* facing +y, z up;
the origin is the centre of the footprint on the floor. Placement rotates by a multiple of
90 degrees and translates, so local axis-aligned surfaces stay axis-aligned in the world.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import trimesh

from finder.world.scenes.catalog import MAT_FABRIC, MAT_METAL, MAT_PLAIN, MAT_RUG, MAT_SCREEN, MAT_WOOD

RGB = tuple[int, int, int]


@dataclass
class Part:
    """One primitive mesh with a flat colour and a texture code (see catalog MAT_*)."""

    mesh: trimesh.Trimesh
    rgb: RGB
    mat: int = MAT_PLAIN


@dataclass
class Surface:
    """A place small objects can rest: tag, relation ("on"/"inside"/"under"), rect, height, headroom."""

    tag: str
    relation: str
    rect: tuple[float, float, float, float]  # x0, y0, x1, y1 (local, later world)
    z: float  # height of the resting plane
    clear: float  # free height above it


# ---------------------------------------------------------------- primitives
def box(size, center, rgb: RGB, mat: int = MAT_PLAIN) -> Part:
    m = trimesh.creation.box(extents=np.asarray(size, dtype=float))
    m.apply_translation(center)
    return Part(m, rgb, mat)


def slab(x0, y0, z0, x1, y1, z1, rgb: RGB, mat: int = MAT_PLAIN) -> Part:
    """Box given by its min and max corners (easier to read for panels)."""
    return box((x1 - x0, y1 - y0, z1 - z0), ((x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2), rgb, mat)


def cyl(r: float, h: float, base, rgb: RGB, mat: int = MAT_PLAIN, sections: int = 20, axis: str = "z") -> Part:
    """Cylinder of radius r and length h; ``base`` is the centre of its bottom (axis z) or its middle."""
    m = trimesh.creation.cylinder(radius=r, height=h, sections=sections)
    if axis == "z":
        m.apply_translation((0, 0, h / 2))
    elif axis == "y":
        m.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, (1, 0, 0)))
    elif axis == "x":
        m.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, (0, 1, 0)))
    m.apply_translation(base)
    return Part(m, rgb, mat)


def lathe(profile, base, rgb: RGB, mat: int = MAT_PLAIN, sections: int = 24, scale=(1.0, 1.0)) -> Part:
    """Surface of revolution about z of a (radius, height) profile, bottom centre at ``base``."""
    m = trimesh.creation.revolve(np.asarray(profile, dtype=float), sections=sections)
    m.apply_scale((scale[0], scale[1], 1.0))
    m.apply_translation(base)
    return Part(m, rgb, mat)


def blob(radii, center, rgb: RGB, mat: int = MAT_PLAIN, subdivisions: int = 2) -> Part:
    """Ellipsoid (pillows, foliage, fruit)."""
    m = trimesh.creation.icosphere(subdivisions=subdivisions)
    m.apply_scale(radii)
    m.apply_translation(center)
    return Part(m, rgb, mat)


def shade(rgb: RGB, f: float) -> RGB:
    """A darker (f < 1) or lighter (f > 1) version of a colour, for trims, handles and gaps."""
    r, g, b = (int(max(0, min(255, round(c * f)))) for c in rgb)
    return r, g, b


def surface_mat(material: str, color: str) -> int:
    if material == "wood" and color == "brown":
        return MAT_WOOD
    if material == "fabric":
        return MAT_FABRIC
    if material == "metal":
        return MAT_METAL
    return MAT_PLAIN


STEEL: RGB = (170, 172, 176)
DARK: RGB = (40, 40, 42)
STONE: RGB = (92, 90, 88)
MATTRESS: RGB = (238, 236, 228)


# ---------------------------------------------------------------- furniture shapes
# Every builder takes the piece's size (w across, d deep, h tall; metres), its colour and
# surface material, and an RNG, and returns (parts, surfaces) in the local frame.
Shape = tuple[list[Part], list[Surface]]
FurnitureBuilder = Callable[[float, float, float, RGB, int, np.random.Generator], Shape]

SHELF_BOARD = 0.025  # thickness of bookshelf and shoe-rack boards and sides


def _top(w: float, d: float) -> tuple[float, float, float, float]:
    """The resting rect of a flat top, 2 cm in from every edge."""
    return (-w / 2 + 0.02, -d / 2 + 0.02, w / 2 - 0.02, d / 2 - 0.02)


def _table(w, d, h, color, mat, tag, leg=0.05) -> Shape:
    t = 0.04
    parts = [slab(-w / 2, -d / 2, h - t, w / 2, d / 2, h, color, mat)]
    for sx in (-1, 1):
        for sy in (-1, 1):
            x, y = sx * (w / 2 - leg / 2 - 0.03), sy * (d / 2 - leg / 2 - 0.03)
            parts.append(box((leg, leg, h - t), (x, y, (h - t) / 2), shade(color, 0.85), mat))
    surfaces = [
        Surface(tag, "on", (-w / 2 + 0.03, -d / 2 + 0.03, w / 2 - 0.03, d / 2 - 0.03), h, 0.6),
        Surface(
            "under",
            "under",
            (-w / 2 + leg + 0.06, -d / 2 + leg + 0.06, w / 2 - leg - 0.06, d / 2 - leg - 0.06),
            0.0,
            h - t - 0.03,
        ),
    ]
    return parts, surfaces


def _drawers(w, d, h, color, mat, n, z0=0.06) -> list[Part]:
    """Front panels with small gaps and knobs: reads as a chest of drawers."""
    parts, step = [], (h - z0 - 0.03) / n
    for i in range(n):
        za = z0 + i * step + 0.01
        parts.append(
            slab(-w / 2 + 0.02, d / 2, za, w / 2 - 0.02, d / 2 + 0.012, za + step - 0.02, shade(color, 1.06), mat)
        )
        parts.append(box((0.08, 0.02, 0.02), (0, d / 2 + 0.02, za + step / 2), STEEL, MAT_METAL))
    return parts


def _body(w, d, h, color, mat) -> list[Part]:
    return [slab(-w / 2, -d / 2, 0.0, w / 2, d / 2, h, color, mat)]


def _double_doors(w, d, h, color, mat, top_gap: float, tint: float) -> list[Part]:
    """Two front doors side by side, ``top_gap`` below the top."""
    return [
        slab(
            -w / 2 + 0.02 + i * w / 2,
            d / 2,
            0.05,
            -0.01 + i * w / 2,
            d / 2 + 0.012,
            h - top_gap,
            shade(color, tint),
            mat,
        )
        for i in (0, 1)
    ]


def table(w, d, h, color, mat, rng) -> Shape:
    return _table(w, d, h, color, mat, "table")


def desk(w, d, h, color, mat, rng) -> Shape:
    parts, surfaces = _table(w, d, h, color, mat, "desk")
    parts += [slab(w / 2 - 0.42, -d / 2 + 0.02, 0, w / 2 - 0.04, d / 2 - 0.04, h - 0.04, shade(color, 0.95), mat)]
    parts += [
        box((0.1, 0.02, 0.02), (w / 2 - 0.23, d / 2 - 0.03, h * (k + 0.5) / 3), STEEL, MAT_METAL) for k in range(3)
    ]
    surfaces[1].rect = (-w / 2 + 0.12, -d / 2 + 0.1, w / 2 - 0.5, d / 2 - 0.1)  # knee space beside the drawers
    return parts, surfaces


def side_table(w, d, h, color, mat, rng) -> Shape:
    parts = [
        cyl(w / 2, 0.03, (0, 0, h - 0.03), color, mat, 28),
        cyl(0.025, h - 0.03, (0, 0, 0), shade(color, 0.8), mat),
        cyl(w * 0.32, 0.02, (0, 0, 0), shade(color, 0.8), mat, 24),
    ]
    r = w / 2 * 0.68
    return parts, [Surface("table", "on", (-r, -r, r, r), h, 0.6)]


def _chest(w, d, h, color, mat, n_drawers: int, tag: str) -> Shape:
    parts = _body(w, d, h, color, mat) + _drawers(w, d, h, color, mat, n_drawers)
    return parts, [Surface(tag, "on", _top(w, d), h, 0.6)]


def nightstand(w, d, h, color, mat, rng) -> Shape:
    return _chest(w, d, h, color, mat, 2, "nightstand")


def dresser(w, d, h, color, mat, rng) -> Shape:
    return _chest(w, d, h, color, mat, 3, "dresser")


def cabinet(w, d, h, color, mat, rng) -> Shape:
    parts = _body(w, d, h, color, mat) + _double_doors(w, d, h, color, mat, 0.03, 1.06)
    parts += [box((0.02, 0.02, 0.12), (x, d / 2 + 0.02, h * 0.6), STEEL, MAT_METAL) for x in (-0.04, 0.04)]
    return parts, [Surface("top", "on", _top(w, d), h, 0.6)]


def wardrobe(w, d, h, color, mat, rng) -> Shape:
    parts = _body(w, d, h, color, mat) + _double_doors(w, d, h, color, mat, 0.04, 1.05)
    parts += [box((0.02, 0.025, 0.3), (x, d / 2 + 0.025, h * 0.52), STEEL, MAT_METAL) for x in (-0.05, 0.05)]
    return parts, []


def _shelving(w, d, h, color, mat) -> list[Part]:
    """Two sides and a darker back panel."""
    t = SHELF_BOARD
    return [
        slab(-w / 2, -d / 2, 0, -w / 2 + t, d / 2, h, color, mat),
        slab(w / 2 - t, -d / 2, 0, w / 2, d / 2, h, color, mat),
        slab(-w / 2, -d / 2, 0, w / 2, -d / 2 + 0.015, h, shade(color, 0.8), mat),
    ]


def _board(w, d, z, color, mat) -> Part:
    t = SHELF_BOARD
    return slab(-w / 2 + t, -d / 2 + 0.015, z, w / 2 - t, d / 2, z + t, color, mat)


def _board_surface(tag, w, d, z, step) -> Surface:
    """The resting plane on the board at ``z``, up to the next board ``step`` higher."""
    t = SHELF_BOARD
    return Surface(
        tag, "on", (-w / 2 + t + 0.01, -d / 2 + 0.03, w / 2 - t - 0.01, d / 2 - 0.01), z + t, step - t - 0.02
    )


def bookshelf(w, d, h, color, mat, rng) -> Shape:
    n = int(rng.integers(4, 6))  # shelves; one more board closes the top
    parts, surfaces = _shelving(w, d, h, color, mat), []
    step = (h - 0.05) / n
    for i in range(n + 1):
        z = 0.05 + i * step
        parts.append(_board(w, d, z, color, mat))
        if i < n:
            surfaces.append(_board_surface("shelf", w, d, z, step))
    return parts, surfaces


def shoe_rack(w, d, h, color, mat, rng) -> Shape:
    n = 3  # boards, the top one at full height
    parts, surfaces = _shelving(w, d, h, color, mat), []
    step = (h - SHELF_BOARD) / (n - 1)
    for i in range(n):
        z = i * step
        parts.append(_board(w, d, z, color, mat))
        if i < n - 1:
            surfaces.append(_board_surface("shoe rack", w, d, z, step))
    surfaces.append(Surface("shoe rack", "on", _top(w, d), h, 0.4))
    return parts, surfaces


def tv_stand(w, d, h, color, mat, rng) -> Shape:
    t = 0.03
    parts = [
        slab(-w / 2, -d / 2, h - t, w / 2, d / 2, h, color, mat),
        slab(-w / 2, -d / 2, 0.04, w / 2, d / 2, 0.04 + t, color, mat),
        slab(-w / 2, -d / 2, 0, -w / 2 + t, d / 2, h, color, mat),
        slab(w / 2 - t, -d / 2, 0, w / 2, d / 2, h, color, mat),
        slab(-w / 2, -d / 2, 0, w / 2, -d / 2 + 0.015, h, shade(color, 0.7), mat),
        slab(-t / 2, -d / 2, 0, t / 2, d / 2, h, color, mat),
    ]
    surfaces = [
        Surface("tv stand", "on", _top(w, d), h, 0.6),
        Surface("compartment", "inside", (-w / 2 + t + 0.02, -d / 2 + 0.03, -t, d / 2 - 0.02), 0.04 + t, h - 0.1 - t),
        Surface("compartment", "inside", (t, -d / 2 + 0.03, w / 2 - t - 0.02, d / 2 - 0.02), 0.04 + t, h - 0.1 - t),
    ]
    return parts, surfaces


def tv(w, d, h, color, mat, rng) -> Shape:
    return [
        slab(-w / 2, -0.02, 0.06, w / 2, 0.02, h, color, mat),
        slab(-0.15, -0.08, 0, 0.15, 0.08, 0.015, color, mat),
        slab(-0.03, -0.015, 0.0, 0.03, 0.015, 0.08, color, mat),
        slab(-w / 2 + 0.02, 0.02, 0.08, w / 2 - 0.02, 0.024, h - 0.02, (28, 36, 58), MAT_SCREEN),
    ], []


def sofa(w, d, h, color, mat, rng) -> Shape:
    """Sofa or armchair: base, back, two arms, feet and one seat cushion per ~0.7 m."""
    arm, seat = 0.16, 0.42
    parts = [
        slab(-w / 2, -d / 2, 0.06, w / 2, d / 2, seat - 0.12, shade(color, 0.9), mat),
        slab(-w / 2, -d / 2, 0, w / 2, -d / 2 + 0.2, h, color, mat),
        slab(-w / 2, -d / 2, 0, -w / 2 + arm, d / 2, 0.62, color, mat),
        slab(w / 2 - arm, -d / 2, 0, w / 2, d / 2, 0.62, color, mat),
    ]
    parts += [
        box((0.04, 0.04, 0.06), (sx * (w / 2 - 0.05), sy * (d / 2 - 0.05), 0.03), DARK)
        for sx in (-1, 1)
        for sy in (-1, 1)
    ]
    n = max(1, int(round((w - 2 * arm) / 0.7)))
    cushion = (w - 2 * arm) / n
    for i in range(n):  # separate seat cushions with small gaps
        x0 = -w / 2 + arm + i * cushion
        parts.append(slab(x0 + 0.01, -d / 2 + 0.2, seat - 0.12, x0 + cushion - 0.01, d / 2 - 0.01, seat, color, mat))
    return parts, [
        Surface("seat", "on", (-w / 2 + arm + 0.02, -d / 2 + 0.22, w / 2 - arm - 0.02, d / 2 - 0.05), seat, 0.5)
    ]


def ottoman(w, d, h, color, mat, rng) -> Shape:
    parts = [
        slab(-w / 2, -d / 2, 0.03, w / 2, d / 2, h - 0.06, shade(color, 0.9), mat),
        slab(-w / 2 + 0.01, -d / 2 + 0.01, h - 0.06, w / 2 - 0.01, d / 2 - 0.01, h, color, mat),
    ]
    return parts, [Surface("seat", "on", _top(w, d), h, 0.5)]


def bench(w, d, h, color, mat, rng) -> Shape:
    parts = [
        slab(-w / 2, -d / 2, h - 0.04, w / 2, d / 2, h, color, mat),
        slab(-w / 2 + 0.04, -d / 2 + 0.02, 0, -w / 2 + 0.08, d / 2 - 0.02, h - 0.04, shade(color, 0.85), mat),
        slab(w / 2 - 0.08, -d / 2 + 0.02, 0, w / 2 - 0.04, d / 2 - 0.02, h - 0.04, shade(color, 0.85), mat),
    ]
    return parts, [Surface("seat", "on", _top(w, d), h, 0.5)]


def chair(w, d, h, color, mat, rng) -> Shape:
    s = 0.46  # seat height
    parts = [
        slab(-w / 2, -d / 2, s - 0.04, w / 2, d / 2, s, color, mat),
        slab(-w / 2, -d / 2, s, w / 2, -d / 2 + 0.035, h, color, mat),
    ]
    parts += [
        box(
            (0.035, 0.035, s - 0.04),
            (sx * (w / 2 - 0.02), sy * (d / 2 - 0.02), (s - 0.04) / 2),
            shade(color, 0.85),
            mat,
        )
        for sx in (-1, 1)
        for sy in (-1, 1)
    ]
    return parts, []


def office_chair(w, d, h, color, mat, rng) -> Shape:
    s = 0.48  # seat height
    return [
        box((w, 0.05, 0.03), (0, 0, 0.05), DARK),
        box((0.05, d, 0.03), (0, 0, 0.05), DARK),
        cyl(0.025, s - 0.1, (0, 0, 0.06), STEEL, MAT_METAL),
        slab(-w / 2 + 0.03, -d / 2 + 0.05, s - 0.08, w / 2 - 0.03, d / 2 - 0.03, s, color, mat),
        slab(-w / 2 + 0.05, -d / 2 + 0.02, s + 0.05, w / 2 - 0.05, -d / 2 + 0.08, h, color, mat),
        slab(-0.03, -d / 2 + 0.04, s - 0.05, 0.03, -d / 2 + 0.07, s + 0.08, DARK),
    ], []


def bed(w, d, h, color, mat, rng) -> Shape:
    """Wooden frame, mattress, a duvet in the piece's colour, headboard and feet."""
    parts = [
        slab(-w / 2, -d / 2, 0.08, w / 2, d / 2, 0.3, (120, 84, 52), MAT_WOOD),
        slab(-w / 2 + 0.02, -d / 2 + 0.06, 0.3, w / 2 - 0.02, d / 2 - 0.02, h - 0.03, MATTRESS, MAT_FABRIC),
        slab(-w / 2 + 0.01, -d / 2 + 0.7, h - 0.04, w / 2 - 0.01, d / 2, h, color, MAT_FABRIC),
        slab(-w / 2 - 0.02, -d / 2, 0, w / 2 + 0.02, -d / 2 + 0.06, 1.05, (112, 78, 48), MAT_WOOD),
    ]
    parts += [
        box((0.06, 0.06, 0.08), (sx * (w / 2 - 0.05), sy * (d / 2 - 0.05), 0.04), (90, 62, 40), MAT_WOOD)
        for sx in (-1, 1)
        for sy in (-1, 1)
    ]
    return parts, [Surface("bed", "on", (-w / 2 + 0.08, -d / 2 + 0.12, w / 2 - 0.08, d / 2 - 0.1), h, 0.6)]


def _base_unit(w, d, h, color, mat, doors: bool) -> list[Part]:
    """A kitchen base unit without its top: plinth, carcass and (optionally) two doors with handles."""
    parts = [
        slab(-w / 2 + 0.02, -d / 2, 0, w / 2 - 0.02, d / 2 - 0.06, 0.1, DARK),
        slab(-w / 2, -d / 2, 0.1, w / 2, d / 2 - 0.03, h - 0.04, color, mat),
    ]
    if doors:
        parts += [
            slab(
                -w / 2 + 0.01 + i * w / 2,
                d / 2 - 0.03,
                0.12,
                -0.01 + i * w / 2,
                d / 2 - 0.018,
                h - 0.07,
                shade(color, 1.06),
                mat,
            )
            for i in (0, 1)
        ]
        parts += [box((0.12, 0.02, 0.02), (x, d / 2 - 0.01, h - 0.14), STEEL, MAT_METAL) for x in (-w / 4, w / 4)]
    return parts


def kitchen_counter(w, d, h, color, mat, rng) -> Shape:
    parts = _base_unit(w, d, h, color, mat, doors=True)
    parts.append(slab(-w / 2, -d / 2, h - 0.04, w / 2, d / 2, h, STONE))
    return parts, [Surface("counter", "on", _top(w, d), h, 0.55)]


def stove(w, d, h, color, mat, rng) -> Shape:
    parts = _base_unit(w, d, h, color, mat, doors=False)
    parts += [
        slab(-w / 2, -d / 2, h - 0.04, w / 2, d / 2, h, DARK),
        slab(-w / 2 + 0.05, d / 2 - 0.03, 0.2, w / 2 - 0.05, d / 2 - 0.015, h - 0.15, DARK, MAT_SCREEN),
    ]
    parts += [
        cyl(0.085, 0.012, (sx * w / 4, sy * d / 4, h), (70, 70, 72), MAT_METAL)  # hobs
        for sx in (-1, 1)
        for sy in (-1, 1)
    ]
    parts += [
        cyl(0.018, 0.02, (-w / 2 + 0.1 + i * (w - 0.2) / 3, d / 2 - 0.005, h - 0.08), STEEL, MAT_METAL, 12, "y")
        for i in range(4)
    ]  # knobs
    return parts, [Surface("stove", "on", _top(w, d), h + 0.012, 0.5)]


def sink(w, d, h, color, mat, rng) -> Shape:
    """A base unit whose stone top has a basin opening, with a steel basin and a tap."""
    parts = _base_unit(w, d, h, color, mat, doors=True)
    bw, bd, depth = min(0.5, w - 0.3), min(0.38, d - 0.2), 0.18
    yb0, yb1 = -d / 2 + 0.14, -d / 2 + 0.14 + bd
    parts += [
        slab(-w / 2, -d / 2, h - 0.04, w / 2, yb0, h, STONE),
        slab(-w / 2, yb1, h - 0.04, w / 2, d / 2, h, STONE),
        slab(-w / 2, yb0, h - 0.04, -bw / 2, yb1, h, STONE),
        slab(bw / 2, yb0, h - 0.04, w / 2, yb1, h, STONE),
        slab(-bw / 2, yb0, h - 0.04 - depth, bw / 2, yb1, h - 0.04 - depth + 0.01, STEEL, MAT_METAL),
        slab(-bw / 2, yb0, h - 0.04 - depth, -bw / 2 + 0.01, yb1, h - 0.04, STEEL, MAT_METAL),
        slab(bw / 2 - 0.01, yb0, h - 0.04 - depth, bw / 2, yb1, h - 0.04, STEEL, MAT_METAL),
        slab(-bw / 2, yb0, h - 0.04 - depth, bw / 2, yb0 + 0.01, h - 0.04, STEEL, MAT_METAL),
        slab(-bw / 2, yb1 - 0.01, h - 0.04 - depth, bw / 2, yb1, h - 0.04, STEEL, MAT_METAL),
        cyl(0.015, 0.25, (0, -d / 2 + 0.07, h), STEEL, MAT_METAL, 12),
        box((0.03, 0.16, 0.025), (0, -d / 2 + 0.13, h + 0.24), STEEL, MAT_METAL),
    ]
    surfaces = [
        Surface("basin", "inside", (-bw / 2 + 0.02, yb0 + 0.02, bw / 2 - 0.02, yb1 - 0.02), h - 0.03 - depth, 0.45),
        Surface("ledge", "on", (0.05, -d / 2 + 0.01, w / 2 - 0.02, yb0 - 0.01), h, 0.4),
    ]
    if (w - bw) / 2 > 0.2:
        surfaces += [Surface("counter", "on", (bw / 2 + 0.02, yb0, w / 2 - 0.02, d / 2 - 0.02), h, 0.5)]
    return parts, surfaces


def fridge(w, d, h, color, mat, rng) -> Shape:
    return _body(w, d - 0.02, h, color, mat) + [
        slab(-w / 2 + 0.01, d / 2 - 0.02, 0.02, w / 2 - 0.01, d / 2, h * 0.62, shade(color, 1.04), mat),
        slab(-w / 2 + 0.01, d / 2 - 0.02, h * 0.62 + 0.012, w / 2 - 0.01, d / 2, h - 0.01, shade(color, 1.04), mat),
        box((0.025, 0.03, 0.35), (w / 2 - 0.07, d / 2 + 0.015, h * 0.45), STEEL, MAT_METAL),
        box((0.025, 0.03, 0.2), (w / 2 - 0.07, d / 2 + 0.015, h * 0.75), STEEL, MAT_METAL),
    ], []


def toilet(w, d, h, color, mat, rng) -> Shape:
    parts = [
        lathe(
            [(0, 0), (0.13, 0), (0.12, 0.22), (0.2, 0.36), (0.2, 0.41), (0, 0.41)],
            (0, 0.06, 0),
            color,
            mat,
            scale=(0.95, 1.25),
        ),
        lathe(
            [(0, 0), (0.21, 0), (0.21, 0.025), (0, 0.025)], (0, 0.07, 0.41), shade(color, 0.97), mat, scale=(0.95, 1.25)
        ),
        slab(-w / 2, -d / 2, 0.38, w / 2, -d / 2 + 0.19, h, color, mat),
        box((0.06, 0.02, 0.02), (w / 2 - 0.08, -d / 2 + 0.2, h - 0.06), STEEL, MAT_METAL),
    ]
    return parts, [Surface("ledge", "on", (-w / 2 + 0.03, -d / 2 + 0.02, w / 2 - 0.03, -d / 2 + 0.17), h, 0.4)]


def bathtub(w, d, h, color, mat, rng) -> Shape:
    t = 0.07
    parts = [
        slab(-w / 2, -d / 2, 0, w / 2, d / 2, 0.08, color, mat),
        slab(-w / 2, -d / 2, 0, -w / 2 + t, d / 2, h, color, mat),
        slab(w / 2 - t, -d / 2, 0, w / 2, d / 2, h, color, mat),
        slab(-w / 2, -d / 2, 0, w / 2, -d / 2 + t, h, color, mat),
        slab(-w / 2, d / 2 - t, 0, w / 2, d / 2, h, color, mat),
        cyl(0.02, 0.15, (-w / 2 + 0.2, -d / 2 + 0.04, h), STEEL, MAT_METAL, 12),
    ]
    return parts, [
        Surface("tub", "inside", (-w / 2 + t + 0.03, -d / 2 + t + 0.03, w / 2 - t - 0.03, d / 2 - t - 0.03), 0.08, 0.45)
    ]


def washing_machine(w, d, h, color, mat, rng) -> Shape:
    parts = _body(w, d, h, color, mat) + [
        cyl(0.2, 0.02, (0, d / 2 + 0.01, h * 0.45), STEEL, MAT_METAL, 28, "y"),
        cyl(0.15, 0.03, (0, d / 2 + 0.02, h * 0.45), (60, 70, 84), MAT_SCREEN, 28, "y"),
        slab(-w / 2 + 0.03, d / 2, h - 0.12, w / 2 - 0.03, d / 2 + 0.01, h - 0.03, shade(color, 0.9)),
    ]
    return parts, [Surface("top", "on", _top(w, d), h, 0.5)]


def rug(w, d, h, color, mat, rng) -> Shape:
    return [slab(-w / 2, -d / 2, 0, w / 2, d / 2, h, color, MAT_RUG)], [Surface("rug", "on", _top(w, d), h, 1.5)]


def floor_lamp(w, d, h, color, mat, rng) -> Shape:
    return [
        cyl(0.16, 0.03, (0, 0, 0), DARK),
        cyl(0.015, h - 0.3, (0, 0, 0.03), STEEL, MAT_METAL, 12),
        lathe([(0, 0), (0.19, 0), (0.13, 0.32), (0, 0.32)], (0, 0, h - 0.32), color, MAT_FABRIC),
    ], []


def coat_rack(w, d, h, color, mat, rng) -> Shape:
    parts = [cyl(0.2, 0.03, (0, 0, 0), color, mat), cyl(0.02, h, (0, 0, 0), color, mat, 12)]
    parts += [
        box((0.16, 0.02, 0.02), (0.08 * np.cos(a), 0.08 * np.sin(a), h - 0.12), color, mat) for a in (0, 1.6, 3.1, 4.7)
    ]
    parts.append(slab(-0.18, -0.06, h - 0.85, 0.0, 0.06, h - 0.15, (60, 70, 110), MAT_FABRIC))  # a hung coat
    return parts, []


def mirror(w, d, h, color, mat, rng) -> Shape:
    return [
        slab(-w / 2, -0.015, 0, w / 2, 0.015, h, color, mat),
        slab(-w / 2 + 0.03, 0.015, 0.03, w / 2 - 0.03, 0.02, h - 0.03, (196, 208, 218), MAT_SCREEN),
    ], []


def potted_plant(w, d, h, color, mat, rng) -> Shape:
    parts = [
        lathe([(0, 0), (0.16, 0), (0.21, 0.36), (0, 0.36)], (0, 0, 0), color, MAT_PLAIN),
        cyl(0.02, h * 0.5, (0, 0, 0.3), (96, 70, 40)),
    ]
    for i in range(5):  # foliage
        a = rng.uniform(0, 2 * np.pi)
        parts.append(
            blob(
                (0.18, 0.18, 0.22),
                (0.1 * np.cos(a), 0.1 * np.sin(a), h * (0.55 + 0.08 * i)),
                (48 + 10 * i, 120 + 8 * i, 50),
                MAT_FABRIC,
                1,
            )
        )
    return parts, []


FURNITURE_SHAPES: dict[str, FurnitureBuilder] = {
    "dining table": table,
    "coffee table": table,
    "console table": table,
    "desk": desk,
    "side table": side_table,
    "nightstand": nightstand,
    "dresser": dresser,
    "cabinet": cabinet,
    "wardrobe": wardrobe,
    "bookshelf": bookshelf,
    "shoe rack": shoe_rack,
    "tv stand": tv_stand,
    "tv": tv,
    "sofa": sofa,
    "armchair": sofa,
    "ottoman": ottoman,
    "bench": bench,
    "chair": chair,
    "office chair": office_chair,
    "bed": bed,
    "kitchen counter": kitchen_counter,
    "sink": sink,
    "stove": stove,
    "fridge": fridge,
    "toilet": toilet,
    "bathtub": bathtub,
    "washing machine": washing_machine,
    "rug": rug,
    "floor lamp": floor_lamp,
    "coat rack": coat_rack,
    "mirror": mirror,
    "potted plant": potted_plant,
}


def build_furniture(cat: str, w: float, d: float, h: float, color: RGB, mat: int, rng: np.random.Generator) -> Shape:
    """Parts and surfaces of one furniture piece of category ``cat`` (local frame)."""
    builder = FURNITURE_SHAPES.get(cat)
    if builder is None:
        raise KeyError(f"no shape for furniture category {cat!r}")
    return builder(w, d, h, color, mat, rng)
