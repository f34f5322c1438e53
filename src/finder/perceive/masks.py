"""Detection masks as windows: the part of a mask's grid its pixels lie in.

Candidate formation needs, per detection, the mask's area, whether it touches the image
border, and its pixels on the depth grid. A full-resolution decode costs the whole image
(1296x968 for ScanNet colour) per detection even for a mug; ``MaskWindow`` reads area, box
and border straight from the run-length counts and decodes only the rows and columns of the
mask's box, and ``on_grid`` maps that window onto another camera's grid (colour -> depth)
without building either full-size mask. Every result equals the full-size computation's.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from finder import geometry as geo

if TYPE_CHECKING:
    from finder.scene.model import Intrinsics


@dataclass(frozen=True)
class MaskWindow:
    """A bool mask of ``shape`` (H, W) that is False outside ``crop``, the (h, w) window whose
    top-left pixel is (``top``, ``left``); ``area`` counts its True pixels."""

    shape: tuple[int, int]
    crop: np.ndarray
    top: int
    left: int
    area: int

    @property
    def touches_border(self) -> bool:
        """Some pixel lies in the first or last row or column (the object may be cut off)."""
        h, w = self.crop.shape
        if self.area == 0:
            return False
        return self.top == 0 or self.left == 0 or self.top + h == self.shape[0] or self.left + w == self.shape[1]

    def full(self) -> np.ndarray:
        """The mask at full size (tests and callers that need it)."""
        out = np.zeros(self.shape, dtype=bool)
        h, w = self.crop.shape
        out[self.top : self.top + h, self.left : self.left + w] = self.crop
        return out

    @classmethod
    def empty(cls, shape: tuple[int, int]) -> MaskWindow:
        return cls(shape, np.zeros((0, 0), dtype=bool), 0, 0, 0)

    @classmethod
    def from_mask(cls, mask: np.ndarray) -> MaskWindow:
        """The window of a full-size bool mask (its box of True pixels)."""
        mask = np.asarray(mask, dtype=bool)
        shape = (int(mask.shape[0]), int(mask.shape[1]))
        rows = np.flatnonzero(mask.any(axis=1))
        if len(rows) == 0:
            return cls.empty(shape)
        cols = np.flatnonzero(mask.any(axis=0))
        y0, y1, x0, x1 = int(rows[0]), int(rows[-1]) + 1, int(cols[0]), int(cols[-1]) + 1
        crop = mask[y0:y1, x0:x1]
        return cls(shape, crop, y0, x0, int(crop.sum()))

    @classmethod
    def from_rle(cls, size: Sequence[int], counts: Sequence[int]) -> MaskWindow:
        """The window of a row-major run-length encoding (runs alternate 0, 1, 0, ...; see
        ``finder.state.MaskRLE``); ValueError when the counts do not describe an (H, W) mask."""
        h, w = int(size[0]), int(size[1])
        c = np.asarray(counts, dtype=np.int64).reshape(-1)
        if (c < 0).any() or int(c.sum()) != h * w:
            raise ValueError(f"RLE counts sum to {int(c.sum())} (or are negative), expected {h}*{w}")
        ends = np.cumsum(c)
        starts = ends - c
        s, e = starts[1::2], ends[1::2]  # runs of True pixels, flat [s, e)
        keep = e > s
        s, e = s[keep], e[keep]
        if len(s) == 0:
            return cls.empty((h, w))
        y0, y1 = int(s[0] // w), int((e[-1] - 1) // w) + 1
        # a run that wraps to the next row covers the last column of one row and the first of the next
        one_row = s // w == (e - 1) // w
        x0 = int(np.where(one_row, s % w, 0).min())
        x1 = int(np.where(one_row, (e - 1) % w, w - 1).max()) + 1
        lo, hi = y0 * w, y1 * w  # decode only the rows of the box
        values = np.zeros(len(c), dtype=bool)
        values[1::2] = True
        flat = np.repeat(values, np.clip(ends, lo, hi) - np.clip(starts, lo, hi))
        crop = flat.reshape(y1 - y0, w)[:, x0:x1]
        return cls((h, w), crop, y0, x0, int((e - s).sum()))

    def on_grid(self, src: Intrinsics, dst: Intrinsics) -> MaskWindow:
        """This mask (on the grid of ``src``) resampled onto the grid of ``dst`` as
        ``geometry.resample_mask`` does, as a window of the destination grid."""
        if self.area == 0:
            return MaskWindow.empty((dst.height, dst.width))
        crop, top, left = geo.resample_window(self.crop, self.top, self.left, src, dst)
        return MaskWindow((dst.height, dst.width), crop, top, left, int(crop.sum()))
