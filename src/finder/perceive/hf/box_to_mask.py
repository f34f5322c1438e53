"""Box helpers shared by the backends: clipping, NMS, and masks from depth inside a box.

Box detectors (OWLv2, Grounding DINO) give boxes, while Finder's candidate builder lifts
*masks* to 3D. Without a configured box-prompted segmenter (SAM / SAM2, see
``segmenters``), a box becomes a mask through the depth image:

1. depth is resampled to colour resolution by nearest neighbour along the shared
   optical rays (as ``finder.geometry.resample_mask``), so no depth is blended
   across an object's silhouette;
2. the *foreground depth* ``d0`` is the mode of a depth histogram over the central half
   of the box (falling back to the whole box when the centre has too little depth),
   because the object a detector boxes usually fills the box centre, while the box
   corners show what lies behind or in front of it;
3. the mask keeps the box pixels whose depth lies within ``band`` of ``d0``, where
   ``band = max(depth_band, depth_band_rel * metric box width at d0)`` - large
   objects are deep, small ones shallow;
4. only the largest 4-connected component survives, so a surface at the same depth
   elsewhere in the box (the floor around a chair's legs) does not join the object.

A box with (almost) no valid depth gives the whole box as its mask: the candidate
builder only backprojects pixels with depth, so this costs nothing downstream.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from scipy import ndimage

if TYPE_CHECKING:
    from finder.scene.model import Intrinsics, Scene

MIN_DEPTH_PIXELS = 4


def clip_box(box: np.ndarray | list[float], width: int, height: int) -> tuple[int, int, int, int] | None:
    """Float ``(x0, y0, x1, y1)`` -> int pixel box with exclusive max, inside the image; None if empty."""
    x0, y0, x1, y1 = (float(v) for v in box)
    if not all(np.isfinite([x0, y0, x1, y1])):
        return None
    bx0 = int(np.clip(np.floor(min(x0, x1)), 0, width))
    by0 = int(np.clip(np.floor(min(y0, y1)), 0, height))
    bx1 = int(np.clip(np.ceil(max(x0, x1)), 0, width))
    by1 = int(np.clip(np.ceil(max(y0, y1)), 0, height))
    if bx1 <= bx0 or by1 <= by0:
        return None
    return bx0, by0, bx1, by1


def box_iou(box: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """IoU of one ``(4,)`` box with ``(N, 4)`` boxes (x0, y0, x1, y1)."""
    ix = np.clip(np.minimum(box[2], boxes[:, 2]) - np.maximum(box[0], boxes[:, 0]), 0, None)
    iy = np.clip(np.minimum(box[3], boxes[:, 3]) - np.maximum(box[1], boxes[:, 1]), 0, None)
    inter = ix * iy
    area = (box[2] - box[0]) * (box[3] - box[1])
    areas = (boxes[:, 2] - boxes[:, 0]) * (boxes[:, 3] - boxes[:, 1])
    return inter / np.maximum(area + areas - inter, 1e-9)


def nms(boxes: np.ndarray, scores: np.ndarray, iou: float) -> np.ndarray:
    """Greedy non-maximum suppression; indices kept, best first. ``iou >= 1`` keeps all."""
    order = np.argsort(-np.asarray(scores, dtype=np.float64), kind="stable")
    if iou >= 1.0 or len(order) <= 1:
        return order
    boxes = np.asarray(boxes, dtype=np.float64)
    keep: list[int] = []
    while len(order):
        i, order = order[0], order[1:]
        keep.append(int(i))
        if len(order):
            order = order[box_iou(boxes[i], boxes[order]) <= iou]
    return np.asarray(keep, dtype=np.int64)


def resample_nearest(image: np.ndarray, src: Intrinsics, dst: Intrinsics) -> np.ndarray:
    """Map a (src.height, src.width) image onto dst's pixel grid along shared rays; outside -> 0."""
    if src == dst:
        return image
    us = np.rint(src.fx * (np.arange(dst.width) - dst.cx) / dst.fx + src.cx).astype(np.int64)
    vs = np.rint(src.fy * (np.arange(dst.height) - dst.cy) / dst.fy + src.cy).astype(np.int64)
    out = image[np.ix_(np.clip(vs, 0, src.height - 1), np.clip(us, 0, src.width - 1))].copy()
    out[~((vs >= 0) & (vs < src.height))] = 0
    out[:, ~((us >= 0) & (us < src.width))] = 0
    return out


def depth_in_color(scene: Scene, frame_index: int) -> np.ndarray:
    """Frame depth in metres on the colour grid (0 = no reading)."""
    depth = np.asarray(scene.depth(frame_index), dtype=np.float32)
    return resample_nearest(np.nan_to_num(depth, nan=0.0, posinf=0.0), scene.depth_intrinsics, scene.color_intrinsics)


class DepthBoxMasker:
    """Masks from the depth inside each box (module docstring explains the rule)."""

    name = "depth"

    def __init__(self, depth_band: float = 0.1, depth_band_rel: float = 0.5, bin_size: float = 0.05):
        self.depth_band = float(depth_band)
        self.depth_band_rel = float(depth_band_rel)
        self.bin_size = float(bin_size)

    def key(self) -> str:
        return f"depth(band={self.depth_band},rel={self.depth_band_rel},bin={self.bin_size})"

    def masks(
        self, scene: Scene, frame_index: int, image: np.ndarray, boxes: list[tuple[int, int, int, int]]
    ) -> list[np.ndarray]:
        if not boxes:
            return []
        depth = depth_in_color(scene, frame_index)
        fx = scene.color_intrinsics.fx
        return [self.mask(depth, b, fx) for b in boxes]

    def foreground_depth(self, d: np.ndarray) -> float | None:
        """Mode of the central half's depth histogram (whole box when the centre is empty)."""
        h, w = d.shape
        centre = d[h // 4 : h - h // 4, w // 4 : w - w // 4]  # never empty for h, w >= 1
        vals = centre[centre > 0]
        if vals.size < MIN_DEPTH_PIXELS:
            vals = d[d > 0]
        if vals.size < MIN_DEPTH_PIXELS:
            return None
        lo = float(vals.min())
        bins = np.floor((vals - lo) / self.bin_size).astype(np.int64)
        mode = np.bincount(bins).argmax()
        return float(np.median(vals[np.abs(bins - mode) <= 1]))

    def mask(self, depth: np.ndarray, box: tuple[int, int, int, int], fx: float) -> np.ndarray:
        x0, y0, x1, y1 = box
        out = np.zeros(depth.shape, dtype=bool)
        d = depth[y0:y1, x0:x1]
        d0 = self.foreground_depth(d)
        if d0 is None:
            out[y0:y1, x0:x1] = True
            return out
        band = max(self.depth_band, self.depth_band_rel * (x1 - x0) * d0 / fx)
        inside = (d > 0) & (np.abs(d - d0) <= band)
        labels, n = ndimage.label(inside)
        if n > 1:
            sizes = np.bincount(labels.ravel())
            sizes[0] = 0
            inside = labels == sizes.argmax()
        out[y0:y1, x0:x1] = inside
        if not out.any():
            out[y0:y1, x0:x1] = True
        return out
