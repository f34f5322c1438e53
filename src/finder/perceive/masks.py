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
        return MaskRuns.from_rle(size, counts).window()

    def pixels(self) -> tuple[np.ndarray, np.ndarray]:
        """Rows and columns (row-major, as ``np.nonzero`` of ``full()``) of the True pixels."""
        ys, xs = np.nonzero(self.crop)
        return ys + self.top, xs + self.left

    def pixels_on(self, src: Intrinsics, dst: Intrinsics) -> tuple[np.ndarray, np.ndarray]:
        """``pixels`` of ``on_grid(src, dst)``."""
        return self.on_grid(src, dst).pixels()

    def on_grid(self, src: Intrinsics, dst: Intrinsics) -> MaskWindow:
        """This mask (on the grid of ``src``) resampled onto the grid of ``dst`` as
        ``geometry.resample_mask`` does, as a window of the destination grid."""
        if self.area == 0:
            return MaskWindow.empty((dst.height, dst.width))
        crop, top, left = geo.resample_window(self.crop, self.top, self.left, src, dst)
        return MaskWindow((dst.height, dst.width), crop, top, left, int(crop.sum()))


@dataclass(frozen=True)
class MaskRuns:
    """A row-major run-length mask of ``shape`` (H, W) kept as its runs of True pixels, flat
    [``starts``, ``ends``) (non-empty, increasing): area, border and the pixels on another
    camera's grid are read from the runs without decoding the mask (``window`` decodes it)."""

    shape: tuple[int, int]
    starts: np.ndarray
    ends: np.ndarray

    @classmethod
    def from_rle(cls, size: Sequence[int], counts: Sequence[int]) -> MaskRuns:
        """The runs of a run-length encoding (as ``MaskWindow.from_rle``; ValueError likewise)."""
        h, w = int(size[0]), int(size[1])
        c = np.asarray(counts, dtype=np.int64).reshape(-1)
        if (c < 0).any() or int(c.sum()) != h * w:
            raise ValueError(f"RLE counts sum to {int(c.sum())} (or are negative), expected {h}*{w}")
        ends = np.cumsum(c)
        s, e = ends[1::2] - c[1::2], ends[1::2]  # runs of True pixels, flat [s, e)
        keep = e > s
        return cls((h, w), s[keep], e[keep])

    @property
    def area(self) -> int:
        return int((self.ends - self.starts).sum())

    def box(self) -> tuple[int, int, int, int]:
        """(y0, y1, x0, x1): the rows y0:y1 and columns x0:x1 the runs lie in (a non-empty mask)."""
        w = self.shape[1]
        s, e = self.starts, self.ends
        y0, y1 = int(s[0] // w), int((e[-1] - 1) // w) + 1
        # a run that wraps to the next row covers the last column of one row and the first of the next
        one_row = s // w == (e - 1) // w
        x0 = int(np.where(one_row, s % w, 0).min())
        x1 = int(np.where(one_row, (e - 1) % w, w - 1).max()) + 1
        return y0, y1, x0, x1

    @property
    def touches_border(self) -> bool:
        """As ``MaskWindow.touches_border``."""
        if len(self.starts) == 0:
            return False
        y0, y1, x0, x1 = self.box()
        return y0 == 0 or x0 == 0 or y1 == self.shape[0] or x1 == self.shape[1]

    def window(self) -> MaskWindow:
        """The decoded mask, as the window of its box."""
        if len(self.starts) == 0:
            return MaskWindow.empty(self.shape)
        w = self.shape[1]
        y0, y1, x0, x1 = self.box()
        lo, hi = y0 * w, y1 * w  # decode only the rows of the box
        bounds = np.clip(np.stack([self.starts, self.ends], axis=1).ravel(), lo, hi)
        edges = np.concatenate([[lo], bounds, [hi]])
        values = np.zeros(len(edges) - 1, dtype=bool)
        values[1::2] = True  # between a run's start and its end
        flat = np.repeat(values, np.diff(edges))
        crop = flat.reshape(y1 - y0, w)[:, x0:x1]
        return MaskWindow(self.shape, crop, y0, x0, self.area)

    def pixels(self) -> tuple[np.ndarray, np.ndarray]:
        """Rows and columns (row-major) of the True pixels."""
        flat = _expand(self.starts, self.ends - self.starts)
        return flat // self.shape[1], flat % self.shape[1]

    def pixels_on(self, src: Intrinsics, dst: Intrinsics) -> tuple[np.ndarray, np.ndarray]:
        """``MaskWindow.pixels_on(src, dst)`` of this mask (on the grid of ``src``): rows and columns
        (row-major) of the ``dst`` pixels whose rays hit a True pixel, as ``geometry.resample_mask``
        maps them, found per run: a run covers a range of destination columns in the
        destination rows that sample its row."""
        w = self.shape[1]
        y, x0, x1 = _row_segments(self.starts, self.ends, w)
        vs, us = geo.resample_maps(src, dst)  # non-decreasing
        c0, c1 = np.searchsorted(us, x0), np.searchsorted(us, x1)  # columns c with x0 <= us[c] < x1
        r0, r1 = np.searchsorted(vs, y), np.searchsorted(vs, y, side="right")  # rows r with vs[r] == y
        keep = (c1 > c0) & (r1 > r0)
        c0, c1, r0, n_rows = c0[keep], c1[keep], r0[keep], (r1 - r0)[keep]
        if len(n_rows) and n_rows.max() > 1:  # an upsampled row: one segment per destination row
            seg = np.repeat(np.arange(len(n_rows)), n_rows)
            rows = _expand(r0, n_rows)  # r0[k], r0[k] + 1, ... for each segment k
            order = np.argsort(rows, kind="stable")  # a row's segments come from one source row, in order
            rows, c0, c1 = rows[order], c0[seg][order], c1[seg][order]
        else:
            rows = r0
        lengths = c1 - c0
        return np.repeat(rows, lengths), _expand(c0, lengths)


def _row_segments(s: np.ndarray, e: np.ndarray, w: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Flat runs [s, e) of a width-``w`` grid cut at row ends: (row, first column, end column)
    per segment, in row-major order."""
    ya, yb = s // w, (e - 1) // w
    if np.array_equal(ya, yb):  # no run wraps (the usual case)
        return ya, s - ya * w, e - ya * w
    n = yb - ya + 1
    run = np.repeat(np.arange(len(s)), n)
    row = _expand(ya, n)  # each run's rows, ya to yb
    x0 = np.where(row == ya[run], s[run] - row * w, 0)
    x1 = np.where(row == yb[run], e[run] - row * w, w)
    return row, x0, x1


def _expand(first: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """The integers first[k], first[k] + 1, ..., first[k] + lengths[k] - 1 of every k, in order."""
    total = int(lengths.sum())
    if total == 0:
        return np.zeros(0, dtype=np.int64)
    return np.arange(total, dtype=np.int64) + np.repeat(first - (np.cumsum(lengths) - lengths), lengths)
