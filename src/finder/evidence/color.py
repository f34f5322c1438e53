"""Colour cue of an evidence card: sample a candidate's pixels in its views, name the colour.

Naming is nearest-prototype in CIELAB (perceptually uniform, so "nearest" means "looks
closest"): each basic colour name has a few prototypes spanning its light, dark and
muted shades, because shading and white balance move an object's pixels far from one
saturated swatch. The names are the base colour words of ``finder.language.vocab``.

Two things come before the naming. The pixels of each view are brightened by the view's exposure
gain (``finder.evidence.exposure``: a dim recording, or a room whose light is off, shows a white
counter as gray otherwise), so names and the RGB a card keeps are those of the surface under a
normal exposure. And some categories have a part every one of them shares whatever its own
colour (``PART_COLOURS``: a plant's leaves are green, a clock's face white, a mirror's glass
pale): what a person names is the rest (a blue plant is one in a blue pot), so pixels of the
part's colours are set aside when enough others remain.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from finder import geometry as geo
from finder.errors import FinderError
from finder.evidence.exposure import view_gain
from finder.language import vocab as V

if TYPE_CHECKING:
    from finder.scene import Scene
    from finder.state import Candidate

# (name, sRGB) prototypes; several per name
PROTOTYPES: list[tuple[str, tuple[int, int, int]]] = [
    ("red", (200, 30, 30)),
    ("red", (140, 20, 25)),
    ("red", (230, 70, 60)),
    ("red", (255, 0, 0)),
    ("red", (100, 20, 20)),
    ("orange", (240, 130, 30)),
    ("orange", (200, 100, 40)),
    ("orange", (250, 165, 90)),
    ("orange", (150, 80, 15)),
    ("yellow", (240, 220, 40)),
    ("yellow", (200, 180, 50)),
    ("yellow", (250, 240, 130)),
    ("yellow", (150, 130, 25)),
    ("green", (40, 160, 60)),
    ("green", (30, 90, 40)),
    ("green", (130, 200, 110)),
    ("green", (110, 130, 50)),
    ("green", (0, 255, 0)),
    ("blue", (30, 60, 200)),
    ("blue", (20, 30, 110)),
    ("blue", (100, 150, 220)),
    ("blue", (0, 0, 255)),
    ("blue", (60, 110, 170)),
    ("blue", (20, 25, 70)),
    ("blue", (170, 210, 235)),
    ("teal", (0, 128, 128)),
    ("teal", (40, 160, 160)),
    ("teal", (20, 80, 80)),
    ("purple", (120, 50, 160)),
    ("purple", (80, 30, 100)),
    ("purple", (170, 120, 200)),
    ("purple", (60, 25, 80)),
    ("pink", (240, 150, 180)),
    ("pink", (220, 80, 150)),
    ("pink", (250, 200, 210)),
    ("pink", (150, 80, 110)),
    ("brown", (120, 70, 30)),
    ("brown", (80, 50, 30)),
    ("brown", (160, 110, 70)),
    ("beige", (220, 200, 160)),
    ("beige", (235, 225, 195)),
    ("white", (250, 250, 250)),
    ("white", (225, 225, 228)),
    ("gray", (128, 128, 128)),
    ("gray", (90, 90, 95)),
    ("gray", (180, 180, 182)),
    ("black", (15, 15, 15)),
    ("black", (45, 45, 50)),
]
COLOR_NAMES = sorted({n for n, _ in PROTOTYPES})

# colours of a part every member of the category shows, which do not name the object (module
# docstring), and the largest share of an object's pixels the part covers: a clock's face is 0.85
# of its radius, about 3/4 of what its front shows, so a clock that is 4/5 face-white is a white
# clock; leaves may hide nearly all of a pot
PART_COLOURS: dict[str, tuple[tuple[str, ...], float]] = {
    "plant": (("green",), 0.85),
    "potted plant": (("green",), 0.85),
    "clock": (("white",), 0.75),
    "mirror": (("white", "gray", "blue"), 0.85),
}


def rgb_to_lab(rgb: np.ndarray) -> np.ndarray:
    """CIELAB (D65) of sRGB colours (N, 3) in 0..255 -> (N, 3)."""
    c = np.asarray(rgb, dtype=np.float64).reshape(-1, 3) / 255.0
    lin = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    m = np.array(
        [[0.4124564, 0.3575761, 0.1804375], [0.2126729, 0.7151522, 0.0721750], [0.0193339, 0.1191920, 0.9503041]]
    )
    xyz = lin @ m.T / np.array([0.95047, 1.0, 1.08883])
    f = np.where(xyz > (6 / 29) ** 3, np.cbrt(xyz), xyz / (3 * (6 / 29) ** 2) + 4 / 29)
    return np.stack([116 * f[:, 1] - 16, 500 * (f[:, 0] - f[:, 1]), 200 * (f[:, 1] - f[:, 2])], axis=1)


_PROTO_LAB = rgb_to_lab(np.array([p for _, p in PROTOTYPES]))
_PROTO_NAME = np.array([n for n, _ in PROTOTYPES])


def color_names(rgb: np.ndarray) -> np.ndarray:
    """(N,) basic colour names of sRGB colours (N, 3): the nearest prototype in CIELAB."""
    lab = rgb_to_lab(rgb)
    d = ((lab[:, None, :] - _PROTO_LAB[None]) ** 2).sum(-1)
    return _PROTO_NAME[np.argmin(d, axis=1)]


def color_name(rgb) -> str:
    """Basic colour name of one sRGB colour (3,)."""
    return str(color_names(np.asarray(rgb).reshape(1, 3))[0])


def describe(
    samples: np.ndarray, min_samples: int = 5, label: str | None = None
) -> tuple[str | None, tuple[int, int, int] | None]:
    """(name, median RGB) of pixel samples (N, 3); (None, None) with fewer than ``min_samples``.

    The per-channel median resists highlights, shadows and a few background pixels. With the
    object's category ``label``, pixels of its ``PART_COLOURS`` are left out first, unless they
    cover more of the samples than the part can (a leaf-green plant keeps its leaves, a white
    clock its white).
    """
    samples = np.asarray(samples).reshape(-1, 3)
    if len(samples) < min_samples:
        return None, None
    part, most = PART_COLOURS.get(label or "", ((), 1.0))
    if part:
        rest = samples[~np.isin(color_names(samples), part)]
        if len(rest) >= max(min_samples, (1.0 - most) * len(samples)):
            samples = rest
    med = np.median(samples, axis=0)
    rgb = tuple(int(round(float(x))) for x in med)
    return color_name(rgb), rgb  # type: ignore[return-value]


def sample_pixels(
    scene: Scene,
    cand: Candidate,
    views: list[int],
    points: np.ndarray | None = None,
    stride: int = 2,
    shrink: float = 0.8,
    tol: float = 0.05,
) -> np.ndarray:
    """RGB samples (N, 3) float of the candidate's surface in colour images of ``views``, each
    view's brightened by its exposure gain (``finder.evidence.exposure.view_gain``, clipped to 255).

    With the candidate's ``points`` (N, 3): project them into each view and keep those the
    depth map confirms as visible (not occluded). Without points (only the pydantic
    candidate): backproject each view's depth (every ``stride``-th pixel) and keep points
    inside the candidate's box shrunk to ``shrink`` of its size about its centre - the
    shrink keeps the support surface under an object and the wall behind it out.
    Colour and depth share the optical centre, so a point maps to colour pixels through
    the colour intrinsics. Views whose images cannot be read are skipped.
    """
    ck, dk = scene.color_intrinsics, scene.depth_intrinsics
    lo, hi = np.asarray(cand.bbox_min), np.asarray(cand.bbox_max)
    # at least 1 cm either way, so a flat object (a poster, a thin box face) keeps its pixels
    c, half = (lo + hi) / 2, np.maximum((hi - lo) / 2 * shrink, 0.01)
    out = []
    for f in views:
        try:
            frame = scene.frame(f)
            depth = scene.depth(f)
            rgb = scene.color(f)
        except (FinderError, OSError, ValueError):
            continue
        if points is not None and len(points):
            pts = points[geo.visible(points, dk, frame.pose, depth, tol=tol)]
        else:
            pts = geo.backproject(depth, dk, frame.pose, stride=stride)
            pts = pts[np.all(np.abs(pts - c) <= half, axis=1)]
        if not len(pts):
            continue
        uv, _ = geo.project(pts, ck, frame.pose)
        ok = geo.in_image(uv, ck)
        cols = np.rint(uv[ok, 0]).astype(np.int64)
        rows = np.rint(uv[ok, 1]).astype(np.int64)
        h, w = rgb.shape[:2]
        if (h, w) != (ck.height, ck.width):  # image stored at another size than its intrinsics
            rows, cols = rows * h // ck.height, cols * w // ck.width
        out.append(np.minimum(rgb[rows, cols, :3] * view_gain(scene, f), 255.0))
    return np.concatenate(out) if out else np.zeros((0, 3))


COLOUR_MARGIN = 15.0  # delta E: one colour clearly closer to an asked one than another, not shading noise


def colour_distance(rgb: tuple[int, int, int] | None, want: str) -> float | None:
    """Delta E (CIELAB) from ``rgb`` to the nearest prototype of the colour ``want`` (None: unknown)."""
    protos = [p for name, p in PROTOTYPES if name in V.colour_tokens(want)]
    if rgb is None or not protos:
        return None
    d = rgb_to_lab(np.array(protos, dtype=float)) - rgb_to_lab(np.array([rgb], dtype=float))
    return float(np.sqrt((d**2).sum(axis=1)).min())


def candidate_color(
    scene: Scene, cand: Candidate, views: list[int], points: Mapping[str, np.ndarray] | None = None
) -> tuple[str | None, tuple[int, int, int] | None]:
    """(colour name, median RGB) of a candidate over ``views``; (None, None) when unseen."""
    pts = points.get(cand.key) if points is not None else None
    return describe(sample_pixels(scene, cand, views, pts), label=V.canonical(cand.label) or cand.label)
