"""Small-object shapes (mug, book, laptop, ...), built from primitives in ``finder.world.meshes``.

Each builder gets the instance's dimensions (w across, d deep, h tall; metres), its colour
and an RNG, and returns parts in the local frame (bottom centre at the origin, front +y).
A few objects offer surfaces themselves (a bowl holds apples, a basket holds a towel).
"""

from __future__ import annotations

import numpy as np

from finder.world.catalog import MAT_FABRIC, MAT_METAL, MAT_PLAIN, MAT_SCREEN, MAT_WOOD
from finder.world.meshes import DARK, RGB, STEEL, Part, Surface, blob, box, cyl, lathe, shade, slab

PAGES: RGB = (236, 230, 212)
SCREEN: RGB = (40, 58, 92)
LEAF: RGB = (52, 132, 58)


def _hollow(r0, r1, h, t=0.006, foot=0.0):
    """Profile of an open vessel: outer wall from radius r0 (bottom) to r1 (rim), then inner wall."""
    return [(0, 0), (r0, 0), (r1, h), (r1 - t, h), (r0 - t, max(t, foot)), (0, max(t, foot))]


def build_object(cat: str, w: float, d: float, h: float, c: RGB,
                 rng: np.random.Generator) -> tuple[list[Part], list[Surface]]:
    """Parts and surfaces of one small object of category ``cat`` (local frame)."""
    r = min(w, d) / 2
    S: list[Surface] = []
    if cat in ("mug", "cup"):
        P = [lathe(_hollow(r * 0.92, r, h, 0.006), (0, 0, 0), c)]
        if cat == "mug":
            P.append(slab(r - 0.004, -0.008, h * 0.25, r + 0.03, 0.008, h * 0.8, c))
        return P, S
    if cat == "bottle":
        return [cyl(r, h * 0.65, (0, 0, 0), c, sections=16),
                lathe([(0, 0), (r, 0), (r * 0.35, h * 0.25), (0, h * 0.25)], (0, 0, h * 0.65), c, sections=16),
                cyl(r * 0.38, h * 0.1, (0, 0, h * 0.9), shade(c, 0.6), sections=12)], S
    if cat == "vase":
        return [lathe([(0, 0), (r * 0.6, 0), (r, h * 0.35), (r * 0.45, h * 0.8), (r * 0.6, h), (r * 0.5, h),
                       (r * 0.35, h * 0.8), (0, h * 0.8)], (0, 0, 0), c)], S
    if cat == "book":
        return [slab(-w / 2, -d / 2, 0, w / 2, d / 2, h, c), slab(-w / 2 + 0.01, -d / 2 + 0.004, 0.004, w / 2 + 0.001,
                                                                    d / 2 - 0.004, h - 0.004, PAGES)], S
    if cat == "bowl":
        P = [lathe(_hollow(r * 0.45, r, h, 0.006, 0.01), (0, 0, 0), c)]
        return P, [Surface("bowl", "inside", (-r * 0.4, -r * 0.4, r * 0.4, r * 0.4), 0.012, 0.12)]
    if cat == "plate":
        rim = [(0, 0), (r * 0.6, 0), (r, h), (r * 0.9, h), (r * 0.6, h * 0.4), (0, h * 0.4)]
        return [lathe(rim, (0, 0, 0), c, sections=28)], S
    if cat == "laptop":
        base = slab(-w / 2, -d / 2, 0, w / 2, d / 2, 0.018, c, MAT_METAL)
        lid = slab(-w / 2, -0.006, 0, w / 2, 0.006, d, c, MAT_METAL)
        screen = slab(-w / 2 + 0.015, 0.006, 0.015, w / 2 - 0.015, 0.008, d - 0.015, SCREEN, MAT_SCREEN)
        rot = np.eye(4)
        a = np.radians(15.0)  # lid open ~105 degrees: upright, leaning back 15, hinged at the back edge
        rot[:3, :3] = [[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]]
        rot[:3, 3] = (0, -d / 2, 0.018)
        for p in (lid, screen):
            p.mesh.apply_transform(rot)
        keys = slab(-w / 2 + 0.02, -d / 2 + 0.03, 0.018, w / 2 - 0.02, 0.02, 0.02, shade(c, 0.6))
        return [base, lid, screen, keys], S
    if cat == "remote":
        return [slab(-w / 2, -d / 2, 0, w / 2, d / 2, h, c), cyl(0.007, 0.004, (0, d / 2 - 0.03, h), (190, 40, 40))], S
    if cat == "pillow":
        return [blob((w / 2, d / 2, h / 2), (0, 0, h / 2), c, MAT_FABRIC)], S
    if cat == "towel":
        return [slab(-w / 2, -d / 2, 0, w / 2, d / 2, h, c, MAT_FABRIC),
                slab(-w / 2, d / 2 - 0.03, 0.002, w / 2, d / 2 + 0.002, h - 0.002, shade(c, 0.85), MAT_FABRIC)], S
    if cat == "plant":
        P = [lathe([(0, 0), (r * 0.7, 0), (r, h * 0.4), (0, h * 0.4)], (0, 0, 0), c)]
        for i in range(3):
            a = rng.uniform(0, 2 * np.pi)
            centre = (r * 0.3 * np.cos(a), r * 0.3 * np.sin(a), h * (0.55 + 0.08 * i))
            P.append(blob((r * 0.8, r * 0.8, h * 0.3), centre, shade(LEAF, 0.9 + 0.1 * i), MAT_FABRIC, 1))
        return P, S
    if cat == "toy":  # a teddy bear: body, head, ears, arms
        b = w / 2
        return [blob((b * 0.8, d * 0.42, h * 0.3), (0, 0, h * 0.3), c, MAT_FABRIC),
                blob((b * 0.6, b * 0.6, b * 0.6), (0, 0.005, h * 0.72), c, MAT_FABRIC),
                blob((b * 0.22,) * 3, (-b * 0.45, 0, h * 0.92), shade(c, 0.85), MAT_FABRIC, 1),
                blob((b * 0.22,) * 3, (b * 0.45, 0, h * 0.92), shade(c, 0.85), MAT_FABRIC, 1),
                blob((b * 0.12,) * 3, (0, b * 0.55, h * 0.7), DARK, MAT_PLAIN, 1)], S
    if cat in ("box", "tissue box"):
        P = [slab(-w / 2, -d / 2, 0, w / 2, d / 2, h, c),
             slab(-w / 2, -0.015, h, w / 2, 0.015, h + 0.002, shade(c, 0.75))]
        if cat == "tissue box":
            P.append(blob((0.03, 0.02, 0.03), (0, 0, h), (250, 250, 250), MAT_FABRIC, 1))
        return P, S
    if cat == "lamp":
        return [cyl(r * 0.5, 0.02, (0, 0, 0), c), cyl(0.01, h * 0.6, (0, 0, 0.02), STEEL, MAT_METAL, 10),
                lathe([(0, 0), (r, 0), (r * 0.7, h * 0.4), (0, h * 0.4)], (0, 0, h * 0.6), c, MAT_FABRIC)], S
    if cat == "clock":
        return [cyl(w / 2, d * 0.6, (0, d * 0.3, h / 2), c, sections=28, axis="y"),
                cyl(w / 2 * 0.85, 0.004, (0, d * 0.62, h / 2), (244, 244, 238), sections=28, axis="y"),
                box((0.006, 0.004, w * 0.35), (0, d * 0.65, h / 2 + w * 0.15), DARK),
                box((w * 0.3, 0.004, 0.006), (w * 0.14, d * 0.65, h / 2), DARK),
                box((w * 0.3, d * 0.3, 0.02), (0, 0, 0.01), shade(c, 0.8))], S
    if cat == "picture frame":
        r_, g_, b_ = (int(v) for v in rng.integers(60, 220, 3))  # the photo
        return [slab(-w / 2, -d / 2, 0, w / 2, d / 2 - 0.02, h, c, MAT_WOOD if c[0] > c[2] + 40 else MAT_PLAIN),
                slab(-w / 2 + 0.025, d / 2 - 0.02, 0.025, w / 2 - 0.025, d / 2 - 0.017, h - 0.025, (r_, g_, b_))], S
    if cat == "shoe":
        return [slab(-w / 2, -d / 2, 0, w / 2, d / 2, 0.025, shade(c, 0.5) if c[0] > 200 else (230, 230, 226)),
                slab(-w / 2 + 0.005, -d / 2, 0.025, w / 2 - 0.005, -d / 2 + d * 0.45, h, c),
                slab(-w / 2 + 0.01, -d / 2 + d * 0.45, 0.025, w / 2 - 0.01, d / 2 - 0.01, h * 0.5, c)], S
    if cat in ("bag", "backpack"):
        P = [slab(-w / 2, -d / 2, 0, w / 2, d / 2, h * 0.85, c, MAT_FABRIC)]
        if cat == "bag":
            P += [slab(-w * 0.3, -0.008, h * 0.85, -w * 0.25, 0.008, h, shade(c, 0.8)),
                  slab(w * 0.25, -0.008, h * 0.85, w * 0.3, 0.008, h, shade(c, 0.8)),
                  slab(-w * 0.3, -0.008, h - 0.015, w * 0.3, 0.008, h, shade(c, 0.8))]
        else:
            P += [blob((w / 2, d / 2, h * 0.12), (0, 0, h * 0.85), c, MAT_FABRIC, 1),
                  slab(-w * 0.35, d / 2, h * 0.1, w * 0.35, d / 2 + 0.04, h * 0.45, shade(c, 0.8), MAT_FABRIC)]
        return P, S
    if cat == "basket":
        t = 0.012
        P = [slab(-w / 2, -d / 2, 0, w / 2, d / 2, t, c, MAT_FABRIC)]
        P += [slab(-w / 2, -d / 2, 0, -w / 2 + t, d / 2, h, c, MAT_FABRIC),
              slab(w / 2 - t, -d / 2, 0, w / 2, d / 2, h, c, MAT_FABRIC),
              slab(-w / 2, -d / 2, 0, w / 2, -d / 2 + t, h, c, MAT_FABRIC),
              slab(-w / 2, d / 2 - t, 0, w / 2, d / 2, h, c, MAT_FABRIC)]
        return P, [Surface("basket", "inside", (-w / 2 + 0.03, -d / 2 + 0.03, w / 2 - 0.03, d / 2 - 0.03), t, 0.3)]
    if cat == "candle":
        return [cyl(r, h * 0.85, (0, 0, 0), c, sections=16), cyl(0.003, h * 0.06, (0, 0, h * 0.85), DARK, sections=6),
                blob((0.006, 0.006, 0.012), (0, 0, h * 0.95), (255, 200, 60), MAT_PLAIN, 1)], S
    if cat == "keyboard":
        return [slab(-w / 2, -d / 2, 0, w / 2, d / 2, h * 0.6, c),
                slab(-w / 2 + 0.01, -d / 2 + 0.01, h * 0.6, w / 2 - 0.01, d / 2 - 0.01, h, shade(c, 0.75))], S
    if cat == "monitor":
        return [slab(-0.1, -d / 2, 0, 0.1, d / 2, 0.015, c), slab(-0.02, -0.04, 0.015, 0.02, -0.01, h * 0.35, c),
                slab(-w / 2, -0.035, h * 0.25, w / 2, 0.0, h, c),
                slab(-w / 2 + 0.012, 0.0, h * 0.25 + 0.012, w / 2 - 0.012, 0.003, h - 0.012, SCREEN, MAT_SCREEN)], S
    if cat == "phone":
        return [slab(-w / 2, -d / 2, 0, w / 2, d / 2, h, c),
                slab(-w / 2 + 0.004, -d / 2 + 0.006, h, w / 2 - 0.004, d / 2 - 0.006, h + 0.001, (20, 24, 32),
                     MAT_SCREEN)], S
    if cat == "toothbrush":
        return [cyl(0.007, d, (0, 0, 0.008), c, sections=8, axis="y"),
                slab(-0.006, d / 2 - 0.03, 0.012, 0.006, d / 2 - 0.005, h, (240, 240, 240))], S
    if cat == "soap":
        return [blob((w / 2, d / 2, h / 2), (0, 0, h / 2), c, MAT_PLAIN, 2)], S
    if cat == "pan":
        return [lathe(_hollow(r * 0.85, r, h, 0.005), (0, d / 2 - r, 0), c, MAT_METAL, 28),
                slab(-0.014, d / 2 - 2 * r - 0.17, h * 0.6, 0.014, d / 2 - 2 * r + 0.005, h * 0.9, DARK)], S
    if cat in ("kettle", "teapot"):
        body = [(0, 0), (r * 0.9, 0), (r, h * 0.35), (r * 0.7, h * 0.8), (r * 0.3, h * 0.85), (0, h * 0.85)]
        return [lathe(body, (0, 0, 0), c, MAT_METAL if cat == "kettle" else MAT_PLAIN),
                cyl(0.02, h * 0.12, (0, 0, h * 0.85), shade(c, 0.7), sections=10),
                slab(-0.012, -r - 0.04, h * 0.3, 0.012, -r + 0.01, h * 0.75, shade(c, 0.8)),
                box((0.025, 0.08, 0.025), (0, r + 0.03, h * 0.5), c)], S
    if cat == "toaster":
        return [slab(-w / 2, -d / 2, 0, w / 2, d / 2, h, c, MAT_METAL),
                slab(-w * 0.35, -d * 0.3, h, w * 0.35, -d * 0.15, h + 0.002, DARK),
                slab(-w * 0.35, d * 0.15, h, w * 0.35, d * 0.3, h + 0.002, DARK),
                box((0.02, 0.03, 0.02), (w / 2 + 0.01, 0, h * 0.6), DARK)], S
    if cat == "microwave":
        return [slab(-w / 2, -d / 2, 0, w / 2, d / 2, h, c, MAT_METAL),
                slab(-w / 2 + 0.03, d / 2, 0.04, w * 0.2, d / 2 + 0.005, h - 0.04, (30, 34, 40), MAT_SCREEN),
                slab(w * 0.25, d / 2, 0.04, w / 2 - 0.03, d / 2 + 0.005, h - 0.04, shade(c, 0.8))], S
    if cat == "cutting board":
        return [slab(-w / 2, -d / 2, 0, w / 2, d / 2, h, c, MAT_WOOD if c[0] > c[2] + 40 else MAT_PLAIN)], S
    if cat == "jar":
        return [cyl(r, h * 0.85, (0, 0, 0), c, sections=18),
                cyl(r * 0.9, h * 0.15, (0, 0, h * 0.85), DARK, MAT_METAL, 18)], S
    if cat == "trash can":
        return [lathe(_hollow(r * 0.85, r, h, 0.01), (0, 0, 0), c)], S
    if cat == "ball":
        return [blob((r, r, r), (0, 0, r), c, MAT_PLAIN, 2)], S
    if cat == "mouse":
        return [blob((w / 2, d / 2, h * 0.5), (0, 0, h * 0.5), c, MAT_PLAIN, 2),
                slab(-w / 2, -d / 2, 0, w / 2, d / 2, 0.004, DARK)], S
    if cat == "apple":
        return [blob((r, r, h * 0.48), (0, 0, h * 0.48), c, MAT_PLAIN, 2),
                cyl(0.004, 0.015, (0, 0, h * 0.9), (90, 60, 30), sections=6)], S
    if cat == "speaker":
        return [slab(-w / 2, -d / 2, 0, w / 2, d / 2, h, c),
                cyl(w * 0.3, 0.01, (0, d / 2, h * 0.35), DARK, sections=20, axis="y"),
                cyl(w * 0.15, 0.01, (0, d / 2, h * 0.75), DARK, sections=16, axis="y")], S
    raise KeyError(f"no shape for object category {cat!r}")
