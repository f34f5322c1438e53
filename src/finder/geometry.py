"""Geometry of posed RGB-D frames: (back)projection, visibility, boxes, rooms (point-cloud cleanup:
``finder.pointcloud``, re-exported here).

Conventions (shared with ``finder.scene.model``):

- ``pose`` is camera-to-world, 4x4, OpenCV camera axes (x right, y down, z forward);
- world frame z-up, metres;
- pixel ``(u, v)`` = (column, row); integer coordinates are pixel centres, so
  ``x_cam = (u - cx) * z / fx`` and a projected point rounds to its pixel;
- depth images are float metres with 0 meaning "no reading".

Everything is vectorised over points; shapes are given in the docstrings.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from finder.pointcloud import (  # noqa: F401 - re-exported: point-cloud cleanup lives in its own module
    cluster_labels,
    graph_components,
    largest_cluster,
    outlier_mask,
    remove_outliers,
    voxel_downsample,
    voxel_downsample_columns,
    voxel_keys,
)

if TYPE_CHECKING:
    from finder.scene.model import Intrinsics, Room


# ---------------------------------------------------------------- projection
def _ray_grid(K: Intrinsics, stride: int) -> tuple[np.ndarray, np.ndarray]:
    """Normalised ray coordinates of the strided pixel grid: x (W',), y (H',)."""
    us = np.arange(0, K.width, stride, dtype=np.float64)
    vs = np.arange(0, K.height, stride, dtype=np.float64)
    return (us - K.cx) / K.fx, (vs - K.cy) / K.fy


def _ray_tables(xr: np.ndarray, yr: np.ndarray, pose: np.ndarray) -> tuple[list, list, np.ndarray]:
    """Per-axis float32 tables of a pose's world ray directions: column terms, row terms, origin.

    world point = t + z * (R @ ray); the ray's world direction splits into a column term
    R[:,0]*x(u) and a row term R[:,1]*y(v) + R[:,2], so per axis two small tables replace a
    per-pixel 3x3 product. float32 keeps it fast (error ~1e-6 m at 10 m, far below depth
    noise); points are float64. Every backprojection uses these tables, so a window of an
    image gives bit-for-bit the points the whole image gives there.
    """
    pose = np.asarray(pose, dtype=np.float64)
    R, t = pose[:3, :3], pose[:3, 3]
    col_t = [(R[k, 0] * xr).astype(np.float32) for k in range(3)]
    row_t = [(R[k, 1] * yr + R[k, 2]).astype(np.float32) for k in range(3)]
    return col_t, row_t, t


def _backproject(depth, K, pose, mask, stride, depth_max, want_uv):
    depth = np.asarray(depth)
    if depth.shape != (K.height, K.width):
        raise ValueError(f"depth has shape {depth.shape}, intrinsics expect {(K.height, K.width)}")
    d = depth[::stride, ::stride].astype(np.float32, copy=False)
    with np.errstate(invalid="ignore"):
        valid = d > 0  # also False for nan
        if depth_max is not None:
            valid &= d <= depth_max
    if mask is not None:
        mask = np.asarray(mask, dtype=bool)
        if mask.shape != depth.shape:
            raise ValueError(f"mask has shape {mask.shape}, depth has {depth.shape}: resample_mask first")
        valid &= mask[::stride, ::stride]
    idx = np.flatnonzero(valid)
    h, w = d.shape
    xr, yr = _ray_grid(K, stride)
    col_t, row_t, t = _ray_tables(xr, yr, pose)
    dense = len(idx) * 4 > d.size  # most pixels valid: full-image arithmetic beats gathers
    rows = cols = None
    if not dense or want_uv:
        rows, cols = np.divmod(idx, w)
    z = d.ravel()[idx] if not dense else None
    out = np.empty((len(idx), 3), dtype=np.float64)
    for k in range(3):
        if dense:
            grid = col_t[k][None, :] + row_t[k][:, None]
            grid *= d
            out[:, k] = grid.ravel()[idx]
        else:
            out[:, k] = z * (col_t[k][cols] + row_t[k][rows])
    out += t
    uv = np.stack([cols * stride, rows * stride], axis=1).astype(np.int64) if want_uv else None
    return out, uv


def backproject_pixels(
    depth: np.ndarray,
    K: Intrinsics,
    pose: np.ndarray,
    mask: np.ndarray | None = None,
    stride: int = 1,
    depth_max: float | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Lift valid depth pixels to world points, keeping their pixel coordinates.

    depth: (H, W) metres, 0 (or nan) = invalid; K: intrinsics of the depth image; pose: (4, 4)
    camera-to-world; mask: optional (H, W) bool selecting pixels; stride: sample every
    ``stride``-th row and column; depth_max: drop readings farther than this (metres).
    Returns points (N, 3) float64 world coordinates and uv (N, 2) int64 (column, row),
    in row-major pixel order.
    """
    return _backproject(depth, K, pose, mask, stride, depth_max, True)


def backproject(
    depth: np.ndarray,
    K: Intrinsics,
    pose: np.ndarray,
    mask: np.ndarray | None = None,
    stride: int = 1,
    depth_max: float | None = None,
) -> np.ndarray:
    """World points (N, 3) of the valid (and masked) depth pixels; see ``backproject_pixels``."""
    return _backproject(depth, K, pose, mask, stride, depth_max, False)[0]


def backproject_window(
    depth: np.ndarray,
    K: Intrinsics,
    pose: np.ndarray,
    mask: np.ndarray,
    top: int,
    left: int,
    depth_max: float | None = None,
) -> np.ndarray:
    """World points (N, 3) of the valid depth pixels under a mask window.

    ``mask`` (h, w) bool covers rows ``top:top+h`` and columns ``left:left+w`` of the depth
    image (H, W), K its intrinsics. The result equals ``backproject(depth, K, pose, mask=full,
    depth_max=depth_max)`` for the full-size mask that is ``mask`` there and False elsewhere,
    in the same (row-major) order and to the bit, but costs only the window's pixels: an
    object's mask covers a small part of the frame.
    """
    depth = np.asarray(depth)
    if depth.shape != (K.height, K.width):
        raise ValueError(f"depth has shape {depth.shape}, intrinsics expect {(K.height, K.width)}")
    mask = np.asarray(mask, dtype=bool)
    h, w = mask.shape
    if top < 0 or left < 0 or top + h > K.height or left + w > K.width:
        raise ValueError(f"mask window {h}x{w} at ({top}, {left}) leaves the {K.height}x{K.width} depth image")
    d = depth[top : top + h, left : left + w].astype(np.float32, copy=False)
    with np.errstate(invalid="ignore"):
        valid = d > 0  # also False for nan
        if depth_max is not None:
            valid &= d <= depth_max
    valid &= mask
    wr, wc = np.nonzero(valid)
    z = d[wr, wc]
    xr, yr = _ray_grid(K, 1)
    col_t, row_t, t = _ray_tables(xr[left : left + w], yr[top : top + h], pose)
    out = np.empty((len(z), 3), dtype=np.float64)
    for k in range(3):
        out[:, k] = z * (col_t[k][wc] + row_t[k][wr])
    out += t
    return out


def backproject_columns(
    depth: np.ndarray,
    K: Intrinsics,
    pose: np.ndarray,
    rows: np.ndarray,
    cols: np.ndarray,
    depth_max: float | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World coordinates (x, y, z: three (N,) float64 columns) of the valid depth pixels among
    the pixels ``rows``, ``cols`` (int arrays of pixels inside the depth grid), in the order given.

    For the pixels of a mask window in row-major order these are ``backproject_window``'s
    points to the bit, column by column: a caller that goes on per axis (``voxel_downsample_columns``)
    skips the (N, 3) array, and one that already holds the mask's pixel list skips a mask.
    """
    depth = np.asarray(depth)
    if depth.shape != (K.height, K.width):
        raise ValueError(f"depth has shape {depth.shape}, intrinsics expect {(K.height, K.width)}")
    # a flat take: faster than indexing the (H, W) array with two index arrays
    z = depth.reshape(-1).take(rows * K.width + cols).astype(np.float32, copy=False)
    with np.errstate(invalid="ignore"):
        valid = z > 0  # also False for nan
        if depth_max is not None:
            valid &= z <= depth_max
    if not valid.all():
        z, rows, cols = z[valid], rows[valid], cols[valid]
    xr, yr = _ray_grid(K, 1)
    col_t, row_t, t = _ray_tables(xr, yr, pose)
    x, y, w = (np.add(z * (col_t[k][cols] + row_t[k][rows]), t[k], dtype=np.float64) for k in range(3))
    return x, y, w


def world_to_camera(points: np.ndarray, pose: np.ndarray) -> np.ndarray:
    """Camera-frame coordinates (N, 3) of world points (N, 3) for a camera-to-world pose."""
    pose = np.asarray(pose, dtype=np.float64)
    R, t = pose[:3, :3], pose[:3, 3]
    return (np.asarray(points, dtype=np.float64).reshape(-1, 3) - t) @ R  # R^T (p - t), row-wise


def project(points: np.ndarray, K: Intrinsics, pose: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Project world points (N, 3) into the image: uv (N, 2) float (column, row), z (N,) depth.

    Points behind the camera (z <= 0) get uv = nan.
    """
    cam = world_to_camera(points, pose)
    z = cam[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        u = K.fx * cam[:, 0] / z + K.cx
        v = K.fy * cam[:, 1] / z + K.cy
    uv = np.stack([u, v], axis=1)
    uv[z <= 0] = np.nan
    return uv, z


def in_image(uv: np.ndarray, K: Intrinsics) -> np.ndarray:
    """(N,) bool: projected coordinates (N, 2) round to a pixel inside the image."""
    with np.errstate(invalid="ignore"):
        r = np.rint(uv)
        return (r[:, 0] >= 0) & (r[:, 0] < K.width) & (r[:, 1] >= 0) & (r[:, 1] < K.height)


def visible(
    points: np.ndarray,
    K: Intrinsics,
    pose: np.ndarray,
    depth_map: np.ndarray | None = None,
    tol: float = 0.05,
    missing_ok: bool = False,
) -> np.ndarray:
    """(N,) bool: world points (N, 3) seen by the camera.

    A point is visible when it is in front of the camera (z > 0), its projection rounds to
    a pixel inside the image, and - when ``depth_map`` (H, W metres, depth intrinsics ``K``)
    is given - the measured depth there agrees: ``|z - d| < tol * max(1, z)``. The tolerance
    grows with range because depth noise does. A point behind the measured surface is
    occluded; one well in front of it lies in observed free space, so it is not "seen" either.
    Pixels without a reading (d = 0) count as visible only if ``missing_ok``.
    """
    uv, z = project(points, K, pose)
    ok = (z > 0) & in_image(uv, K)
    if depth_map is None or not ok.any():
        return ok
    idx = np.flatnonzero(ok)
    cols = np.rint(uv[idx, 0]).astype(np.int64)
    rows = np.rint(uv[idx, 1]).astype(np.int64)
    d = np.asarray(depth_map)[rows, cols].astype(np.float64)
    zi = z[idx]
    has = np.isfinite(d) & (d > 0)
    agree = np.abs(zi - d) < tol * np.maximum(1.0, zi)
    ok[idx] = np.where(has, agree, missing_ok)
    return ok


@lru_cache(maxsize=32)
def resample_maps(src: Intrinsics, dst: Intrinsics) -> tuple[np.ndarray, np.ndarray]:
    """Source row (dst.height,) and source column (dst.width,) that each destination row and
    column's rays hit, rounded to the nearest pixel; may lie outside the source image.

    Both cameras share the optical centre and orientation (see ``resample_mask``), so the map
    is separable and, with fx, fy > 0, non-decreasing. Cached per pair of intrinsics (a scene
    has one pair); the arrays are read-only.
    """
    xr, yr = _ray_grid(dst, 1)
    vs = np.rint(src.fy * yr + src.cy).astype(np.int64)
    us = np.rint(src.fx * xr + src.cx).astype(np.int64)
    vs.setflags(write=False)
    us.setflags(write=False)
    return vs, us


def resample_mask(mask: np.ndarray, src: Intrinsics, dst: Intrinsics) -> np.ndarray:
    """Map a bool mask (src.height, src.width) onto another image grid (dst.height, dst.width).

    Each destination pixel takes the source pixel its ray hits (nearest neighbour). Both
    cameras share the optical centre and orientation, as ScanNet's colour/depth exports
    assume, so only the intrinsics differ. Rays falling outside the source image are False.
    """
    mask = np.asarray(mask, dtype=bool)
    if mask.shape != (src.height, src.width):
        raise ValueError(f"mask has shape {mask.shape}, source intrinsics expect {(src.height, src.width)}")
    if src == dst:
        return mask.copy()
    vs, us = resample_maps(src, dst)
    u_ok = (us >= 0) & (us < src.width)
    v_ok = (vs >= 0) & (vs < src.height)
    out = mask[np.ix_(np.clip(vs, 0, src.height - 1), np.clip(us, 0, src.width - 1))]
    out &= v_ok[:, None] & u_ok[None, :]
    return out


def resample_window(
    mask: np.ndarray, top: int, left: int, src: Intrinsics, dst: Intrinsics
) -> tuple[np.ndarray, int, int]:
    """``resample_mask`` of a mask window: (window on the dst grid, its top row, its left column).

    ``mask`` (h, w) covers rows ``top:top+h`` and columns ``left:left+w`` of a src-grid mask
    that is False elsewhere; the result is the part of ``resample_mask(full, src, dst)`` that
    can be True (everything outside it is False), computed without the full grids. The
    window may be empty (0 rows or columns) when no destination ray hits the mask's box.
    """
    mask = np.asarray(mask, dtype=bool)
    h, w = mask.shape
    vs, us = resample_maps(src, dst)
    # the maps are non-decreasing: the destination rows (columns) that hit the window are a range
    r0, r1 = np.searchsorted(vs, [top, top + h]).tolist()
    c0, c1 = np.searchsorted(us, [left, left + w]).tolist()
    return mask[np.ix_(vs[r0:r1] - top, us[c0:c1] - left)], r0, c0


def camera_pose_look_at(
    eye: Sequence[float] | np.ndarray, target: Sequence[float] | np.ndarray, up: Sequence[float] = (0.0, 0.0, 1.0)
) -> np.ndarray:
    """(4, 4) camera-to-world pose (OpenCV axes) at ``eye`` looking at ``target``.

    The camera's y axis points "down" relative to ``up``; when the view direction is
    parallel to ``up`` another up vector is used so the pose stays well defined.
    """
    e = np.asarray(eye, dtype=np.float64)
    f = np.asarray(target, dtype=np.float64) - e
    n = np.linalg.norm(f)
    if n < 1e-12:
        raise ValueError("camera_pose_look_at: eye and target coincide")
    f /= n
    upv = np.asarray(up, dtype=np.float64)
    x = np.cross(f, upv)
    if np.linalg.norm(x) < 1e-9:
        x = np.cross(f, np.array([0.0, 1.0, 0.0]) if abs(f[1]) < 0.9 else np.array([1.0, 0.0, 0.0]))
    x /= np.linalg.norm(x)
    y = np.cross(f, x)
    pose = np.eye(4)
    pose[:3, 0], pose[:3, 1], pose[:3, 2], pose[:3, 3] = x, y, f, e
    return pose


# ---------------------------------------------------------------- point clouds: finder.pointcloud
# ---------------------------------------------------------------- boxes
def centroid(points: np.ndarray) -> np.ndarray:
    """(3,) mean of points (N, 3)."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if len(points) == 0:
        raise ValueError("centroid of an empty point set")
    return points.mean(axis=0)


def aabb(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Axis-aligned box (min (3,), max (3,)) of points (N, 3)."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if len(points) == 0:
        raise ValueError("bounding box of an empty point set")
    cols = [points[:, k] for k in range(3)]  # numpy reduces three columns faster than (N, 3) along axis 0
    return np.array([c.min() for c in cols]), np.array([c.max() for c in cols])


def obb(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Gravity-aligned oriented box of points (N, 3): center (3,), axes (3, 3), extents (3,).

    PCA in the x-y plane gives the two horizontal axes; the third stays world z, since
    furniture and objects stand upright. ``axes[:, k]`` is axis k; extents are full sizes.
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if len(points) == 0:
        raise ValueError("bounding box of an empty point set")
    xy = points[:, :2] - points[:, :2].mean(axis=0)
    if len(points) >= 2 and np.ptp(xy, axis=0).max() > 0:
        _, vecs = np.linalg.eigh(xy.T @ xy)
        major = vecs[:, 1]
    else:
        major = np.array([1.0, 0.0])
    axes = np.array([[major[0], -major[1], 0.0], [major[1], major[0], 0.0], [0.0, 0.0, 1.0]])
    local = points @ axes  # coordinates along each axis
    lo, hi = local.min(axis=0), local.max(axis=0)
    return axes @ ((lo + hi) / 2), axes, hi - lo


def box_gap(min_a: np.ndarray, max_a: np.ndarray, min_b: np.ndarray, max_b: np.ndarray) -> np.ndarray:
    """Per-axis gap (..., 3) between axis boxes; 0 where they overlap along that axis."""
    return np.maximum(0.0, np.maximum(np.asarray(min_a) - max_b, np.asarray(min_b) - max_a))


def close_box_pairs(lo: np.ndarray, hi: np.ndarray, tol: float, block: int = 2_000_000):
    """Yield, in blocks, the pairs ``(i, j)`` (two int arrays, i != j, each pair once) of the axis boxes
    ``lo``/``hi`` (N, 3) whose gap is at most ``tol`` on every axis: the pairs of
    ``np.all(box_gap(...) <= tol, -1)`` over the upper triangle, without its N x N x 3 array.

    A sweep along x: boxes sorted by their low x edge, so a box is compared only with the boxes whose
    low edge lies before its own high edge (+ ``tol``), at most ``block`` box pairs at a time. Memory
    is linear in N and in ``block``; time is N log N plus the pairs compared."""
    n = len(lo)
    order = np.argsort(lo[:, 0], kind="stable")
    slo, shi = lo[order], hi[order]
    # a margin over tol so rounding never drops a pair the exact gap test below keeps
    ends = np.searchsorted(slo[:, 0], shi[:, 0] + tol + 1e-9 * (1.0 + abs(tol)), side="right")
    a = 0
    while a < n:
        b = min(n, a + max(1, block // max(1, int(ends[a]) - a)))
        width = int(ends[a:b].max()) - a
        while b - a > 1 and (b - a) * width > block:
            b = a + (b - a) // 2
            width = int(ends[a:b].max()) - a
        rows = np.arange(a, b)
        cols = np.arange(a, a + width)
        gap = box_gap(slo[a:b, None], shi[a:b, None], slo[None, a : a + width], shi[None, a : a + width])
        close = np.all(gap <= tol, axis=-1) & (cols[None, :] > rows[:, None])
        r, c = np.nonzero(close)
        if r.size:
            yield order[rows[r]], order[cols[c]]
        a = b


def box_distance(min_a, max_a, min_b, max_b) -> float:
    """Euclidean distance between two axis-aligned boxes (0 when they touch or overlap)."""
    return float(np.linalg.norm(box_gap(min_a, max_a, min_b, max_b)))


def xy_overlap(min_a, max_a, min_b, max_b) -> float:
    """Fraction of box a's x-y footprint area covered by box b's footprint, in [0, 1]."""
    lo = np.maximum(np.asarray(min_a)[:2], np.asarray(min_b)[:2])
    hi = np.minimum(np.asarray(max_a)[:2], np.asarray(max_b)[:2])
    inter = float(np.prod(np.maximum(0.0, hi - lo)))
    area = float(np.prod(np.maximum(np.asarray(max_a)[:2] - np.asarray(min_a)[:2], 1e-9)))
    return min(1.0, inter / area)


# ---------------------------------------------------------------- rooms and walls
def point_in_polygon(xy: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """(N,) bool: points xy (N, 2) inside polygon (M, 2) by the even-odd rule (concave is fine).

    Points exactly on an edge may fall either way. Work is O(N*M), chunked over points.
    """
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    poly = np.asarray(polygon, dtype=np.float64).reshape(-1, 2)
    out = np.zeros(len(xy), dtype=bool)
    if len(poly) < 3 or len(xy) == 0:
        return out
    a, b = poly, np.roll(poly, -1, axis=0)
    step = max(1, 2_000_000 // len(poly))
    for s in range(0, len(xy), step):
        x = xy[s : s + step, 0:1]
        y = xy[s : s + step, 1:2]
        straddle = (a[:, 1] > y) != (b[:, 1] > y)  # edge crosses the horizontal line through y
        with np.errstate(divide="ignore", invalid="ignore"):
            x_cross = a[:, 0] + (y - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
        out[s : s + step] = (np.count_nonzero(straddle & (x < x_cross), axis=1) % 2) == 1
    return out


def polygon_edges(polygon: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Edges of a closed polygon (M, 2) as segment ends a (M, 2), b (M, 2)."""
    poly = np.asarray(polygon, dtype=np.float64).reshape(-1, 2)
    return poly, np.roll(poly, -1, axis=0)


def point_segment_distance(xy: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(N, M) distances from points xy (N, 2) to segments a-b, a and b (M, 2)."""
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 1, 2)
    a = np.asarray(a, dtype=np.float64).reshape(1, -1, 2)
    ab = np.asarray(b, dtype=np.float64).reshape(1, -1, 2) - a
    denom = np.maximum((ab**2).sum(-1), 1e-18)
    t = np.clip(((xy - a) * ab).sum(-1) / denom, 0.0, 1.0)
    return np.linalg.norm(xy - (a + t[..., None] * ab), axis=-1)


def room_of(
    points: np.ndarray, rooms: Sequence[Room], z_margin: float = 0.3, max_distance: float = 0.0
) -> list[str | None]:
    """Room name (or None) for each world point (N, 3).

    A point belongs to a room when its x-y lies in the room's footprint and, if the room has
    a ``z_range`` (floor, ceiling), its z lies within it widened by ``z_margin`` (objects on
    the floor and sensor noise sit at the edges). Rooms stacked on different floors share
    footprints, so the z test picks the storey. With several matches the first room listed
    wins; rooms without a footprint are skipped. Points outside every footprint but within
    ``max_distance`` of one (e.g. a centroid in a doorway) get the nearest such room.
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    n = len(pts)
    best = np.full(n, -1, dtype=np.int64)
    near_d = np.full(n, np.inf)
    near_i = np.full(n, -1, dtype=np.int64)
    for r_i, room in enumerate(rooms):
        if not (room.polygon or room.box):
            continue  # no footprint: this room cannot claim points
        fp = room.footprint()
        z_ok = np.ones(n, dtype=bool)
        if room.z_range is not None:
            z0, z1 = room.z_range
            z_ok = (pts[:, 2] >= z0 - z_margin) & (pts[:, 2] <= z1 + z_margin)
        inside = point_in_polygon(pts[:, :2], fp) & z_ok
        best[(best < 0) & inside] = r_i
        if max_distance > 0:
            d = point_segment_distance(pts[:, :2], *polygon_edges(fp)).min(axis=1)
            closer = z_ok & ~inside & (d <= max_distance) & (d < near_d)
            near_d[closer], near_i[closer] = d[closer], r_i
    best = np.where(best < 0, near_i, best)
    return [rooms[b].name if b >= 0 else None for b in best.tolist()]


def _cross2(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def rect_segment_distance(
    lo: np.ndarray | Sequence[float], hi: np.ndarray | Sequence[float], a: np.ndarray, b: np.ndarray
) -> np.ndarray:
    """(M,) distances from the axis rectangle [lo, hi] (2,) to segments a-b (M, 2); 0 where they meet."""
    lo, hi = np.asarray(lo, dtype=np.float64)[:2], np.asarray(hi, dtype=np.float64)[:2]
    a = np.asarray(a, dtype=np.float64).reshape(-1, 2)
    b = np.asarray(b, dtype=np.float64).reshape(-1, 2)
    corners = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]])
    d_corner = point_segment_distance(corners, a, b).min(axis=0)  # rectangle corners to segments

    def to_rect(p: np.ndarray) -> np.ndarray:
        return np.linalg.norm(np.maximum(0.0, np.maximum(lo - p, p - hi)), axis=1)

    d = np.minimum(d_corner, np.minimum(to_rect(a), to_rect(b)))
    # a segment crossing the rectangle without an end inside: it crosses a diagonal
    for c0, c1 in ((corners[0], corners[2]), (corners[1], corners[3])):
        r, s = c1 - c0, b - a
        den = _cross2(r[None], s)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = _cross2(a - c0, s) / den
            u = _cross2(a - c0, r[None]) / den
        d[(den != 0) & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)] = 0.0
    return d
