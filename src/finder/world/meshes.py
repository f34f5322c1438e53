"""Mesh primitives and furniture shapes, each a list of coloured parts plus support surfaces.

Local frame of a piece: x across (width ``w``), y depth with the *front* facing +y, z up;
the origin is the centre of the footprint on the floor. Placement rotates by a multiple of
90 degrees and translates, so local axis-aligned surfaces stay axis-aligned in the world.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from finder.world.catalog import (MAT_FABRIC, MAT_METAL, MAT_PLAIN, MAT_RUG, MAT_SCREEN, MAT_WOOD)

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
def _table(w, d, h, c, m, tag, leg=0.05):
    t = 0.04
    parts = [slab(-w / 2, -d / 2, h - t, w / 2, d / 2, h, c, m)]
    for sx in (-1, 1):
        for sy in (-1, 1):
            x, y = sx * (w / 2 - leg / 2 - 0.03), sy * (d / 2 - leg / 2 - 0.03)
            parts.append(box((leg, leg, h - t), (x, y, (h - t) / 2), shade(c, 0.85), m))
    surfaces = [Surface(tag, "on", (-w / 2 + 0.03, -d / 2 + 0.03, w / 2 - 0.03, d / 2 - 0.03), h, 0.6),
                Surface("under", "under", (-w / 2 + leg + 0.06, -d / 2 + leg + 0.06, w / 2 - leg - 0.06,
                                           d / 2 - leg - 0.06), 0.0, h - t - 0.03)]
    return parts, surfaces


def _drawers(w, d, h, c, m, n, z0=0.06):
    """Front panels with small gaps and knobs: reads as a chest of drawers."""
    parts, step = [], (h - z0 - 0.03) / n
    for i in range(n):
        za = z0 + i * step + 0.01
        parts.append(slab(-w / 2 + 0.02, d / 2, za, w / 2 - 0.02, d / 2 + 0.012, za + step - 0.02, shade(c, 1.06), m))
        parts.append(box((0.08, 0.02, 0.02), (0, d / 2 + 0.02, za + step / 2), STEEL, MAT_METAL))
    return parts


def _body(w, d, h, c, m):
    return [slab(-w / 2, -d / 2, 0.0, w / 2, d / 2, h, c, m)]


def build_furniture(cat: str, w: float, d: float, h: float, c: RGB, m: int,
                    rng: np.random.Generator) -> tuple[list[Part], list[Surface]]:
    """Parts and surfaces of one furniture piece of category ``cat`` (local frame)."""
    P, S = [], []
    top = (-w / 2 + 0.02, -d / 2 + 0.02, w / 2 - 0.02, d / 2 - 0.02)
    if cat in ("dining table", "coffee table", "console table"):
        return _table(w, d, h, c, m, "table")
    if cat == "desk":
        P, S = _table(w, d, h, c, m, "desk")
        P += [slab(w / 2 - 0.42, -d / 2 + 0.02, 0, w / 2 - 0.04, d / 2 - 0.04, h - 0.04, shade(c, 0.95), m)]
        P += [box((0.1, 0.02, 0.02), (w / 2 - 0.23, d / 2 - 0.03, h * (k + 0.5) / 3), STEEL, MAT_METAL)
              for k in range(3)]
        S[1].rect = (-w / 2 + 0.12, -d / 2 + 0.1, w / 2 - 0.5, d / 2 - 0.1)
        return P, S
    if cat == "side table":
        P = [cyl(w / 2, 0.03, (0, 0, h - 0.03), c, m, 28), cyl(0.025, h - 0.03, (0, 0, 0), shade(c, 0.8), m),
             cyl(w * 0.32, 0.02, (0, 0, 0), shade(c, 0.8), m, 24)]
        r = w / 2 * 0.68
        return P, [Surface("table", "on", (-r, -r, r, r), h, 0.6)]
    if cat in ("nightstand", "dresser", "cabinet"):
        P = _body(w, d, h, c, m)
        if cat == "cabinet":
            P += [slab(-w / 2 + 0.02 + i * w / 2, d / 2, 0.05, -0.01 + i * w / 2, d / 2 + 0.012, h - 0.03,
                       shade(c, 1.06), m) for i in (0, 1)]
            P += [box((0.02, 0.02, 0.12), (x, d / 2 + 0.02, h * 0.6), STEEL, MAT_METAL) for x in (-0.04, 0.04)]
        else:
            P += _drawers(w, d, h, c, m, 2 if cat == "nightstand" else 3)
        tag = {"cabinet": "top"}.get(cat, cat)
        return P, [Surface(tag, "on", top, h, 0.6)]
    if cat == "wardrobe":
        P = _body(w, d, h, c, m) + [slab(-w / 2 + 0.02 + i * w / 2, d / 2, 0.05, -0.01 + i * w / 2, d / 2 + 0.012,
                                         h - 0.04, shade(c, 1.05), m) for i in (0, 1)]
        P += [box((0.02, 0.025, 0.3), (x, d / 2 + 0.025, h * 0.52), STEEL, MAT_METAL) for x in (-0.05, 0.05)]
        return P, S
    if cat in ("bookshelf", "shoe rack"):
        n = int(rng.integers(4, 6)) if cat == "bookshelf" else 3
        t, back = 0.025, shade(c, 0.8)
        P = [slab(-w / 2, -d / 2, 0, -w / 2 + t, d / 2, h, c, m), slab(w / 2 - t, -d / 2, 0, w / 2, d / 2, h, c, m),
             slab(-w / 2, -d / 2, 0, w / 2, -d / 2 + 0.015, h, back, m)]
        step = (h - t) / (n - 1) if cat == "shoe rack" else (h - 0.05) / n
        for i in range(n + (cat == "bookshelf")):
            z = 0.05 + i * step if cat == "bookshelf" else i * step
            P.append(slab(-w / 2 + t, -d / 2 + 0.015, z, w / 2 - t, d / 2, z + t, c, m))
            if (cat == "bookshelf" and i < n) or (cat == "shoe rack" and i < n - 1):
                S.append(Surface("shelf" if cat == "bookshelf" else "shoe rack", "on",
                                 (-w / 2 + t + 0.01, -d / 2 + 0.03, w / 2 - t - 0.01, d / 2 - 0.01), z + t,
                                 step - t - 0.02))
        if cat == "shoe rack":
            S.append(Surface("shoe rack", "on", top, h, 0.4))
        return P, S
    if cat == "tv stand":
        t = 0.03
        P = [slab(-w / 2, -d / 2, h - t, w / 2, d / 2, h, c, m),
             slab(-w / 2, -d / 2, 0.04, w / 2, d / 2, 0.04 + t, c, m),
             slab(-w / 2, -d / 2, 0, -w / 2 + t, d / 2, h, c, m), slab(w / 2 - t, -d / 2, 0, w / 2, d / 2, h, c, m),
             slab(-w / 2, -d / 2, 0, w / 2, -d / 2 + 0.015, h, shade(c, 0.7), m),
             slab(-t / 2, -d / 2, 0, t / 2, d / 2, h, c, m)]
        S = [Surface("tv stand", "on", top, h, 0.6),
             Surface("compartment", "inside", (-w / 2 + t + 0.02, -d / 2 + 0.03, -t, d / 2 - 0.02), 0.04 + t,
                     h - 0.1 - t), Surface("compartment", "inside", (t, -d / 2 + 0.03, w / 2 - t - 0.02, d / 2 - 0.02),
                                           0.04 + t, h - 0.1 - t)]
        return P, S
    if cat == "tv":
        P = [slab(-w / 2, -0.02, 0.06, w / 2, 0.02, h, c, m), slab(-0.15, -0.08, 0, 0.15, 0.08, 0.015, c, m),
             slab(-0.03, -0.015, 0.0, 0.03, 0.015, 0.08, c, m),
             slab(-w / 2 + 0.02, 0.02, 0.08, w / 2 - 0.02, 0.024, h - 0.02, (28, 36, 58), MAT_SCREEN)]
        return P, S
    if cat in ("sofa", "armchair"):
        arm, seat = 0.16, 0.42
        P = [slab(-w / 2, -d / 2, 0.06, w / 2, d / 2, seat - 0.12, shade(c, 0.9), m),
             slab(-w / 2, -d / 2, 0, w / 2, -d / 2 + 0.2, h, c, m),
             slab(-w / 2, -d / 2, 0, -w / 2 + arm, d / 2, 0.62, c, m),
             slab(w / 2 - arm, -d / 2, 0, w / 2, d / 2, 0.62, c, m)]
        P += [box((0.04, 0.04, 0.06), (sx * (w / 2 - 0.05), sy * (d / 2 - 0.05), 0.03), DARK)
              for sx in (-1, 1) for sy in (-1, 1)]
        n = max(1, int(round((w - 2 * arm) / 0.7)))
        cw = (w - 2 * arm) / n
        for i in range(n):  # separate seat cushions with small gaps
            x0 = -w / 2 + arm + i * cw
            P.append(slab(x0 + 0.01, -d / 2 + 0.2, seat - 0.12, x0 + cw - 0.01, d / 2 - 0.01, seat, c, m))
        return P, [Surface("seat", "on", (-w / 2 + arm + 0.02, -d / 2 + 0.22, w / 2 - arm - 0.02, d / 2 - 0.05),
                           seat, 0.5)]
    if cat in ("ottoman", "bench"):
        if cat == "ottoman":
            P = [slab(-w / 2, -d / 2, 0.03, w / 2, d / 2, h - 0.06, shade(c, 0.9), m),
                 slab(-w / 2 + 0.01, -d / 2 + 0.01, h - 0.06, w / 2 - 0.01, d / 2 - 0.01, h, c, m)]
        else:
            P = [slab(-w / 2, -d / 2, h - 0.04, w / 2, d / 2, h, c, m),
                 slab(-w / 2 + 0.04, -d / 2 + 0.02, 0, -w / 2 + 0.08, d / 2 - 0.02, h - 0.04, shade(c, 0.85), m),
                 slab(w / 2 - 0.08, -d / 2 + 0.02, 0, w / 2 - 0.04, d / 2 - 0.02, h - 0.04, shade(c, 0.85), m)]
        return P, [Surface("seat", "on", top, h, 0.5)]
    if cat == "chair":
        s = 0.46
        P = [slab(-w / 2, -d / 2, s - 0.04, w / 2, d / 2, s, c, m),
             slab(-w / 2, -d / 2, s, w / 2, -d / 2 + 0.035, h, c, m)]
        P += [box((0.035, 0.035, s - 0.04), (sx * (w / 2 - 0.02), sy * (d / 2 - 0.02), (s - 0.04) / 2),
                  shade(c, 0.85), m)
              for sx in (-1, 1) for sy in (-1, 1)]
        return P, S
    if cat == "office chair":
        s = 0.48
        P = [box((w, 0.05, 0.03), (0, 0, 0.05), DARK), box((0.05, d, 0.03), (0, 0, 0.05), DARK),
             cyl(0.025, s - 0.1, (0, 0, 0.06), STEEL, MAT_METAL),
             slab(-w / 2 + 0.03, -d / 2 + 0.05, s - 0.08, w / 2 - 0.03, d / 2 - 0.03, s, c, m),
             slab(-w / 2 + 0.05, -d / 2 + 0.02, s + 0.05, w / 2 - 0.05, -d / 2 + 0.08, h, c, m),
             slab(-0.03, -d / 2 + 0.04, s - 0.05, 0.03, -d / 2 + 0.07, s + 0.08, DARK)]
        return P, S
    if cat == "bed":
        duvet = c
        P = [slab(-w / 2, -d / 2, 0.08, w / 2, d / 2, 0.3, (120, 84, 52), MAT_WOOD),
             slab(-w / 2 + 0.02, -d / 2 + 0.06, 0.3, w / 2 - 0.02, d / 2 - 0.02, h - 0.03, MATTRESS, MAT_FABRIC),
             slab(-w / 2 + 0.01, -d / 2 + 0.7, h - 0.04, w / 2 - 0.01, d / 2, h, duvet, MAT_FABRIC),
             slab(-w / 2 - 0.02, -d / 2, 0, w / 2 + 0.02, -d / 2 + 0.06, 1.05, (112, 78, 48), MAT_WOOD)]
        P += [box((0.06, 0.06, 0.08), (sx * (w / 2 - 0.05), sy * (d / 2 - 0.05), 0.04), (90, 62, 40), MAT_WOOD)
              for sx in (-1, 1) for sy in (-1, 1)]
        return P, [Surface("bed", "on", (-w / 2 + 0.08, -d / 2 + 0.12, w / 2 - 0.08, d / 2 - 0.1), h, 0.6)]
    if cat in ("kitchen counter", "sink", "stove"):
        body = c if cat != "stove" else c
        P = [slab(-w / 2 + 0.02, -d / 2, 0, w / 2 - 0.02, d / 2 - 0.06, 0.1, DARK),
             slab(-w / 2, -d / 2, 0.1, w / 2, d / 2 - 0.03, h - 0.04, body, m)]
        if cat != "stove":
            P += [slab(-w / 2 + 0.01 + i * w / 2, d / 2 - 0.03, 0.12, -0.01 + i * w / 2, d / 2 - 0.018, h - 0.07,
                       shade(body, 1.06), m) for i in (0, 1)]
            P += [box((0.12, 0.02, 0.02), (x, d / 2 - 0.01, h - 0.14), STEEL, MAT_METAL) for x in (-w / 4, w / 4)]
        if cat == "kitchen counter":
            P.append(slab(-w / 2, -d / 2, h - 0.04, w / 2, d / 2, h, STONE))
            return P, [Surface("counter", "on", top, h, 0.55)]
        if cat == "stove":
            P += [slab(-w / 2, -d / 2, h - 0.04, w / 2, d / 2, h, DARK),
                  slab(-w / 2 + 0.05, d / 2 - 0.03, 0.2, w / 2 - 0.05, d / 2 - 0.015, h - 0.15, DARK, MAT_SCREEN)]
            P += [cyl(0.085, 0.012, (sx * w / 4, sy * d / 4, h), (70, 70, 72), MAT_METAL)
                  for sx in (-1, 1) for sy in (-1, 1)]
            P += [cyl(0.018, 0.02, (-w / 2 + 0.1 + i * (w - 0.2) / 3, d / 2 - 0.005, h - 0.08), STEEL, MAT_METAL,
                      12, "y") for i in range(4)]
            return P, [Surface("stove", "on", top, h + 0.012, 0.5)]
        # sink: countertop with a basin opening, a steel basin and a tap
        bw, bd, depth = min(0.5, w - 0.3), min(0.38, d - 0.2), 0.18
        yb0, yb1 = -d / 2 + 0.14, -d / 2 + 0.14 + bd
        P += [slab(-w / 2, -d / 2, h - 0.04, w / 2, yb0, h, STONE), slab(-w / 2, yb1, h - 0.04, w / 2, d / 2, h, STONE),
              slab(-w / 2, yb0, h - 0.04, -bw / 2, yb1, h, STONE), slab(bw / 2, yb0, h - 0.04, w / 2, yb1, h, STONE),
              slab(-bw / 2, yb0, h - 0.04 - depth, bw / 2, yb1, h - 0.04 - depth + 0.01, STEEL, MAT_METAL),
              slab(-bw / 2, yb0, h - 0.04 - depth, -bw / 2 + 0.01, yb1, h - 0.04, STEEL, MAT_METAL),
              slab(bw / 2 - 0.01, yb0, h - 0.04 - depth, bw / 2, yb1, h - 0.04, STEEL, MAT_METAL),
              slab(-bw / 2, yb0, h - 0.04 - depth, bw / 2, yb0 + 0.01, h - 0.04, STEEL, MAT_METAL),
              slab(-bw / 2, yb1 - 0.01, h - 0.04 - depth, bw / 2, yb1, h - 0.04, STEEL, MAT_METAL),
              cyl(0.015, 0.25, (0, -d / 2 + 0.07, h), STEEL, MAT_METAL, 12),
              box((0.03, 0.16, 0.025), (0, -d / 2 + 0.13, h + 0.24), STEEL, MAT_METAL)]
        S = [Surface("basin", "inside", (-bw / 2 + 0.02, yb0 + 0.02, bw / 2 - 0.02, yb1 - 0.02),
                     h - 0.03 - depth, 0.45),
             Surface("ledge", "on", (0.05, -d / 2 + 0.01, w / 2 - 0.02, yb0 - 0.01), h, 0.4)]
        if (w - bw) / 2 > 0.2:
            S += [Surface("counter", "on", (bw / 2 + 0.02, yb0, w / 2 - 0.02, d / 2 - 0.02), h, 0.5)]
        return P, S
    if cat == "fridge":
        P = _body(w, d - 0.02, h, c, m) + [
            slab(-w / 2 + 0.01, d / 2 - 0.02, 0.02, w / 2 - 0.01, d / 2, h * 0.62, shade(c, 1.04), m),
            slab(-w / 2 + 0.01, d / 2 - 0.02, h * 0.62 + 0.012, w / 2 - 0.01, d / 2, h - 0.01, shade(c, 1.04), m),
            box((0.025, 0.03, 0.35), (w / 2 - 0.07, d / 2 + 0.015, h * 0.45), STEEL, MAT_METAL),
            box((0.025, 0.03, 0.2), (w / 2 - 0.07, d / 2 + 0.015, h * 0.75), STEEL, MAT_METAL)]
        return P, S
    if cat == "toilet":
        P = [lathe([(0, 0), (0.13, 0), (0.12, 0.22), (0.2, 0.36), (0.2, 0.41), (0, 0.41)], (0, 0.06, 0), c, m,
                   scale=(0.95, 1.25)),
             lathe([(0, 0), (0.21, 0), (0.21, 0.025), (0, 0.025)], (0, 0.07, 0.41), shade(c, 0.97), m,
                   scale=(0.95, 1.25)),
             slab(-w / 2, -d / 2, 0.38, w / 2, -d / 2 + 0.19, h, c, m),
             box((0.06, 0.02, 0.02), (w / 2 - 0.08, -d / 2 + 0.2, h - 0.06), STEEL, MAT_METAL)]
        return P, [Surface("ledge", "on", (-w / 2 + 0.03, -d / 2 + 0.02, w / 2 - 0.03, -d / 2 + 0.17), h, 0.4)]
    if cat == "bathtub":
        t = 0.07
        P = [slab(-w / 2, -d / 2, 0, w / 2, d / 2, 0.08, c, m), slab(-w / 2, -d / 2, 0, -w / 2 + t, d / 2, h, c, m),
             slab(w / 2 - t, -d / 2, 0, w / 2, d / 2, h, c, m), slab(-w / 2, -d / 2, 0, w / 2, -d / 2 + t, h, c, m),
             slab(-w / 2, d / 2 - t, 0, w / 2, d / 2, h, c, m), cyl(0.02, 0.15, (-w / 2 + 0.2, -d / 2 + 0.04, h), STEEL,
                                                                 MAT_METAL, 12)]
        return P, [Surface("tub", "inside", (-w / 2 + t + 0.03, -d / 2 + t + 0.03, w / 2 - t - 0.03, d / 2 - t - 0.03),
                           0.08, 0.45)]
    if cat == "washing machine":
        P = _body(w, d, h, c, m) + [cyl(0.2, 0.02, (0, d / 2 + 0.01, h * 0.45), STEEL, MAT_METAL, 28, "y"),
                                    cyl(0.15, 0.03, (0, d / 2 + 0.02, h * 0.45), (60, 70, 84), MAT_SCREEN, 28, "y"),
                                    slab(-w / 2 + 0.03, d / 2, h - 0.12, w / 2 - 0.03, d / 2 + 0.01, h - 0.03,
                                         shade(c, 0.9))]
        return P, [Surface("top", "on", top, h, 0.5)]
    if cat == "rug":
        return [slab(-w / 2, -d / 2, 0, w / 2, d / 2, h, c, MAT_RUG)], [Surface("rug", "on", top, h, 1.5)]
    if cat == "floor lamp":
        P = [cyl(0.16, 0.03, (0, 0, 0), DARK), cyl(0.015, h - 0.3, (0, 0, 0.03), STEEL, MAT_METAL, 12),
             lathe([(0, 0), (0.19, 0), (0.13, 0.32), (0, 0.32)], (0, 0, h - 0.32), c, MAT_FABRIC)]
        return P, S
    if cat == "coat rack":
        P = [cyl(0.2, 0.03, (0, 0, 0), c, m), cyl(0.02, h, (0, 0, 0), c, m, 12)]
        P += [box((0.16, 0.02, 0.02), (0.08 * np.cos(a), 0.08 * np.sin(a), h - 0.12), c, m) for a in (0, 1.6, 3.1, 4.7)]
        P.append(slab(-0.18, -0.06, h - 0.85, 0.0, 0.06, h - 0.15, (60, 70, 110), MAT_FABRIC))  # a hung coat
        return P, S
    if cat == "mirror":
        return [slab(-w / 2, -0.015, 0, w / 2, 0.015, h, c, m),
                slab(-w / 2 + 0.03, 0.015, 0.03, w / 2 - 0.03, 0.02, h - 0.03, (196, 208, 218), MAT_SCREEN)], S
    if cat == "potted plant":
        P = [lathe([(0, 0), (0.16, 0), (0.21, 0.36), (0, 0.36)], (0, 0, 0), c, MAT_PLAIN),
             cyl(0.02, h * 0.5, (0, 0, 0.3), (96, 70, 40))]
        for i in range(5):
            a = rng.uniform(0, 2 * np.pi)
            P.append(blob((0.18, 0.18, 0.22), (0.1 * np.cos(a), 0.1 * np.sin(a), h * (0.55 + 0.08 * i)),
                          (48 + 10 * i, 120 + 8 * i, 50), MAT_FABRIC, 1))
        return P, S
    raise KeyError(f"no shape for furniture category {cat!r}")
