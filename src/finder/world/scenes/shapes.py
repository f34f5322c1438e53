"""Small-object shapes (mug, book, laptop, ...), built from primitives in ``finder.world.scenes.meshes``.

Each builder gets the instance's dimensions (w across, d deep, h tall; metres), its colour
and an RNG, and returns parts in the local frame (bottom centre at the origin, front +y).
A few objects offer surfaces themselves (a bowl holds apples, a basket holds a towel).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from finder.world.scenes.catalog import MAT_FABRIC, MAT_METAL, MAT_PLAIN, MAT_SCREEN, MAT_WOOD
from finder.world.scenes.meshes import DARK, RGB, STEEL, Part, Surface, blob, box, cyl, lathe, shade, slab

PAGES: RGB = (236, 230, 212)
SCREEN: RGB = (40, 58, 92)
LEAF: RGB = (52, 132, 58)


# Every builder takes the object's size (w across, d deep, h tall; metres), its colour and
# an RNG, and returns (parts, surfaces) in the local frame.
Shape = tuple[list[Part], list[Surface]]
ObjectBuilder = Callable[[float, float, float, RGB, np.random.Generator], Shape]


def _hollow(r0, r1, h, t=0.006, foot=0.0):
    """Profile of an open vessel: outer wall from radius r0 (bottom) to r1 (rim), then inner wall."""
    return [(0, 0), (r0, 0), (r1, h), (r1 - t, h), (r0 - t, max(t, foot)), (0, max(t, foot))]


def _radius(w: float, d: float) -> float:
    """Radius of a round object that fits its footprint."""
    return min(w, d) / 2


def _wood_or_plain(color: RGB) -> int:
    """Wood grain for brownish colours (red well above blue), else a plain surface."""
    return MAT_WOOD if color[0] > color[2] + 40 else MAT_PLAIN


def cup(w, d, h, color, rng) -> Shape:
    r = _radius(w, d)
    return [lathe(_hollow(r * 0.92, r, h, 0.006), (0, 0, 0), color)], []


def mug(w, d, h, color, rng) -> Shape:
    """A cup with a handle."""
    r = _radius(w, d)
    parts, surfaces = cup(w, d, h, color, rng)
    parts.append(slab(r - 0.004, -0.008, h * 0.25, r + 0.03, 0.008, h * 0.8, color))
    return parts, surfaces


def bottle(w, d, h, color, rng) -> Shape:
    r = _radius(w, d)
    return [
        cyl(r, h * 0.65, (0, 0, 0), color, sections=16),
        lathe([(0, 0), (r, 0), (r * 0.35, h * 0.25), (0, h * 0.25)], (0, 0, h * 0.65), color, sections=16),
        cyl(r * 0.38, h * 0.1, (0, 0, h * 0.9), shade(color, 0.6), sections=12),
    ], []


def vase(w, d, h, color, rng) -> Shape:
    r = _radius(w, d)
    return [
        lathe(
            [
                (0, 0),
                (r * 0.6, 0),
                (r, h * 0.35),
                (r * 0.45, h * 0.8),
                (r * 0.6, h),
                (r * 0.5, h),
                (r * 0.35, h * 0.8),
                (0, h * 0.8),
            ],
            (0, 0, 0),
            color,
        )
    ], []


def book(w, d, h, color, rng) -> Shape:
    return [
        slab(-w / 2, -d / 2, 0, w / 2, d / 2, h, color),
        slab(-w / 2 + 0.01, -d / 2 + 0.004, 0.004, w / 2 + 0.001, d / 2 - 0.004, h - 0.004, PAGES),
    ], []


def bowl(w, d, h, color, rng) -> Shape:
    r = _radius(w, d)
    parts = [lathe(_hollow(r * 0.45, r, h, 0.006, 0.01), (0, 0, 0), color)]
    return parts, [Surface("bowl", "inside", (-r * 0.4, -r * 0.4, r * 0.4, r * 0.4), 0.012, 0.12)]


def plate(w, d, h, color, rng) -> Shape:
    r = _radius(w, d)
    rim = [(0, 0), (r * 0.6, 0), (r, h), (r * 0.9, h), (r * 0.6, h * 0.4), (0, h * 0.4)]
    return [lathe(rim, (0, 0, 0), color, sections=28)], []


def laptop(w, d, h, color, rng) -> Shape:
    base = slab(-w / 2, -d / 2, 0, w / 2, d / 2, 0.018, color, MAT_METAL)
    lid = slab(-w / 2, -0.006, 0, w / 2, 0.006, d, color, MAT_METAL)
    screen = slab(-w / 2 + 0.015, 0.006, 0.015, w / 2 - 0.015, 0.008, d - 0.015, SCREEN, MAT_SCREEN)
    rot = np.eye(4)
    a = np.radians(15.0)  # lid open ~105 degrees: upright, leaning back 15, hinged at the back edge
    rot[:3, :3] = [[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]]
    rot[:3, 3] = (0, -d / 2, 0.018)
    for p in (lid, screen):
        p.mesh.apply_transform(rot)
    keys = slab(-w / 2 + 0.02, -d / 2 + 0.03, 0.018, w / 2 - 0.02, 0.02, 0.02, shade(color, 0.6))
    return [base, lid, screen, keys], []


def remote(w, d, h, color, rng) -> Shape:
    return [slab(-w / 2, -d / 2, 0, w / 2, d / 2, h, color), cyl(0.007, 0.004, (0, d / 2 - 0.03, h), (190, 40, 40))], []


def pillow(w, d, h, color, rng) -> Shape:
    return [blob((w / 2, d / 2, h / 2), (0, 0, h / 2), color, MAT_FABRIC)], []


def towel(w, d, h, color, rng) -> Shape:
    return [
        slab(-w / 2, -d / 2, 0, w / 2, d / 2, h, color, MAT_FABRIC),
        slab(-w / 2, d / 2 - 0.03, 0.002, w / 2, d / 2 + 0.002, h - 0.002, shade(color, 0.85), MAT_FABRIC),
    ], []


def plant(w, d, h, color, rng) -> Shape:
    r = _radius(w, d)
    parts = [lathe([(0, 0), (r * 0.7, 0), (r, h * 0.4), (0, h * 0.4)], (0, 0, 0), color)]
    for i in range(3):
        a = rng.uniform(0, 2 * np.pi)
        centre = (r * 0.3 * np.cos(a), r * 0.3 * np.sin(a), h * (0.55 + 0.08 * i))
        parts.append(blob((r * 0.8, r * 0.8, h * 0.3), centre, shade(LEAF, 0.9 + 0.1 * i), MAT_FABRIC, 1))
    return parts, []


def toy(w, d, h, color, rng) -> Shape:
    """A teddy bear: body, head, ears, nose."""
    b = w / 2
    return [
        blob((b * 0.8, d * 0.42, h * 0.3), (0, 0, h * 0.3), color, MAT_FABRIC),
        blob((b * 0.6, b * 0.6, b * 0.6), (0, 0.005, h * 0.72), color, MAT_FABRIC),
        blob((b * 0.22,) * 3, (-b * 0.45, 0, h * 0.92), shade(color, 0.85), MAT_FABRIC, 1),
        blob((b * 0.22,) * 3, (b * 0.45, 0, h * 0.92), shade(color, 0.85), MAT_FABRIC, 1),
        blob((b * 0.12,) * 3, (0, b * 0.55, h * 0.7), DARK, MAT_PLAIN, 1),
    ], []


def box_object(w, d, h, color, rng) -> Shape:
    """A closed box with a darker seam across the lid."""
    return [
        slab(-w / 2, -d / 2, 0, w / 2, d / 2, h, color),
        slab(-w / 2, -0.015, h, w / 2, 0.015, h + 0.002, shade(color, 0.75)),
    ], []


def tissue_box(w, d, h, color, rng) -> Shape:
    parts, surfaces = box_object(w, d, h, color, rng)
    parts.append(blob((0.03, 0.02, 0.03), (0, 0, h), (250, 250, 250), MAT_FABRIC, 1))  # the tissue sticking out
    return parts, surfaces


def lamp(w, d, h, color, rng) -> Shape:
    r = _radius(w, d)
    return [
        cyl(r * 0.5, 0.02, (0, 0, 0), color),
        cyl(0.01, h * 0.6, (0, 0, 0.02), STEEL, MAT_METAL, 10),
        lathe([(0, 0), (r, 0), (r * 0.7, h * 0.4), (0, h * 0.4)], (0, 0, h * 0.6), color, MAT_FABRIC),
    ], []


def clock(w, d, h, color, rng) -> Shape:
    return [
        cyl(w / 2, d * 0.6, (0, d * 0.3, h / 2), color, sections=28, axis="y"),
        cyl(w / 2 * 0.85, 0.004, (0, d * 0.62, h / 2), (244, 244, 238), sections=28, axis="y"),
        box((0.006, 0.004, w * 0.35), (0, d * 0.65, h / 2 + w * 0.15), DARK),
        box((w * 0.3, 0.004, 0.006), (w * 0.14, d * 0.65, h / 2), DARK),
        box((w * 0.3, d * 0.3, 0.02), (0, 0, 0.01), shade(color, 0.8)),
    ], []


def picture_frame(w, d, h, color, rng) -> Shape:
    pr, pg, pb = (int(v) for v in rng.integers(60, 220, 3))
    photo: RGB = (pr, pg, pb)
    return [
        slab(-w / 2, -d / 2, 0, w / 2, d / 2 - 0.02, h, color, _wood_or_plain(color)),
        slab(-w / 2 + 0.025, d / 2 - 0.02, 0.025, w / 2 - 0.025, d / 2 - 0.017, h - 0.025, photo),
    ], []


def shoe(w, d, h, color, rng) -> Shape:
    sole = shade(color, 0.5) if color[0] > 200 else (230, 230, 226)
    return [
        slab(-w / 2, -d / 2, 0, w / 2, d / 2, 0.025, sole),
        slab(-w / 2 + 0.005, -d / 2, 0.025, w / 2 - 0.005, -d / 2 + d * 0.45, h, color),
        slab(-w / 2 + 0.01, -d / 2 + d * 0.45, 0.025, w / 2 - 0.01, d / 2 - 0.01, h * 0.5, color),
    ], []


def bag(w, d, h, color, rng) -> Shape:
    """A soft body with two straps joined by a handle."""
    return [
        slab(-w / 2, -d / 2, 0, w / 2, d / 2, h * 0.85, color, MAT_FABRIC),
        slab(-w * 0.3, -0.008, h * 0.85, -w * 0.25, 0.008, h, shade(color, 0.8)),
        slab(w * 0.25, -0.008, h * 0.85, w * 0.3, 0.008, h, shade(color, 0.8)),
        slab(-w * 0.3, -0.008, h - 0.015, w * 0.3, 0.008, h, shade(color, 0.8)),
    ], []


def backpack(w, d, h, color, rng) -> Shape:
    """A soft body with a rounded top and a front pocket."""
    return [
        slab(-w / 2, -d / 2, 0, w / 2, d / 2, h * 0.85, color, MAT_FABRIC),
        blob((w / 2, d / 2, h * 0.12), (0, 0, h * 0.85), color, MAT_FABRIC, 1),
        slab(-w * 0.35, d / 2, h * 0.1, w * 0.35, d / 2 + 0.04, h * 0.45, shade(color, 0.8), MAT_FABRIC),
    ], []


def basket(w, d, h, color, rng) -> Shape:
    t = 0.012
    parts = [
        slab(-w / 2, -d / 2, 0, w / 2, d / 2, t, color, MAT_FABRIC),
        slab(-w / 2, -d / 2, 0, -w / 2 + t, d / 2, h, color, MAT_FABRIC),
        slab(w / 2 - t, -d / 2, 0, w / 2, d / 2, h, color, MAT_FABRIC),
        slab(-w / 2, -d / 2, 0, w / 2, -d / 2 + t, h, color, MAT_FABRIC),
        slab(-w / 2, d / 2 - t, 0, w / 2, d / 2, h, color, MAT_FABRIC),
    ]
    return parts, [Surface("basket", "inside", (-w / 2 + 0.03, -d / 2 + 0.03, w / 2 - 0.03, d / 2 - 0.03), t, 0.3)]


def candle(w, d, h, color, rng) -> Shape:
    r = _radius(w, d)
    return [
        cyl(r, h * 0.85, (0, 0, 0), color, sections=16),
        cyl(0.003, h * 0.06, (0, 0, h * 0.85), DARK, sections=6),
        blob((0.006, 0.006, 0.012), (0, 0, h * 0.95), (255, 200, 60), MAT_PLAIN, 1),
    ], []


def keyboard(w, d, h, color, rng) -> Shape:
    return [
        slab(-w / 2, -d / 2, 0, w / 2, d / 2, h * 0.6, color),
        slab(-w / 2 + 0.01, -d / 2 + 0.01, h * 0.6, w / 2 - 0.01, d / 2 - 0.01, h, shade(color, 0.75)),
    ], []


def monitor(w, d, h, color, rng) -> Shape:
    return [
        slab(-0.1, -d / 2, 0, 0.1, d / 2, 0.015, color),
        slab(-0.02, -0.04, 0.015, 0.02, -0.01, h * 0.35, color),
        slab(-w / 2, -0.035, h * 0.25, w / 2, 0.0, h, color),
        slab(-w / 2 + 0.012, 0.0, h * 0.25 + 0.012, w / 2 - 0.012, 0.003, h - 0.012, SCREEN, MAT_SCREEN),
    ], []


def phone(w, d, h, color, rng) -> Shape:
    return [
        slab(-w / 2, -d / 2, 0, w / 2, d / 2, h, color),
        slab(-w / 2 + 0.004, -d / 2 + 0.006, h, w / 2 - 0.004, d / 2 - 0.006, h + 0.001, (20, 24, 32), MAT_SCREEN),
    ], []


def toothbrush(w, d, h, color, rng) -> Shape:
    return [
        cyl(0.007, d, (0, 0, 0.008), color, sections=8, axis="y"),
        slab(-0.006, d / 2 - 0.03, 0.012, 0.006, d / 2 - 0.005, h, (240, 240, 240)),
    ], []


def soap(w, d, h, color, rng) -> Shape:
    return [blob((w / 2, d / 2, h / 2), (0, 0, h / 2), color, MAT_PLAIN, 2)], []


def pan(w, d, h, color, rng) -> Shape:
    r = _radius(w, d)
    return [
        lathe(_hollow(r * 0.85, r, h, 0.005), (0, d / 2 - r, 0), color, MAT_METAL, 28),
        slab(-0.014, d / 2 - 2 * r - 0.17, h * 0.6, 0.014, d / 2 - 2 * r + 0.005, h * 0.9, DARK),
    ], []


def _pot_with_spout(w, d, h, color, mat) -> Shape:
    """Kettle or teapot: a bellied body, lid knob, spout and handle."""
    r = _radius(w, d)
    body = [(0, 0), (r * 0.9, 0), (r, h * 0.35), (r * 0.7, h * 0.8), (r * 0.3, h * 0.85), (0, h * 0.85)]
    return [
        lathe(body, (0, 0, 0), color, mat),
        cyl(0.02, h * 0.12, (0, 0, h * 0.85), shade(color, 0.7), sections=10),
        slab(-0.012, -r - 0.04, h * 0.3, 0.012, -r + 0.01, h * 0.75, shade(color, 0.8)),
        box((0.025, 0.08, 0.025), (0, r + 0.03, h * 0.5), color),
    ], []


def kettle(w, d, h, color, rng) -> Shape:
    return _pot_with_spout(w, d, h, color, MAT_METAL)


def teapot(w, d, h, color, rng) -> Shape:
    return _pot_with_spout(w, d, h, color, MAT_PLAIN)


def toaster(w, d, h, color, rng) -> Shape:
    return [
        slab(-w / 2, -d / 2, 0, w / 2, d / 2, h, color, MAT_METAL),
        slab(-w * 0.35, -d * 0.3, h, w * 0.35, -d * 0.15, h + 0.002, DARK),
        slab(-w * 0.35, d * 0.15, h, w * 0.35, d * 0.3, h + 0.002, DARK),
        box((0.02, 0.03, 0.02), (w / 2 + 0.01, 0, h * 0.6), DARK),
    ], []


def microwave(w, d, h, color, rng) -> Shape:
    return [
        slab(-w / 2, -d / 2, 0, w / 2, d / 2, h, color, MAT_METAL),
        slab(-w / 2 + 0.03, d / 2, 0.04, w * 0.2, d / 2 + 0.005, h - 0.04, (30, 34, 40), MAT_SCREEN),
        slab(w * 0.25, d / 2, 0.04, w / 2 - 0.03, d / 2 + 0.005, h - 0.04, shade(color, 0.8)),
    ], []


def cutting_board(w, d, h, color, rng) -> Shape:
    return [slab(-w / 2, -d / 2, 0, w / 2, d / 2, h, color, _wood_or_plain(color))], []


def jar(w, d, h, color, rng) -> Shape:
    r = _radius(w, d)
    return [
        cyl(r, h * 0.85, (0, 0, 0), color, sections=18),
        cyl(r * 0.9, h * 0.15, (0, 0, h * 0.85), DARK, MAT_METAL, 18),
    ], []


def trash_can(w, d, h, color, rng) -> Shape:
    r = _radius(w, d)
    return [lathe(_hollow(r * 0.85, r, h, 0.01), (0, 0, 0), color)], []


def ball(w, d, h, color, rng) -> Shape:
    r = _radius(w, d)
    return [blob((r, r, r), (0, 0, r), color, MAT_PLAIN, 2)], []


def mouse(w, d, h, color, rng) -> Shape:
    return [
        blob((w / 2, d / 2, h * 0.5), (0, 0, h * 0.5), color, MAT_PLAIN, 2),
        slab(-w / 2, -d / 2, 0, w / 2, d / 2, 0.004, DARK),
    ], []


def apple(w, d, h, color, rng) -> Shape:
    r = _radius(w, d)
    return [
        blob((r, r, h * 0.48), (0, 0, h * 0.48), color, MAT_PLAIN, 2),
        cyl(0.004, 0.015, (0, 0, h * 0.9), (90, 60, 30), sections=6),
    ], []


def speaker(w, d, h, color, rng) -> Shape:
    return [
        slab(-w / 2, -d / 2, 0, w / 2, d / 2, h, color),
        cyl(w * 0.3, 0.01, (0, d / 2, h * 0.35), DARK, sections=20, axis="y"),
        cyl(w * 0.15, 0.01, (0, d / 2, h * 0.75), DARK, sections=16, axis="y"),
    ], []


OBJECT_SHAPES: dict[str, ObjectBuilder] = {
    "mug": mug,
    "cup": cup,
    "bottle": bottle,
    "vase": vase,
    "book": book,
    "bowl": bowl,
    "plate": plate,
    "laptop": laptop,
    "remote": remote,
    "pillow": pillow,
    "towel": towel,
    "plant": plant,
    "toy": toy,
    "box": box_object,
    "tissue box": tissue_box,
    "lamp": lamp,
    "clock": clock,
    "picture frame": picture_frame,
    "shoe": shoe,
    "bag": bag,
    "backpack": backpack,
    "basket": basket,
    "candle": candle,
    "keyboard": keyboard,
    "monitor": monitor,
    "phone": phone,
    "toothbrush": toothbrush,
    "soap": soap,
    "pan": pan,
    "kettle": kettle,
    "teapot": teapot,
    "toaster": toaster,
    "microwave": microwave,
    "cutting board": cutting_board,
    "jar": jar,
    "trash can": trash_can,
    "ball": ball,
    "mouse": mouse,
    "apple": apple,
    "speaker": speaker,
}


def build_object(cat: str, w: float, d: float, h: float, color: RGB, rng: np.random.Generator) -> Shape:
    """Parts and surfaces of one small object of category ``cat`` (local frame)."""
    builder = OBJECT_SHAPES.get(cat)
    if builder is None:
        raise KeyError(f"no shape for object category {cat!r}")
    return builder(w, d, h, color, rng)
