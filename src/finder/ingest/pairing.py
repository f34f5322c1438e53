"""Colour and depth paired by header stamp: each colour image with the nearest depth image within a
tolerance, one to one (greedy by increasing offset, as TUM's ``associate.py``; ``finder.scene.formats.tum``)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from finder.errors import SceneError
from finder.scene.formats.tum import associate


@dataclass
class Pairing:
    """``pairs``: (colour ordinal, depth ordinal) sorted by colour stamp; the counts and offsets reported."""

    pairs: list[tuple[int, int]]
    colors: int
    depths: int
    max_offset_ms: float
    tolerance_ms: float

    @property
    def dropped(self) -> int:
        return self.colors - len(self.pairs)

    def summary(self) -> str:
        return (
            f"{len(self.pairs)} colour/depth pairs kept, {self.dropped} colour images without depth within "
            f"{self.tolerance_ms:g} ms dropped (max offset {self.max_offset_ms:.1f} ms)"
        )


def pair(color_t: np.ndarray, depth_t: np.ndarray, tolerance_ms: float, color: str, depth: str) -> Pairing:
    """Pair colour stamps with depth stamps (seconds); a SceneError when no pair is within tolerance."""
    tol = tolerance_ms / 1000.0
    match = associate(color_t, depth_t, tol + 1e-9) if len(color_t) and len(depth_t) else {}
    pairs = sorted(match.items(), key=lambda p: (color_t[p[0]], p[0]))
    if not pairs:
        if len(color_t) and len(depth_t):
            d = np.sort(depth_t)
            j = np.searchsorted(d, color_t)
            lo, hi = d[np.clip(j - 1, 0, len(d) - 1)], d[np.clip(j, 0, len(d) - 1)]
            near = np.minimum(np.abs(color_t - lo), np.abs(color_t - hi))
            gap = f"; the nearest are {1000 * float(near.min()):.1f} ms apart"
        else:
            gap = f"; {color} has {len(color_t)} images, {depth} {len(depth_t)}"
        raise SceneError(
            f"colour ({color}) and depth ({depth}) are never within {tolerance_ms:g} ms of each other{gap}",
            "if the streams are in sync but stamped apart, raise --tolerance-ms; otherwise name the right "
            "topics with --color and --depth",
        )
    offsets = np.abs(np.array([color_t[i] - depth_t[j] for i, j in pairs]))
    return Pairing(pairs, len(color_t), len(depth_t), 1000.0 * float(offsets.max()), tolerance_ms)
