"""Which frames view which points, for many frames at once (the frame table's columns).

The router asks this every loop: frames looking at explored points (``looking_at``) and frames
viewing candidates (``frames_viewing``, the vectorised ``finder.stages.local_frames``). Each
answers exactly what projecting the points into one frame at a time with
``finder.geometry.project`` answers (the same arithmetic, batched over frames in chunks of
``CHUNK``), so routing does not change, only its cost: a few array passes instead of a Python
call per frame.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from finder.scene.model import Intrinsics, Scene

CHUNK = 8192  # frames per batch: memory is CHUNK x points x 3 doubles


def in_view(poses: np.ndarray, K: Intrinsics, points: np.ndarray, radii: np.ndarray, far: np.ndarray) -> np.ndarray:
    """(F, P) bool: point p lies in front of camera f within ``far[p]`` and projects into the image
    widened by the pixel footprint of ``radii[p]`` (at most half the image width).

    ``poses`` (F, 4, 4) camera-to-world; the test of ``finder.geometry.project`` per frame.
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    out = np.zeros((len(poses), len(pts)), dtype=bool)
    if len(pts) == 0:
        return out
    for s in range(0, len(poses), CHUNK):
        P = poses[s : s + CHUNK]
        cam = np.matmul(pts[None, :, :] - P[:, None, :3, 3], P[:, :3, :3])  # R^T (p - t), as project()
        z = cam[..., 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            u = K.fx * cam[..., 0] / z + K.cx
            v = K.fy * cam[..., 1] / z + K.cy
            margin = np.minimum(K.fx * radii / np.maximum(z, 1e-6), K.width / 2)
            out[s : s + CHUNK] = (
                (z > 0)
                & (z <= far)
                & (u >= -margin)
                & (u < K.width + margin)
                & (v >= -margin)
                & (v < K.height + margin)
            )
    return out


def looking_at(scene: Scene, rows: np.ndarray, centers: np.ndarray, radii: np.ndarray, max_range: float) -> np.ndarray:
    """(len(rows),) bool: the frame of each table row sees any centre, widened by its radius,
    within ``max_range`` plus that radius."""
    centers = np.asarray(centers, dtype=np.float64).reshape(-1, 3)
    if len(centers) == 0 or len(rows) == 0:
        return np.zeros(len(rows), dtype=bool)
    radii = np.asarray(radii, dtype=np.float64).reshape(-1)
    poses = scene.table.poses[np.asarray(rows, dtype=np.int64)]
    return np.asarray(in_view(poses, scene.color_intrinsics, centers, radii, max_range + radii).any(axis=1))


def frames_viewing(
    scene: Scene,
    points: np.ndarray,
    radius: float,
    budget: int,
    exclude: Iterable[int] | None = None,
    max_range: float = 6.0,
    only: Iterable[int] | None = None,
) -> list[int]:
    """``finder.stages.local_frames``, vectorised: frames that see the neighbourhood (``radius``)
    of any of ``points``, taken round-robin over the points (closest camera first, ties by frame
    index), at most ``budget``, sorted. ``only``: look among these frames alone (what excluding
    every other frame gives, without listing them)."""
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    if budget <= 0 or len(pts) == 0:
        return []
    table = scene.table
    rows = np.arange(len(table))
    if only is not None:
        rows = rows[np.isin(table.indices, np.asarray(list(only), dtype=np.int64))]
    skip = list(exclude or ())
    if skip:
        rows = rows[~np.isin(table.indices[rows], np.asarray(skip, dtype=np.int64))]
    poses = table.poses[rows]
    radii = np.full(len(pts), float(radius))
    ok = in_view(poses, scene.color_intrinsics, pts, radii, np.full(len(pts), float(max_range)))
    index = table.indices[rows]
    per_point: list[list[int]] = []
    for p in range(len(pts)):
        hit = np.flatnonzero(ok[:, p])
        dist = np.linalg.norm(pts[p] - poses[hit, :3, 3], axis=1)
        per_point.append(index[hit][np.lexsort((index[hit], dist))].tolist())
    union = set().union(*per_point)
    if budget >= len(union):  # the round robin would take every one of them
        return sorted(union)
    out: list[int] = []
    taken: set[int] = set()
    cursors = [0] * len(pts)
    while len(out) < budget and any(c < len(lst) for c, lst in zip(cursors, per_point)):
        for p, lst in enumerate(per_point):
            while cursors[p] < len(lst) and lst[cursors[p]] in taken:
                cursors[p] += 1
            if cursors[p] < len(lst) and len(out) < budget:
                fi = lst[cursors[p]]
                out.append(fi)
                taken.add(fi)
    return sorted(out)
